"""Power and false alarms of the diagnosis, measured (issue 14, deliverable 2).

Run:  nice -n 10 python -m validation.diagnosis.power [--reps 20] [--null-reps 200]
      -> validation/diagnosis/power_counts.csv (raw counts), power.json, power.md
      nice -n 10 python -m validation.diagnosis.power --baseline engine --fidelity tiny [--reps 20]
      -> the same with a fixed engine baseline: power_engine_<fidelity>_counts.csv, .json, .md
         (the baseline runs cached in power_baseline_<fidelity>.json)
      python -m validation.diagnosis.power [--baseline engine --fidelity tiny] --render
      -> only re-writes the .md from the committed .json (no simulation); a
         ``<prefix>_notes.md`` beside it (findings of a run that kept no counts of its own,
         rendered from its log by ``<prefix>_notes.py``) is appended verbatim

Every realisation is a whole lab programme (:func:`rocklab.analysis.synthetic.blind_dataset`):
``n_curves`` UCS curves with measurement errors (load cell 0.05 % FS + 0.2 % gain, gauge 5 µε at
1 µε resolution), UCS peaks and ``replicates`` triaxial peaks at 10–50 MPa (0.1–0.5 sigma_ci),
with one effect hidden by a mechanism the detector does not fit (Walsh or hyperbolic toe,
Hoek–Brown or power-law envelope, log-normal or Weibull strengths) and the others null. The
diagnosis sees the specimens only and runs every check (:func:`run_effects`), deciding on Holm-
adjusted p-values across the effects checked; decisions are recorded at family-wise alpha 0.05
and 0.01 from the same p-values.

The simulated side is NOT the engine: it is :func:`~rocklab.analysis.synthetic.surrogate_runs`,
a plain bonded-particle model in closed form (linear curve, straight Mohr–Coulomb envelope, 6
seeds with 4 % log-normal seed spread), its UCS, E and friction angle each off by 10–20 % from
the generating rock. The detector statistics depend on the engine only through the simulated
mean curve, the simulated envelope and the seed spread, which the surrogate fixes; the
engine's own seed spread at a given fidelity enters as ``seed_cov`` (the scatter detector
compares against it).

With ``--baseline engine`` the simulated side is instead a fixed engine baseline: the BASE
material of ``tests/analysis/test_diagnosis.py`` run once per packing seed (6 seeds: UCS curve,
Brazilian, triaxial at 0.1–0.5 of its UCS) at ``--fidelity``. The generating rock is then the
baseline's own UCS, E and friction angle, each off by 10–20 %, at the baseline's confinements;
the scatter null is the baseline's seed CoV. This measures the detectors against what the
engine really produces at that fidelity (its curve shape, its envelope, its seed spread),
without rerunning the engine per realisation.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from rocklab.analysis.diagnosis import CATALOGUE, MeasuredView, SimulatedSet, run_effects
from rocklab.analysis.synthetic import (BlindProgramme, blind_dataset, simulated_side_seed,
                                        surrogate_runs)
from validation.materials import BASE

HERE = Path(__file__).parent
CONF = (10.0, 20.0, 30.0, 40.0, 50.0)
ALPHAS = (0.05, 0.01)
POWER = 0.8
EFFECTS = tuple(CATALOGUE)  # every check a diagnosis runs, in report order

# effect -> list of (mechanism, size parameter, sizes, data-quantity label, blind_dataset kwargs)
SWEEPS = [
    ("crack_closure", "walsh", "eps_c", [0.0, 2.5e-5, 5e-5, 1e-4, 2e-4, 4e-4], "1 curve",
     dict(toe_law="walsh", n_curves=1, n_ucs_peaks=3)),
    ("crack_closure", "walsh", "eps_c", [0.0, 2.5e-5, 5e-5, 1e-4, 2e-4, 4e-4], "3 curves",
     dict(toe_law="walsh", n_curves=3)),
    ("crack_closure", "hyperbolic", "eps_c", [0.0, 2.5e-5, 5e-5, 1e-4, 2e-4, 4e-4], "3 curves",
     dict(toe_law="hyperbolic", sigma_c_mpa=8.0, n_curves=3)),
    ("envelope_curvature", "hoek_brown", "m_i", [0, 5, 10, 15, 20, 30], "2 replicates x 5 levels",
     dict(envelope_law="hoek_brown", replicates=2, n_ucs_peaks=3)),
    ("envelope_curvature", "hoek_brown", "m_i", [0, 5, 10, 15, 20, 30], "3 replicates x 5 levels",
     dict(envelope_law="hoek_brown", replicates=3, n_ucs_peaks=3)),
    ("envelope_curvature", "power", "A", [0, 2, 3, 4, 6], "2 replicates x 5 levels",
     dict(envelope_law="power", replicates=2, n_ucs_peaks=3)),
    ("envelope_convexity", "convex_power", "B", [0, 1, 2, 3, 4, 6], "2 replicates x 5 levels",
     dict(envelope_law="convex_power", replicates=2, n_ucs_peaks=3)),
    ("envelope_convexity", "convex_power", "B", [0, 1, 2, 3, 4, 6], "3 replicates x 5 levels",
     dict(envelope_law="convex_power", replicates=3, n_ucs_peaks=3)),
    ("strength_scatter", "lognormal", "cov", [0.04, 0.06, 0.08, 0.10, 0.15, 0.20],
     "3 replicates x 6 groups", dict(scatter_dist="lognormal", replicates=3, n_ucs_peaks=3)),
    ("strength_scatter", "lognormal", "cov", [0.04, 0.06, 0.08, 0.10, 0.15, 0.20],
     "5 replicates x 6 groups", dict(scatter_dist="lognormal", replicates=5, n_ucs_peaks=5)),
    ("strength_scatter", "weibull", "cov", [0.04, 0.06, 0.08, 0.10, 0.15, 0.20],
     "3 replicates x 6 groups", dict(scatter_dist="weibull", replicates=3, n_ucs_peaks=3)),
]
NULL_PROGRAMMES = [
    ("3 curves, 2 replicates x 5 levels", dict(n_curves=3, replicates=2, n_ucs_peaks=3)),
    ("3 curves, 3 replicates x 5 levels", dict(n_curves=3, replicates=3, n_ucs_peaks=3)),
    ("3 curves, 5 replicates x 5 levels + 5 Brazilian", dict(n_curves=3, replicates=5,
                                                              n_ucs_peaks=5, n_tensile=5)),
]
SEED_COV = 0.04


def _kwargs(effect: str, size: float, base: dict) -> dict:
    kw = dict(base)
    kw.setdefault("scatter_cov", SEED_COV)
    if effect == "crack_closure":
        kw["eps_c"] = size
    elif effect in ("envelope_curvature", "envelope_convexity"):
        if size == 0:
            kw.update(envelope_law="mohr_coulomb", envelope_shape=40.0)
        else:
            kw["envelope_shape"] = size
    elif effect == "strength_scatter":
        kw["scatter_cov"] = size
    return kw


BASELINE: dict | None = None
"""Set by ``--baseline engine``: {"runs", "ucs_mpa", "young_gpa", "friction_angle_deg",
"tensile_mpa", "confinements", "seed_cov"} of the fixed engine baseline."""


def _seed_cov(runs: list[dict]) -> float:
    """Pooled within-group log sd of the baseline's UCS and triaxial peaks: the groups the
    measured programmes share with it (the Brazilian group, CoV ~0.3 at tiny fidelity, is left
    out: pooling it in made the scatter 'null' a real effect, 8/20 found in the first run)."""
    from rocklab.analysis.diagnosis import SimulatedSet

    groups = [np.log(np.asarray(v, float)) for k, v in SimulatedSet({}, runs, "").groups().items()
              if k[0] != "brazilian" and len(v) > 1]
    return float(math.sqrt(sum(float(np.sum((v - v.mean()) ** 2)) for v in groups)
                           / sum(v.size - 1 for v in groups)))


def engine_baseline(fidelity: str, seeds: int = 6) -> dict:
    """Run (or read from its cache) the fixed engine baseline; see the module docstring."""
    from rocklab.analysis.diagnosis import SimulatedSet, simulate_seed
    from rocklab.mechanics import mohr_coulomb_fit

    cache = HERE / f"power_baseline_{fidelity}.json"
    if cache.is_file():
        doc = json.loads(cache.read_text())
        doc["seed_cov"] = _seed_cov(doc["runs"])
        doc.update(_bend(doc["runs"]))
        return doc
    t0 = time.perf_counter()
    first = [simulate_seed(dict(BASE), s, fidelity, ("ucs",), ()) for s in range(1, seeds + 1)]
    u0 = float(np.mean([r["ucs"]["ucs_mpa"] for r in first]))
    conf = tuple(float(round(f * u0, 1)) for f in (0.1, 0.2, 0.3, 0.4, 0.5))
    runs = [simulate_seed(dict(BASE), s, fidelity, ("ucs", "brazilian", "triaxial"), conf)
            for s in range(1, seeds + 1)]
    sim = SimulatedSet(dict(BASE), runs, fidelity)
    s3, s1 = sim.peaks()
    cov = _seed_cov(runs)
    doc = {"fidelity": fidelity, "material": BASE, "runs": runs, "confinements": list(conf),
           "ucs_mpa": float(sim.ucs_values().mean()), "young_gpa": float(sim.young_values().mean()),
           "tensile_mpa": float(sim.ts_values().mean()),
           "friction_angle_deg": float(mohr_coulomb_fit(s3, s1)["friction_angle_deg"]),
           "seed_cov": cov, "wall_s": time.perf_counter() - t0}
    cache.write_text(json.dumps(doc, indent=1))
    doc.update(_bend(runs))
    return doc


def _bend(runs: list[dict]) -> dict:
    """The baseline's own envelope bend: the quadratic term [1/MPa] of a weighted fit of
    ``1, sigma3, sigma3^2`` to its level means (weights: seed variance / seeds) and its t."""
    from rocklab.analysis.diagnosis import SimulatedSet
    from rocklab.analysis.diagnosis.effects import quadratic_wls

    t3, t1 = SimulatedSet({}, runs, "").peaks()
    levels = np.unique(t3)
    means = np.array([t1[t3 == v].mean() for v in levels])
    var = np.array([t1[t3 == v].var(ddof=1) / np.sum(t3 == v) for v in levels])
    beta, cov, _ = quadratic_wls(levels, means, var)
    return {"bend_per_mpa": float(beta[2]), "bend_t": float(beta[2] / math.sqrt(cov[2, 2]))}


def realise(work: Path, key: str, seed: int, kw: dict) -> dict:
    """One data set diagnosed: per effect detected at each alpha, and its Holm p."""
    rng = np.random.default_rng(90_000 + seed)
    mis = [1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(0.10, 0.20) for _ in range(3)]
    if BASELINE is None:
        ds = blind_dataset(work / f"{key}_{seed}", BlindProgramme(confinements=CONF, **kw), seed=seed)
        runs = surrogate_runs(ucs_mpa=100.0 * mis[0], young_gpa=40.0 * mis[1],
                              friction_angle_deg=40.0 * mis[2], confinements=CONF, seeds=6,
                              seed_cov=SEED_COV, tensile_mpa=10.0 if kw.get("n_tensile") else None,
                              seed=simulated_side_seed(seed))
    else:
        b = BASELINE
        kw = dict(kw)
        if kw.get("envelope_law", "mohr_coulomb") == "mohr_coulomb":
            kw["envelope_shape"] = b["friction_angle_deg"] * mis[2]
        if kw.get("scatter_cov") == SEED_COV:
            kw["scatter_cov"] = b["seed_cov"]
        ds = blind_dataset(work / f"{key}_{seed}", BlindProgramme(
            confinements=b["confinements"], ucs_mpa=b["ucs_mpa"] * mis[0],
            young_gpa=b["young_gpa"] * mis[1], tensile_mpa=b["tensile_mpa"] * mis[0],
            sigma_c_mpa=kw.pop("sigma_c_mpa", 20.0) * b["ucs_mpa"] / 100.0, **kw), seed=seed)
        runs = b["runs"]
    res = run_effects(MeasuredView.from_dataset(ds), SimulatedSet({}, runs, "surrogate"),
                      alpha=max(ALPHAS))
    out = {}
    for r in res:
        ev = r.evidence
        det = {max(ALPHAS): bool(r.detected)}
        hp = ev.get("holm_p_value")
        for a in ALPHAS:
            if a == max(ALPHAS):
                continue
            if hp is None:  # deterministic decision
                det[a] = bool(r.detected)
            else:
                det[a] = bool(ev.get("deterministic_finding")) or (
                    bool(ev.get("criteria_met")) and hp < a)
        out[r.effect] = {"testable": r.testable, "detected": det, "holm_p": hp}
    return out


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927)."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--null-reps", type=int, default=200)
    ap.add_argument("--baseline", choices=("surrogate", "engine"), default="surrogate")
    ap.add_argument("--fidelity", default="tiny")
    ap.add_argument("--render", action="store_true", help="only re-write the .md from the .json")
    ap.add_argument("--effects", nargs="*", default=None, help="only these sweeps (and the nulls)")
    args = ap.parse_args()
    global BASELINE
    prefix = "power"
    if args.baseline == "engine":
        BASELINE = engine_baseline(args.fidelity)
        prefix = f"power_engine_{args.fidelity}"
        print(f"engine baseline ({args.fidelity}): UCS {BASELINE['ucs_mpa']:.1f} MPa, E "
              f"{BASELINE['young_gpa']:.1f} GPa, theta {BASELINE['friction_angle_deg']:.1f} deg, "
              f"seed CoV {BASELINE['seed_cov']:.3f}, confinements {BASELINE['confinements']}",
              flush=True)
        sweeps = [sw for sw in SWEEPS if sw[4] not in ("5 replicates x 6 groups",)]
        sweeps = [(e, m, pn, ([round(BASELINE["seed_cov"] * f, 4) for f in (1.0, 1.5, 2.0, 3.0)]
                              if e == "strength_scatter" else sz), q, b)
                  for e, m, pn, sz, q, b in sweeps]
    else:
        sweeps = SWEEPS
    if args.effects:
        sweeps = [sw for sw in sweeps if sw[0] in args.effects]
    args.prefix = prefix
    if args.render:  # re-write the .md from the raw counts of an earlier run
        doc = json.loads((HERE / f"{prefix}.json").read_text())
        args.reps, args.null_reps = doc["reps"], doc["null_reps"]
        write_md(doc["rows"], args, doc["wall_s"])
        return
    t0 = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for effect, mech, pname, sizes, quantity, base in sweeps:
            for size in sizes:
                kw = _kwargs(effect, size, base)
                counts = {a: {e: 0 for e in EFFECTS} for a in ALPHAS}
                any_other = {a: 0 for a in ALPHAS}
                testable = 0
                for s in range(args.reps):
                    r = realise(work, f"{effect}_{mech}_{size}", 1000 * len(rows) + s, kw)
                    testable += r[effect]["testable"]
                    for a in ALPHAS:
                        for e in EFFECTS:
                            counts[a][e] += r[e]["detected"][a]
                        any_other[a] += any(r[e]["detected"][a] for e in EFFECTS if e != effect)
                for a in ALPHAS:
                    rows.append({"kind": "sweep", "effect": effect, "mechanism": mech,
                                 "parameter": pname, "size": size, "data": quantity,
                                 "alpha": a, "reps": args.reps, "testable": testable,
                                 "detected": counts[a][effect], "other_effect_found": any_other[a],
                                 **{f"found_{e}": counts[a][e] for e in EFFECTS}})
                print(f"{effect:20s} {mech:11s} {pname}={size:<8g} {quantity:26s} "
                      f"detected {counts[0.05][effect]:2d}/{args.reps} (a=0.05) "
                      f"{counts[0.01][effect]:2d}/{args.reps} (a=0.01)", flush=True)
        nulls = list(NULL_PROGRAMMES)
        if BASELINE is not None:  # the rock with the model's own bend: shape differs not at all
            nulls += [(f"{label}, rock bent like the model", dict(kw, envelope_bend_per_mpa=BASELINE["bend_per_mpa"]))
                      for label, kw in NULL_PROGRAMMES]
        for label, kw in nulls:
            kw = dict(kw, scatter_cov=SEED_COV)
            counts = {a: {e: 0 for e in EFFECTS} for a in ALPHAS}
            anyf = {a: 0 for a in ALPHAS}
            for s in range(args.null_reps):
                r = realise(work, "null", 500_000 + 1000 * len(rows) + s, kw)
                for a in ALPHAS:
                    for e in EFFECTS:
                        counts[a][e] += r[e]["detected"][a]
                    anyf[a] += any(r[e]["detected"][a] for e in EFFECTS)
            for a in ALPHAS:
                rows.append({"kind": "null", "effect": "any", "mechanism": "none", "parameter": "",
                             "size": 0, "data": label, "alpha": a, "reps": args.null_reps,
                             "testable": args.null_reps, "detected": anyf[a],
                             "other_effect_found": anyf[a],
                             **{f"found_{e}": counts[a][e] for e in EFFECTS}})
            print(f"null {label}: any finding {anyf[0.05]}/{args.null_reps} (a=0.05), "
                  f"{anyf[0.01]}/{args.null_reps} (a=0.01)", flush=True)
    wall = time.perf_counter() - t0
    with open(HERE / f"{args.prefix}_counts.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (HERE / f"{args.prefix}.json").write_text(json.dumps(
        {"rows": rows, "wall_s": wall, "reps": args.reps, "null_reps": args.null_reps,
         "baseline": args.baseline, "fidelity": args.fidelity if BASELINE else None}, indent=1))
    write_md(rows, args, wall)


def write_md(rows, args, wall) -> None:
    swept = {r["effect"] for r in rows if r["kind"] == "sweep"}
    all_effects = {sw[0] for sw in SWEEPS}
    L = ["# Power and false alarms of `rocklab diagnose` (measured)", "",
         "Generated by `validation/diagnosis/power.py "
         + ("" if BASELINE is None else f"--baseline engine --fidelity {args.fidelity} ")
         + f"--reps {args.reps} --null-reps {args.null_reps}"
         + ("" if swept == all_effects else f" --effects {' '.join(sorted(swept))}")
         + f"` ({wall:.0f} s on a shared 2-core machine); raw counts in "
         f"`{args.prefix}_counts.csv` and `{args.prefix}.json`.", "",
         ("**The simulated side is a closed-form surrogate, not the engine**: a plain BPM (linear "
          "UCS curve, straight Mohr–Coulomb envelope, 6 seeds, 4 % log-normal seed spread) with "
          "UCS, E and friction angle each 10–20 % off the generating rock. Engine runs for a grid "
          f"of {sum(r['kind'] == 'sweep' for r in rows) // 2} points x {args.reps} realisations were too expensive here; the "
          "checks see the engine only through its mean curve, its envelope and its seed spread, "
          "which the surrogate fixes. `power_engine_tiny.md` and `power_engine_fast.md` repeat the grid against a fixed "
          "engine baseline each. The surrogate draws from a stream independent of the measured "
          "data's (`rocklab.analysis.synthetic.simulated_side_seed`); in the earlier runs both "
          "sides took the same seed, which correlated their strengths and gave 16/200 false "
          "alarms on the 2-replicate null at family-wise alpha 0.05." if BASELINE is None else
          f"**The simulated side is a fixed engine baseline** at {args.fidelity} fidelity: the "
          "BASE material of tests/analysis/test_diagnosis.py, 6 packing seeds (UCS curve, "
          f"Brazilian, triaxial at {BASELINE['confinements']} MPa = 0.1–0.5 of its UCS), run "
          f"once ({BASELINE['wall_s']:.0f} s) and cached in `power_baseline_{args.fidelity}.json`: "
          f"UCS {BASELINE['ucs_mpa']:.1f} MPa, E {BASELINE['young_gpa']:.1f} GPa, theta "
          f"{BASELINE['friction_angle_deg']:.1f} deg, seed CoV {BASELINE['seed_cov']:.3f}. The "
          "generating rock has the baseline's UCS, E and friction angle each 10–20 % off, at the "
          "baseline's confinements; the scatter null is the baseline's seed CoV. Each realisation "
          "re-draws the measured data, not the engine runs. The baseline's own envelope bends: "
          f"a weighted quadratic through its level means has the term "
          f"{BASELINE['bend_per_mpa']:.3g} 1/MPa (t = {BASELINE['bend_t']:.2f}). Against a "
          "straight rock (the first null programmes) a convex residual is then a real "
          "difference between rock and model, not a false alarm; the programmes marked \"rock "
          "bent like the model\" add the baseline's term to the rock's envelope, so that rock and "
          "model differ in their linear parameters only: they are the shape checks' null. The "
          "sweeps hide their effect on a straight rock, so against a bent baseline the "
          "envelope_convexity rates include the baseline's own bend (the straight-rock null "
          "rows) and the envelope_curvature rates are lowered by it; where the bend's t is "
          "small (|t| < 2) both are close to the shape alone. The "
          "engine runs are drawn once, so these rates hold for this baseline draw."), "",
         "Every data set: UCS curves with measurement errors (load cell 0.05 % FS + 0.2 % gain "
         "per specimen, strain gauge 5 µε at 1 µε resolution), UCS peaks, triaxial peaks at "
         "10–50 MPa (0.1–0.5 sigma_ci = 100 MPa); one effect hidden by a mechanism the detector "
         "does not fit, the others null. Decision: Holm-adjusted p across the effects checked, "
         "family-wise alpha as given; detection rate with its 95 % Wilson interval.", "",
         "## False alarms on null data (any finding per data set)", "",
         "| programme | alpha (family-wise) | data sets with any finding | rate | 95 % interval | per effect |",
         "|---|---|---|---|---|---|"]
    for r in rows:
        if r["kind"] != "null":
            continue
        lo, hi = wilson(r["detected"], r["reps"])
        # the effects the row counted: a record keeps the catalogue of its run (power.json
        # predates envelope_intercept)
        per = ", ".join(f"{k[len('found_'):]} {n}" for k, n in r.items()
                        if k.startswith("found_") and n)
        label = r["data"] + (", straight rock"
                             if BASELINE is not None and "rock bent" not in r["data"] else "")
        L.append(f"| {label} | {r['alpha']:g} | {r['detected']}/{r['reps']} | "
                 f"{r['detected'] / r['reps']:.3f} | {lo:.3f}–{hi:.3f} | {per or '–'} |")
    L += ["", "## Detection rate against effect size", ""]
    keys = []
    for r in rows:
        k = (r["effect"], r["mechanism"], r["data"])
        if r["kind"] == "sweep" and k not in keys:
            keys.append(k)
    thresholds = []
    for eff, mech, data in keys:
        sub = [r for r in rows if r["kind"] == "sweep" and (r["effect"], r["mechanism"], r["data"]) == (eff, mech, data)]
        pname = sub[0]["parameter"]
        L += [f"### {eff}: {mech}, {data}", "",
              f"| {pname} | alpha | detected | rate (95 % interval) | other effect found |", "|---|---|---|---|---|"]
        for r in sub:
            lo, hi = wilson(r["detected"], r["reps"])
            L.append(f"| {r['size']:g} | {r['alpha']:g} | {r['detected']}/{r['reps']} | "
                     f"{r['detected'] / r['reps']:.2f} ({lo:.2f}–{hi:.2f}) | {r['other_effect_found']} |")
        for a in ALPHAS:
            null_size = min(r["size"] for r in sub)
            ok = [r["size"] for r in sub if r["alpha"] == a and r["detected"] >= POWER * r["reps"]
                  and r["size"] > null_size]
            thresholds.append((eff, mech, data, pname, a, min(ok) if ok else None,
                               max(r["size"] for r in sub)))
        L.append("")
    L += ["## Where each effect becomes detectable (rate >= 80 %)", "",
          "| effect | mechanism | data | alpha | smallest size detected in >= 80 % |", "|---|---|---|---|---|"]
    for eff, mech, data, pname, a, t, top in thresholds:
        L.append(f"| {eff} | {mech} | {data} | {a:g} | "
                 + (f"{pname} = {t:g}" if t is not None else f"not reached up to {pname} = {top:g}") + " |")
    L += ["", "Sizes: eps_c is the total closure strain of the toe (the 0–50 % part of a "
          "100 MPa / 40 GPa curve spans 1.25e-3); m_i the Hoek–Brown constant, A Bieniawski's "
          "coefficient (exponent 0.75); B the convex term of `convex_power` (B sigma_ci "
          "(x^1.5 - x/sqrt 2), x = sigma3/sigma_ci, on a 40° Mohr–Coulomb line: zero at 0 and "
          "0.5 sigma_ci, -0.052 B sigma_ci at 0.25 sigma_ci; the engine's hidden rolling friction "
          "0.8 bent its envelope about as much as B = 3, interlock_fast.md); cov the measured strength CoV against the simulation's "
          "seed spread (the smallest cov of a sweep is the null); in every sweep the smallest "
          "size is the null.", ""]
    text = "\n".join(L)
    notes = HERE / f"{args.prefix}_notes.md"
    if notes.exists():  # findings of runs that kept no counts of their own (rendered from their logs)
        text += "\n" + notes.read_text()
    (HERE / f"{args.prefix}.md").write_text(text)


if __name__ == "__main__":
    main()
