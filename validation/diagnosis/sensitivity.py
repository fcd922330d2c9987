"""Detection thresholds of the diagnosis checks (closed-form synthetic data, seeded).

Run:  python -m validation.diagnosis.sensitivity run [--reps N]   -> sensitivity.json (raw)
      python -m validation.diagnosis.sensitivity report           -> sensitivity.md

``run`` measures, for each check, an effect-size sweep at fixed noise and sampling: the
detection rate over ``reps`` noise seeds, written with the commit to ``sensitivity.json``.
``report`` renders ``sensitivity.md`` from it and from ``interlock_tiny.json`` (engine data,
written by ``interlock_tiny.py``): the smallest effect detected in >= 80 % of the seeds (the
minimum detectable effect); zero effect gives the false-positive rate.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from rocklab.analysis.diagnosis.effects import (crack_closure_test, envelope_curvature_test,
                                      strength_scatter_test)
from rocklab.analysis.synthetic import hoek_brown_sigma1, toe_curve
from validation.diagnosis import interlock_tiny

HERE = Path(__file__).parent
POWER = 0.8


def closure_rate(eps_c, noise, reps, min_toe_fraction=0.05, young=40.0, sigma_c=10.0):
    hits = 0
    lin = toe_curve(0.0, sigma_c, young, 100.0, 0.0, 200, seed=0)  # the model's curve: no toe
    for r in range(reps):
        df = toe_curve(eps_c, sigma_c, young, 100.0, noise, 120, seed=1000 + r)
        res = crack_closure_test(df.axial_strain, df.axial_stress_mpa, lin.axial_strain,
                                 lin.axial_stress_mpa, min_toe_fraction=min_toe_fraction)
        hits += bool(res.detected)
    return hits / reps


def envelope_rate(m_i, range_fraction, reps, cov=0.03, sigma_ci=100.0, replicates=3):
    levels = np.linspace(0, range_fraction * sigma_ci, 6)
    hits = 0
    for r in range(reps):
        rng = np.random.default_rng(2000 + r)
        s3 = np.repeat(levels, replicates)
        if m_i == 0:
            mean = sigma_ci + 4.6 * s3  # straight Mohr–Coulomb line (phi ~ 40 deg)
        else:
            mean = hoek_brown_sigma1(s3, sigma_ci, m_i)
        s1 = mean * (1 + cov * rng.standard_normal(s3.size))
        sim3 = np.repeat(levels, 5)
        sim1 = (sigma_ci + 4.6 * sim3) * (1 + 0.02 * rng.standard_normal(sim3.size))
        res = envelope_curvature_test(s3, s1, sim3, sim1, sigma_ci_mpa=sigma_ci)
        hits += bool(res.detected)
    return hits / reps


def scatter_rate(ratio, reps, sim_cov=0.05, n_meas=5, n_sim=6, groups=2):
    hits = 0
    for r in range(reps):
        rng = np.random.default_rng(3000 + r)
        meas = {g: 100 * np.exp(ratio * sim_cov * rng.standard_normal(n_meas)) for g in range(groups)}
        sim = {g: 90 * np.exp(sim_cov * rng.standard_normal(n_sim)) for g in range(groups)}
        hits += bool(strength_scatter_test(meas, sim).detected)
    return hits / reps


def threshold(sizes, rates):
    for s, r in zip(sizes, rates):
        if s > 0 and r >= POWER:
            return s
    return None


CLOSURE_SIZES = [0.0, 5e-6, 1e-5, 2e-5, 4e-5, 6e-5, 1e-4, 2e-4, 4e-4]
CLOSURE_NOISES = (3e-6, 10e-6, 30e-6)
CLOSURE_FLOORS = (0.05, 0.0)
ENVELOPE_MI = [0, 2, 5, 10, 20, 30]
ENVELOPE_RANGES = (0.3, 0.45, 0.6)
SCATTER_RATIOS = [1.0, 1.5, 2.0, 2.5, 3.0, 4.0]
SCATTER_N = (3, 5, 10)
RAW = HERE / "sensitivity.json"
INTERLOCK_RAW = HERE / "interlock_tiny.json"


def run(reps: int = 40) -> dict:
    """Every detection rate of the three sweeps (the raw file)."""
    import json

    from rocklab.results.store import source_commit

    t0 = time.time()
    doc = {"reps": reps, "power": POWER,
           "closure": [{"noise": n, "floor": f, "sizes": CLOSURE_SIZES,
                        "rates": [closure_rate(s, n, reps, f) for s in CLOSURE_SIZES]}
                       for n in CLOSURE_NOISES for f in CLOSURE_FLOORS],
           "envelope": [{"range_fraction": rf, "m_i": ENVELOPE_MI,
                         "rates": [envelope_rate(m, rf, reps) for m in ENVELOPE_MI]}
                        for rf in ENVELOPE_RANGES],
           "scatter": [{"n_meas": n, "ratios": SCATTER_RATIOS,
                        "rates": [scatter_rate(r, reps, n_meas=n) for r in SCATTER_RATIOS]}
                       for n in SCATTER_N]}
    commit = source_commit()
    doc.update(run_time_s=time.time() - t0, commit=commit["short"], dirty=commit["dirty"])
    RAW.write_text(json.dumps(doc, indent=1) + "\n")
    return doc


def render(doc: dict, interlock: dict | None) -> str:
    reps = doc["reps"]
    L = ["# Diagnosis: detection thresholds (closed-form synthetic data)", "",
         f"Rendered by `validation/diagnosis/sensitivity.py report` from `sensitivity.json` "
         f"(written by `sensitivity.py run --reps {reps}` at commit {doc['commit']}, "
         f"{doc['run_time_s']:.0f} s). Detection rate over {reps} noise seeds per cell; the "
         f"threshold is the smallest effect detected in >= {doc['power']:.0%} of them. "
         "alpha = 0.01 for every check.", ""]
    L += ["## crack_closure", "",
          "UCS curve to 100 MPa, E = 40 GPa, closure stress scale sigma_c = 10 MPa, 120 points to "
          "the peak (~60 in the 0–50 % part), Gaussian strain noise; compared with a toe-free "
          "model curve. The 0–50 % strain span is ~1.3e-3, so the default practical floor "
          "(toe >= 5 % of it) is ~6e-5.", "",
          "| noise [µε] | floor | " + " | ".join(f"eps_c {s:.0e}" for s in CLOSURE_SIZES)
          + " | threshold |", "|---|---|" + "---|" * len(CLOSURE_SIZES) + "---|"]
    for row in doc["closure"]:
        th = threshold(row["sizes"], row["rates"])
        L.append(f"| {row['noise'] * 1e6:g} | {row['floor']:.0%} | "
                 + " | ".join(f"{r:.2f}" for r in row["rates"])
                 + (f" | {th:.0e} |" if th else " | none |"))
    L += ["", "## envelope_curvature", "",
          "Hoek–Brown peaks (sigma_ci = 100 MPa) at 6 confinements from 0 to sigma3_max, 3 "
          "replicates each, 3 % scatter; the model's envelope is a straight line with 2 % "
          "seed scatter (5 seeds). m_i = 0 is the null (a straight measured line). Below "
          "sigma3_max = 0.3 sigma_ci the check answers 'not testable'.", "",
          "| sigma3_max / sigma_ci | " + " | ".join(f"m_i {m}" if m else "null (MC)"
                                                   for m in ENVELOPE_MI)
          + " | threshold m_i |", "|---|" + "---|" * len(ENVELOPE_MI) + "---|"]
    for row in doc["envelope"]:
        th = threshold(row["m_i"], row["rates"])
        L.append(f"| {row['range_fraction']:g} | " + " | ".join(f"{r:.2f}" for r in row["rates"])
                 + f" | {th if th else 'none'} |")
    L += ["", "## strength_scatter", "",
          "Two replicate groups; the model's seed CoV is 5 % (6 seeds per group); the measured "
          "CoV is the ratio times that. Ratio 1 is the null.", "",
          "| measured replicates per group | " + " | ".join(f"ratio {r:g}" for r in SCATTER_RATIOS)
          + " | threshold |", "|---|" + "---|" * len(SCATTER_RATIOS) + "---|"]
    for row in doc["scatter"]:
        th = threshold([r if r > 1 else 0 for r in row["ratios"]], row["rates"])
        L.append(f"| {row['n_meas']} | " + " | ".join(f"{r:.2f}" for r in row["rates"])
                 + f" | {th if th else 'none'} |")
    L += ["", "## strength_ratio", "",
          "A range check, not a power question: UCS/TS (or theta) outside the model family's "
          "reachable range (Table 5 of Dang et al. 2021, widened by 10 % and by the simulated "
          "values). With replicates a one-sided t test of log(UCS/TS) against the range edge "
          "gives the p-value; with summary values only the comparison is deterministic.", ""]
    if interlock is not None:
        L += [interlock_tiny.section(interlock)]
    return "\n".join(L).rstrip() + "\n"


def report() -> str:
    import json

    if not RAW.exists():
        raise SystemExit(f"{RAW.name}: no raw file; run `sensitivity.py run` first")
    doc = json.loads(RAW.read_text())
    interlock = json.loads(INTERLOCK_RAW.read_text()) if INTERLOCK_RAW.exists() else None
    text = render(doc, interlock)
    (HERE / "sensitivity.md").write_text(text)
    return text


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="measure the detection rates (sensitivity.json), then report")
    r.add_argument("--reps", type=int, default=40)
    sub.add_parser("report", help="render sensitivity.md from the raw files")
    args = ap.parse_args()
    if args.cmd == "run":
        run(args.reps)
    print(report())
