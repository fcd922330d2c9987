"""Type-I error of the curvature likelihood-ratio test on Gaussian nulls (issue 14, item 4).

    python -m validation.diagnosis.lr_calibration run [--draws 4000]   # lr_calibration.json
    python -m validation.diagnosis.lr_calibration report               # lr_calibration.md

Straight envelopes on both sides (measured: 100 MPa + 4.6 sigma3; simulated: 90 MPa + 5.29
sigma3, a miscalibrated base), log-normal scatter of CoV ``cov_measured`` (replicates) and 4 %
(simulated seeds), 5 confinements 10-50 MPa. For each case the share of draws whose one-sided
p-value of :func:`rocklab.analysis.diagnosis.effects.curvature_lr_test` falls below 0.0083 (0.05 / 6, the
first Holm step of a six-check family), 0.01 and 0.05, for two variance treatments:

* ``separate``: the test as rocklab runs it (each side's pooled CoV, Welch–Satterthwaite df);
* ``pooled when equal``: one CoV for both sides when a two-sided F test of the two relative
  spreads gives p >= 0.2, with df = df_measured + df_simulated (the pooled-variance t test).
  This is the alternative tried for more power with 2 replicates; it is not in rocklab because
  of what this measures when the spreads differ.

Numbers from a seeded generator (seed 1): the same command gives the same file.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
RAW = HERE / "lr_calibration.json"
OUT = HERE / "lr_calibration.md"
LEVELS = np.array([10.0, 20.0, 30.0, 40.0, 50.0])
CASES = [(cov, n, m) for cov in (0.04, 0.06, 0.08) for n, m in ((2, 6), (3, 6), (2, 12))]
THRESHOLDS = (0.0083, 0.01, 0.05)


def _draw(rng, n: int, cov: float, slope: float, intercept: float):
    s3 = np.repeat(LEVELS, n)
    mean = intercept + slope * s3
    return s3, mean * np.exp(rng.normal(0.0, cov, s3.size) - cov ** 2 / 2)


def pooled_p(m3, m1, t3, t1) -> float:
    """The one-sided (concave) p of the pooled-when-equal variant, from the separate test's
    level means (same weighted least squares, common CoV)."""
    from rocklab.analysis.diagnosis.effects import curvature_lr_test, quadratic_wls

    r = curvature_lr_test(m3, m1, t3, t1)
    vm, vs = r["cov_measured"] ** 2, r["cov_simulated"] ** 2
    dfm, dfs = r["df_measured"], r["df_simulated"]
    f = vm / vs
    p_eq = 2 * min(stats.f.sf(f, dfm, dfs), stats.f.cdf(f, dfm, dfs))
    if p_eq < 0.2:
        return r["p_value"]
    v = (dfm * vm + dfs * vs) / (dfm + dfs)
    levels = np.asarray(r["levels_mpa"])
    ym = np.array([m1[m3 == x].mean() for x in levels])
    zs = np.array([t1[t3 == x].mean() for x in levels])
    nm = np.array([(m3 == x).sum() for x in levels], float)
    ns = np.array([(t3 == x).sum() for x in levels], float)
    beta, cov, _ = quadratic_wls(levels, ym - zs, v * ym ** 2 / nm + v * zs ** 2 / ns)
    return float(stats.t.cdf(beta[2] / math.sqrt(cov[2, 2]), dfm + dfs))


def run(draws: int) -> dict:
    from rocklab.analysis.diagnosis.effects import curvature_lr_test

    rng = np.random.default_rng(1)
    rows = []
    for cov, n, m in CASES:
        sep, poo = [], []
        for _ in range(draws):
            m3, m1 = _draw(rng, n, cov, 4.6, 100.0)
            t3, t1 = _draw(rng, m, 0.04, 4.6 * 1.15, 90.0)
            sep.append(curvature_lr_test(m3, m1, t3, t1)["p_value"])
            poo.append(pooled_p(m3, m1, t3, t1))
        sep, poo = np.asarray(sep), np.asarray(poo)
        rows.append({"cov_measured": cov, "replicates": n, "simulated_seeds": m, "draws": draws,
                     "separate": {str(a): float((sep < a).mean()) for a in THRESHOLDS},
                     "pooled_when_equal": {str(a): float((poo < a).mean()) for a in THRESHOLDS}})
    doc = {"draws": draws, "seed": 1, "rows": rows}
    RAW.write_text(json.dumps(doc, indent=1))
    return doc


def report() -> str:
    doc = json.loads(RAW.read_text())
    L = ["# The curvature likelihood-ratio test on Gaussian nulls: its type-I error", "",
         "Rendered by `python validation/diagnosis/lr_calibration.py report` from "
         f"`lr_calibration.json` ({doc['draws']} draws per case, seed {doc['seed']}; the script's "
         "docstring describes the nulls). Share of draws with the one-sided p below each level; "
         "a calibrated test gives the level itself.", "",
         "| measured CoV | replicates | simulated seeds | "
         + " | ".join(f"separate, p < {a:g}" for a in THRESHOLDS) + " | "
         + " | ".join(f"pooled when equal, p < {a:g}" for a in THRESHOLDS) + " |",
         "|---|---|---|" + "---|" * (2 * len(THRESHOLDS))]
    for r in doc["rows"]:
        L.append(f"| {r['cov_measured']:.0%} | {r['replicates']} | {r['simulated_seeds']} | "
                 + " | ".join(f"{r['separate'][str(a)]:.4f}" for a in THRESHOLDS) + " | "
                 + " | ".join(f"{r['pooled_when_equal'][str(a)]:.4f}" for a in THRESHOLDS) + " |")
    L += ["", "The simulated seeds' CoV is 4 % in every case, so the first three rows have equal "
          "spreads and the others a measured spread 1.5 and 2 times the model's (the "
          "strength-scatter effect). rocklab runs the `separate` test.", ""]
    text = "\n".join(L)
    OUT.write_text(text)
    return text


if __name__ == "__main__":
    from validation.diagnosis.draws_cli import main  # the folder's shared command line

    main(__doc__, run, report, draws=4000)
