"""Hidden curvature at an engine fidelity, with the likelihood-ratio test (issue 14, item 4).

Run:  nice -n 10 python -m validation.diagnosis.curvature_fast [--fidelity fast] [--sets hb20 ...]
      -> one JSON line per data set appended to validation/diagnosis/curvature_<fidelity>.jsonl
         (a set already there is skipped; delete its line to re-run it), then the .md
      python -m validation.diagnosis.curvature_fast --report   # the .md from the .jsonl only

Three closed-form "measured" data sets diagnosed against the engine (calibrated first, as
``rocklab diagnose`` does without ``--material``), decisions at the default family-wise alpha
0.01 (Holm):

1. ``timing``: the data set of ``timing.md`` (``programme_dataset(eps_c=3e-4, m_i=15, seed=0)``:
   3 curves with a closure toe, 3 peaks at each of 10/20/35/50 MPa on Hoek–Brown m_i 15),
   where the residual F test missed the curvature at fast fidelity (p = 0.015);
2. ``hb2``: the issue's example, 2 replicates at 5 confinements 10–50 MPa (0.1–0.5 sigma_ci)
   plus 2 UCS curves, Hoek–Brown m_i 15, Walsh-toe-free curves with measurement noise: at the
   edge of what 2 replicates hold (``power.md``: m_i 15 found in about half the data sets at
   family-wise alpha 0.01, m_i 20 in 19 of 20);
3. ``hb20``: 2 replicates at 6 confinements 10–50 MPa, Hoek–Brown m_i 20, otherwise as ``hb2``:
   curvature the data hold;
4. ``null2``: its null twin (a straight Mohr–Coulomb envelope, phi 40 deg, the same 6
   confinements);
5. ``hb30``: as ``hb20`` with Hoek–Brown m_i 30 (granite's), seed 14.

6. ``hb20_10seeds``: ``hb20`` diagnosed with 10 simulated seeds instead of the default 5 (the
   issue's "choose the seeds adaptively": what more simulated seeds buy when the measured side
   has 2 replicates).
7. ``hb30_s15`` ... ``hb30_s26``: twelve more realisations of ``hb30`` (generator seeds 15–26,
   each chosen before running: 15–17 first, 18–26 added later to tell chance from a shortfall
   of the engine data): a design whose curvature the data hold (``curvature_bound.md``: found by
   rocklab's test in about 9 of 10 realisations with the model's shared curvature), to count
   how often the engine diagnosis finds it.

Why the measured variances are not pooled with the simulated ones for more power:
``lr_calibration.md``.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
from rocklab.analysis.synthetic import (BlindProgramme, ClosedFormProgramme, blind_dataset,
                                        programme_dataset)
from validation.report import fmt

HERE = Path(__file__).parent
SIX_LEVELS = (10.0, 18.0, 26.0, 34.0, 42.0, 50.0)
"""Confinements [MPa] of ``hb20`` and ``null2``: 0.1–0.5 sigma_ci (100 MPa)."""


def _two(**kw) -> BlindProgramme:
    """A blind programme of 2 curves and 2 replicates per level (E 40 GPa) with ``kw``."""
    return BlindProgramme(n_curves=2, replicates=2, young_gpa=40.0, **kw)


def datasets(t: Path) -> dict:
    """The data sets, by name (closed form; see the module docstring)."""
    return {
        "hb20": lambda: blind_dataset(t / "hb20", _two(envelope_law="hoek_brown",
                                                       envelope_shape=20.0,
                                                       confinements=SIX_LEVELS), seed=13),
        "null2": lambda: blind_dataset(t / "null2", _two(envelope_law="mohr_coulomb",
                                                         envelope_shape=40.0,
                                                         confinements=SIX_LEVELS), seed=12),
        "hb30": lambda: blind_dataset(t / "hb30", _two(envelope_law="hoek_brown",
                                                       envelope_shape=30.0,
                                                       confinements=SIX_LEVELS), seed=14),
        "timing": lambda: programme_dataset(t / "timing", ClosedFormProgramme(eps_c=3e-4, m_i=15.0),
                                            seed=0),
        "hb2": lambda: blind_dataset(t / "hb2", _two(envelope_law="hoek_brown",
                                                     envelope_shape=15.0), seed=11),
        "hb20_10seeds": lambda: blind_dataset(t / "hb20s", _two(envelope_law="hoek_brown",
                                                                envelope_shape=20.0,
                                                                confinements=SIX_LEVELS),
                                              seed=13),
        **{f"hb30_s{k}": (lambda k=k: blind_dataset(
            t / f"hb30_s{k}", _two(envelope_law="hoek_brown", envelope_shape=30.0,
                                   confinements=SIX_LEVELS), seed=k))
           for k in range(15, 27)},
    }


#: simulated packing seeds of a data set (default: the diagnosis's own count for the fidelity)
SEEDS = {"hb20_10seeds": 10}


def _level_means(d, levels) -> list[float] | None:
    """Mean simulated peak [MPa] at each level of the likelihood-ratio test (its sim side)."""
    if not levels:
        return None
    import numpy as np

    t3, t1 = d.simulated.peaks()
    return [float(np.mean(t1[t3 == v])) for v in levels]


def raw_path(fidelity: str) -> Path:
    return HERE / f"curvature_{fidelity}.jsonl"


def load(fidelity: str) -> list[dict]:
    path = raw_path(fidelity)
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()] if path.exists() else []


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fidelity", default="fast")
    ap.add_argument("--sets", nargs="*", default=None, help="only these data sets")
    ap.add_argument("--report", action="store_true", help="only write the .md from the .jsonl")
    args = ap.parse_args()
    if not args.report:
        from rocklab.results.store import source_commit

        done = {r["data_set"] for r in load(args.fidelity)}
        commit = source_commit()
        with tempfile.TemporaryDirectory() as tmp:
            for name, make in datasets(Path(tmp)).items():
                if (args.sets and name not in args.sets) or name in done:
                    continue
                t0, c0 = time.perf_counter(), time.process_time()
                d = diagnose(make(), None, DiagnosisOptions(fidelity=args.fidelity,
                                                            seeds=SEEDS.get(name)),
                             log=lambda m: print(f"[{name}] {m}", flush=True))
                r = next(x for x in d.results if x.effect == "envelope_curvature")
                ev = r.evidence
                lr = ev.get("likelihood_ratio") or {}
                row = {"data_set": name, "findings": [x.effect for x in d.findings],
                       "curvature_found": r.detected, "t": lr.get("t"), "df": lr.get("df"),
                       "p_one_sided": ev.get("p_value"), "holm_p": ev.get("holm_p_value"),
                       "holm_family_size": ev.get("holm_family_size"),
                       "f_test_p": (ev.get("residual") or {}).get("p_value"),
                       "levels_mpa": lr.get("levels_mpa"), "cov_measured": lr.get("cov_measured"),
                       "cov_simulated": lr.get("cov_simulated"),
                       "simulated_quadratic_coef": (ev.get("simulated") or {}).get("quadratic_coef"),
                       "detectable_drop_mpa": (ev.get("detectable") or {}).get("curvature_drop_mpa"),
                       "simulated_level_means_mpa": _level_means(d, lr.get("levels_mpa")),
                       "simulated_tests": d.n_simulated_tests, "seeds": d.seeds,
                       "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                       "commit": commit["short"], "dirty": commit["dirty"]}
                with raw_path(args.fidelity).open("a") as fh:  # a stop keeps the sets done
                    fh.write(json.dumps(row) + "\n")
                print(row, flush=True)
    _write(load(args.fidelity), args.fidelity)


def _write(rows: list[dict], fidelity: str) -> None:
    order = list(datasets(Path(".")))
    rows = sorted(rows, key=lambda r: order.index(r["data_set"]) if r["data_set"] in order else 99)
    L = [f"# Hidden curvature at {fidelity} fidelity: the likelihood-ratio test", "",
         f"Rendered by `validation/diagnosis/curvature_fast.py --fidelity {fidelity} --report` "
         f"from `curvature_{fidelity}.jsonl` (commit(s) "
         + ", ".join(sorted({r["commit"] for r in rows})) + "; the script's docstring describes "
         "the data sets). Base model calibrated first; family-wise alpha 0.01 (Holm across the "
         "checks with a p-value, family size in brackets). `LR t` is the weighted "
         "likelihood-ratio statistic of `rocklab.analysis.diagnosis.effects.curvature_lr_test` (one-sided, "
         "concave), `F-test p` the former decisive test (residual quadratic vs line, two-sided) "
         "for comparison. CPU is this process's (the engine runs in it).", "",
         "| data set | findings | curvature found | LR t | df | p (one-sided) | Holm p | F-test p "
         "| simulated tests | CPU [s] |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        L.append(f"| {r['data_set']} | {', '.join(r['findings']) or 'none'} | "
                 f"{r['curvature_found']} | {fmt(r['t'])} | {fmt(r['df'])} | {fmt(r['p_one_sided'])} | "
                 f"{fmt(r['holm_p'])} ({r['holm_family_size']}) | {fmt(r['f_test_p'])} | "
                 f"{r['simulated_tests']} | {r['cpu_s']:.0f} |")
    L.append("")
    (HERE / f"curvature_{fidelity}.md").write_text("\n".join(L))


if __name__ == "__main__":
    main()
