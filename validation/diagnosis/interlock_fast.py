"""Grain interlock hidden in engine data at the cheap fidelity: what the diagnosis sees (issue 14).

    python -m validation.diagnosis.interlock_fast run [--mus 0 0.8 1.5] [--seeds 101-105]
    python -m validation.diagnosis.interlock_fast report        # interlock_fast.md

``run``: for each hidden rolling friction mu_r (0 is the null twin), a "measured" data set from
the engine itself (the BASE material of ``tests/analysis/test_diagnosis.py`` with
``rolling_friction`` mu_r; packing seeds 101-105; UCS curves, Brazilian TS and triaxial peaks at
8/16/32/48 MPa), diagnosed against BASE without rolling friction (seeds 1-6, the measured E and
UCS re-scaled first, no extension). Per mu_r it keeps the engine data the diagnosis saw, in
``interlock_fast/mu_<mu_r>/``: ``data/`` (the measured data set, in the project's lab-data
format) and ``simulated.json`` (the base material's simulated seeds after the re-scaling: the
parameters, every UCS curve and peak). One JSON line per mu_r in ``interlock_fast.jsonl``: every
check's verdict, p-value and Holm-adjusted p, the envelope evidence (the curvature
likelihood-ratio statistic and its sign, the measured and simulated friction angles), the
commit and the CPU time.

:func:`replay` runs the diagnosis's checks again on a kept folder (no engine run): the test
``tests/analysis/test_diagnosis_interlock.py`` does so on the committed folders, and re-runs
one seed of each side in the engine to show the kept data are what the engine gives.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from validation.materials import BASE

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RAW = HERE / "interlock_fast.jsonl"
DATA = HERE / "interlock_fast"
OUT = HERE / "interlock_fast.md"
CONFINING = (8.0, 16.0, 32.0, 48.0)


def folder_for(mu: float) -> Path:
    """Where the engine data of hidden rolling friction ``mu`` are kept."""
    return DATA / f"mu_{mu:g}"


def save_simulated(sim, path: Path) -> None:
    """``sim`` (a :class:`~rocklab.analysis.diagnosis.simulation.SimulatedSet`) as JSON."""
    path.write_text(json.dumps(sim.to_dict()))


def load_simulated(path: Path):
    """The :class:`~rocklab.analysis.diagnosis.simulation.SimulatedSet` kept in ``path``."""
    from rocklab.analysis.diagnosis.simulation import SimulatedSet

    return SimulatedSet.from_dict(json.loads(path.read_text()))


def replay(folder: Path, alpha: float = 0.01) -> list:
    """The diagnosis's checks (the whole catalogue, Holm across it, family-wise ``alpha``) on the
    engine data kept in ``folder``: a list of :class:`~rocklab.analysis.diagnosis.effects.EffectResult`."""
    from rocklab.analysis.diagnosis.measured import MeasuredView
    from rocklab.analysis.diagnosis.pipeline import run_effects
    from rocklab.data.dataset import load_dataset

    meas = MeasuredView.from_dataset(load_dataset(folder / "data"))
    return run_effects(meas, load_simulated(folder / "simulated.json"), alpha)


def check_record(r) -> dict:
    ev = r.evidence or {}
    entry = {"detected": r.detected, "p_value": ev.get("p_value"),
             "p_adjusted": ev.get("holm_p_value"), "reason": r.reason}
    if r.effect in ("envelope_curvature", "envelope_convexity"):
        lr = ev.get("likelihood_ratio") or {}
        entry.update(t=lr.get("t"), df=lr.get("df"), quadratic_coef=lr.get("quadratic_coef"))
        if r.effect == "envelope_curvature":
            entry.update(measured_mc=ev.get("mohr_coulomb"), simulated_line=ev.get("simulated_line"))
    return entry


def verdict_cell(v: dict | None) -> str:
    """A check's verdict for a report table: found/no with its p and Holm p, or not testable."""
    if v is None or v["detected"] is None:
        return "not testable"
    cell = "found" if v["detected"] else "no"
    if v.get("p_value") is not None:
        cell += f" (p {v['p_value']:.2g}" + (
            f", Holm {v['p_adjusted']:.2g})" if v.get("p_adjusted") is not None else ")")
    return cell


def measure(mu: float, seeds: list[int], sim_seeds: int) -> dict:
    import shutil

    import numpy as np

    from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
    from rocklab.analysis.synthetic import EngineLab, engine_dataset

    cpu0 = time.process_time()
    folder = folder_for(mu)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    ds = engine_dataset(folder / "data", dict(BASE, rolling_friction=mu),
                        EngineLab(seeds=seeds, fidelity="fast",
                                  tests=("ucs", "brazilian", "triaxial"), confining_mpa=CONFINING),
                        name=f"engine-rolling-friction-{mu:g}".replace(".", "p"))
    d = diagnose(ds, BASE, DiagnosisOptions(fidelity="fast", seeds=sim_seeds, extend=False))
    save_simulated(d.simulated, folder / "simulated.json")
    checks = {r.effect: check_record(r) for r in d.results}
    sim_theta = [float(x) for x in d.simulated.friction_angles()]
    return {"rolling_friction": mu, "measured_seeds": list(seeds), "simulated_seeds": sim_seeds,
            "confining_mpa": list(CONFINING), "checks": checks,
            "findings": [r.effect for r in d.findings],
            "folder": folder.relative_to(ROOT).as_posix(),
            "measured_friction_angle_deg": float(d.measured.friction_angle_deg),
            "simulated_friction_angle_deg": sim_theta,
            "simulated_friction_angle_mean": float(np.nanmean(sim_theta)),
            "cpu_s": time.process_time() - cpu0}


EXTEND_RAW = HERE / "interlock_fast_extend.jsonl"


def extend(mu: float, sim_seeds: int, workers: int) -> dict:
    """The diagnosis of the kept data set of ``mu`` again, now with its extensions: the fit runs
    on the findings the diagnosis makes itself (not on one handed to it)."""
    from concurrent.futures import ProcessPoolExecutor

    from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
    from rocklab.data.dataset import load_dataset

    cpu0 = time.process_time()
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        d = diagnose(load_dataset(folder_for(mu) / "data"), BASE,
                     DiagnosisOptions(fidelity="fast", seeds=sim_seeds, extend=True), executor=pool,
                     log=lambda m: print(f"[mu {mu:g}] {m}", flush=True))
    keep = ("effect", "findings", "contact_model", "parameters", "held_out_gain",
            "held_out_gain_ci", "verdict", "cross_validation", "fit", "held_out")
    return {"rolling_friction": mu, "findings": [r.effect for r in d.findings],
            "extensions": [{k: e[k] for k in keep if k in e} for e in d.extensions],
            "wall_s": time.perf_counter() - t0, "cpu_main_s": time.process_time() - cpu0,
            "workers": workers}


def load() -> list[dict]:
    if not RAW.exists():
        return []
    return [json.loads(x) for x in RAW.read_text().splitlines() if x.strip()]


def run(args) -> None:
    from rocklab.results.store import source_commit

    done = {r["rolling_friction"] for r in load()}
    a, b = map(int, args.seeds.split("-"))
    commit = source_commit()
    for mu in args.mus:
        if mu in done:
            continue
        rec = measure(mu, list(range(a, b + 1)), args.sim_seeds)
        rec.update(commit=commit["short"], dirty=commit["dirty"])
        with RAW.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")
        print(f"mu_r {mu:g}: " + ", ".join(f"{k} {v['detected']}" for k, v in
                                          rec["checks"].items()) + f" ({rec['cpu_s']:.0f} s CPU)",
              flush=True)


def report() -> str:
    recs = sorted(load(), key=lambda r: r["rolling_friction"])
    if not recs:
        raise SystemExit(f"{RAW.name}: nothing yet; `interlock_fast.py run` first")
    effects = list(recs[0]["checks"])
    lines = ["# Grain interlock hidden in engine data at the cheap fidelity (issue 14)", "",
             "Rendered by `python validation/diagnosis/interlock_fast.py report` from "
             "`interlock_fast.jsonl` (commit(s) "
             + ", ".join(sorted({r["commit"] for r in recs})) + "). The measured data: the "
             "engine with the hidden rolling friction mu_r, packing seeds "
             f"{recs[0]['measured_seeds'][0]}–{recs[0]['measured_seeds'][-1]}; the diagnosis: "
             f"the base material without it, {recs[0]['simulated_seeds']} seeds, E and UCS "
             "re-scaled; peaks at 0 and " + ", ".join(f"{c:g}" for c in recs[0]["confining_mpa"])
             + " MPa. mu_r 0 is the null twin. The engine data each diagnosis saw are kept in "
             "`interlock_fast/mu_<mu_r>/` (the measured data set and the simulated seeds).", "",
             "| mu_r | θ measured | θ simulated | curvature t (sign: + convex) | findings | "
             + " | ".join(effects) + " | CPU | commit |",
             "|---|---|---|---|---|" + "---|" * (len(effects) + 2)]
    for r in recs:
        c = r["checks"]
        t = c.get("envelope_convexity", c.get("envelope_curvature", {})).get("t")
        cells = [verdict_cell(c[e]) for e in effects]
        lines.append(f"| {r['rolling_friction']:g} | {r['measured_friction_angle_deg']:.1f}° | "
                     f"{r['simulated_friction_angle_mean']:.1f}° | "
                     + ("—" if t is None else f"{t:+.2f}") + " | "
                     + (", ".join(r.get("findings", [])) or "none") + " | " + " | ".join(cells)
                     + f" | {r['cpu_s'] / 60:.1f} min | {r['commit']} |")
    lines += ["", "The checks are the diagnosis's catalogue (Holm across them, family-wise "
              "alpha 0.01); each verdict shows the check's own p and the Holm-adjusted p. A "
              "finding also needs the check's effect-size criteria (crack_closure's toe of at "
              "least 5 % of the 0-50 % strain, for example), which is why a small p can read "
              "'no'. `curvature t` is the weighted likelihood-ratio statistic of the residual "
              "envelope's quadratic term (`rocklab.analysis.diagnosis.effects.curvature_lr_test`): "
              "`envelope_curvature` tests it for a concave residual, `envelope_convexity` for a "
              "convex one. The rows come from two builds of the time loop: 1e93a05 had the fastmath flag "
              "'contract' (its packings differ), c5bd84e has not; mu_r 0.8 was found on the "
              "first build's packings and is not on the second's, at the edge of the convexity "
              "check's power (power.md: 0.40, 0.22-0.61, at alpha 0.01 for the like-sized B = 3). "
              "mu_r 1.5 was not re-run on the second build."]
    ext_recs = [json.loads(x) for x in EXTEND_RAW.read_text().splitlines() if x.strip()] \
        if EXTEND_RAW.exists() else []
    if ext_recs:
        lines += ["", "## The extension on the diagnosis's own findings", "",
                  "`interlock_fast.py extend --mu MU`: the kept data set diagnosed again with "
                  "`extend=True`, so the fit runs on the findings the diagnosis made (commit(s) "
                  + ", ".join(sorted({r["commit"] for r in ext_recs})) + "; raw "
                  "`interlock_fast_extend.jsonl`). Held-out gain: the drop of the squared misfit "
                  "[MPa^2] on the level left out, leaving out one confinement level (the UCS "
                  "included) at a time, with the percentile-bootstrap 95 % interval of its mean; "
                  "\"survives\" needs the interval to exclude zero. The hidden mu_r 0.8 is a "
                  "point of the fit's grid (0, 0.15, 0.4, 0.8, refined once).", "",
                  "| hidden mu_r | findings | extension of | fitted | held-out gain (95 % interval) "
                  "| verdict | wall |", "|---|---|---|---|---|---|---|"]
        for r in ext_recs:
            for e in r["extensions"]:
                ci = (e.get("cross_validation") or {}).get("ci")
                gain = e.get("held_out_gain")
                lines.append(
                    f"| {r['rolling_friction']:g} | {', '.join(r['findings'])} | "
                    f"{e.get('effect', '–')} | "
                    + ", ".join(f"{k} {v:g}" for k, v in (e.get("parameters") or {}).items())
                    + " | " + ("–" if gain is None else f"{gain:.3g}")
                    + ("" if not ci else f" ({ci[0]:.3g} to {ci[1]:.3g})")
                    + ("" if (e.get("cross_validation") or {}).get("relative_gain") is None else
                       f", {e['cross_validation']['relative_gain']:.0%} of the base's loss") + " | "
                    f"{e.get('verdict', '–')} | {r['wall_s'] / 60:.0f} min on {r['workers']} workers |")
    text = "\n".join(lines) + "\n"
    OUT.write_text(text)
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--mus", type=float, nargs="+", default=[0.0, 0.8, 1.5])
    r.add_argument("--seeds", default="101-105")
    r.add_argument("--sim-seeds", type=int, default=6)
    x = sub.add_parser("extend", help="re-diagnose a kept data set with its extensions")
    x.add_argument("--mu", type=float, default=0.8)
    x.add_argument("--sim-seeds", type=int, default=6)
    x.add_argument("--workers", type=int, default=2)
    sub.add_parser("report")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args)
    if args.cmd == "extend":
        from rocklab.results.store import source_commit

        commit = source_commit()
        rec = extend(args.mu, args.sim_seeds, args.workers)
        rec.update(commit=commit["short"], dirty=commit["dirty"])
        with EXTEND_RAW.open("a") as fh:
            fh.write(json.dumps(rec, default=str) + "\n")
        print(json.dumps(rec, default=str, indent=1))
        return
    print(report())


if __name__ == "__main__":
    main()
