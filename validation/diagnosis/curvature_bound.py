"""What curvature the data can hold: rocklab's test against the best possible one (issue 14, item 4).

    python -m validation.diagnosis.curvature_bound run [--draws 500]   # curvature_bound.json
    python -m validation.diagnosis.curvature_bound report              # curvature_bound.md

Closed-form Hoek–Brown "measured" peaks (sigma_ci 100 MPa, m_i 10–30), log-normal replicate
scatter of CoV 3, 4 or 6 %, 2 or 3 replicates per confinement, at the confinements of
``curvature_fast.py`` (6 levels 10–50 MPa, i.e. up to 0.5 sigma_ci), with and without 2 UCS
peaks. The simulation: the model's straight Mohr–Coulomb line through the Hoek–Brown means (the
best a calibration of a model without curvature can do), 5 seeds with 4 % spread (the fast
fidelity's, ``curvature_fast.md``). For each design:

* ``bound``: the power of the most powerful test with the variances known and the alternative's
  shape known (:func:`rocklab.analysis.diagnosis.effects.curvature_power_bound`). No test does better.
* ``rocklab``: the share of ``draws`` realisations in which
  :func:`rocklab.analysis.diagnosis.effects.curvature_lr_test` (the test the diagnosis runs) gives a
  one-sided p below the level.

The level is 0.01 / 3, the first Holm step of the 3-check family the hb data sets of
``curvature_fast.md`` have at family-wise alpha 0.01. Where ``bound`` is high and ``rocklab`` is
not, the difference is what estimating the measured variance from the replicates costs (a Student
t with the replicates' degrees of freedom instead of a normal); no calibrated test avoids it
(``lr_calibration.md``: borrowing the model's variance inflates the type-I error).

The engine case ``hb20`` of ``curvature_fast.jsonl`` is evaluated the same way with its own
measured and simulated spreads and the curvature its simulated envelope shares.

Numbers from a seeded generator (seed 3): the same command gives the same file.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RAW = HERE / "curvature_bound.json"
OUT = HERE / "curvature_bound.md"
SIGMA_CI = 100.0
CONFINED = (10.0, 18.0, 26.0, 34.0, 42.0, 50.0)
DESIGNS = {"UCS + 6 confinements": (0.0,) + CONFINED, "6 confinements": CONFINED}
M_I = (10.0, 15.0, 20.0, 30.0)
COVS = (0.03, 0.04, 0.06)
REPLICATES = (2, 3)
SEEDS, SIM_COV = 5, 0.04
FAMILY, ALPHA = 3, 0.01


def hoek_brown(s3, m_i: float):
    return s3 + SIGMA_CI * np.sqrt(m_i * s3 / SIGMA_CI + 1.0)


def point(rng, levels, m_i, cov, reps, draws, *, sim_quadratic=0.0, sim_cov=SIM_COV,
          seeds=SEEDS, sim_means=None) -> dict:
    """One design: the bound and rocklab's detection rate. The simulated envelope is the
    Hoek–Brown means' straight line plus ``sim_quadratic`` sigma3^2, or ``sim_means`` [MPa] at
    ``levels`` as given (an engine run's level means, its whole shape)."""
    from rocklab.analysis.diagnosis.effects import curvature_lr_test, curvature_power_bound

    x = np.asarray(levels)
    hb = hoek_brown(x, m_i)
    k, b = np.polyfit(x, hb, 1)
    sim = (b + k * x + sim_quadratic * x ** 2) if sim_means is None else np.asarray(sim_means)
    level = ALPHA / FAMILY
    var = cov ** 2 * hb ** 2 / reps + sim_cov ** 2 * sim ** 2 / seeds
    bound = curvature_power_bound(x, hb - sim, var, level)
    hits = 0
    m3, t3 = np.repeat(x, reps), np.repeat(x, seeds)
    for _ in range(draws):
        m1 = np.repeat(hb, reps) * np.exp(rng.normal(0.0, cov, m3.size) - cov ** 2 / 2)
        t1 = np.repeat(sim, seeds) * np.exp(rng.normal(0.0, sim_cov, t3.size) - sim_cov ** 2 / 2)
        hits += curvature_lr_test(m3, m1, t3, t1)["p_value"] < level
    return {"m_i": m_i, "cov_measured": cov, "replicates": reps, "seeds": seeds,
            "cov_simulated": sim_cov, "simulated_quadratic_coef": sim_quadratic,
            "levels_mpa": x.tolist(), "bound": bound, "rocklab_hits": hits, "draws": draws}


#: engine data sets of curvature_fast.py: their Hoek–Brown m_i (replicate scatter 4 %, 2 replicates)
ENGINE_CASES = {"hb20": 20.0, "hb30": 30.0, **{f"hb30_s{k}": 30.0 for k in range(15, 27)}}
GENERATOR_COV = 0.04


def engine_cases(rng, draws: int) -> list[dict]:
    """Each engine data set twice: with the spreads the engine run measured, and with the
    generator's replicate scatter (4 %) in place of the 7-df estimate; both with the curvature
    the simulated envelope shares."""
    rows = [json.loads(x) for x in (HERE / "curvature_fast.jsonl").read_text().splitlines() if x]
    out = []
    for name, m_i in ENGINE_CASES.items():
        r = next((x for x in rows if x["data_set"] == name and "cov_measured" in x), None)
        if r is None:
            continue
        for label, cov in (("as measured", r["cov_measured"]), ("generator's", GENERATOR_COV)):
            e = point(rng, r["levels_mpa"], m_i, cov, 2, draws,
                      sim_quadratic=r["simulated_quadratic_coef"], sim_cov=r["cov_simulated"],
                      seeds=len(r["seeds"]), sim_means=r.get("simulated_level_means_mpa"))
            e["simulated_shape"] = ("level means" if r.get("simulated_level_means_mpa")
                                    else "line + quadratic")
            e.update(data_set=name, spread=label, commit=r["commit"], t=r["t"],
                     holm_p=r["holm_p"], found=r["curvature_found"])
            out.append(e)
    return out


def run(draws: int) -> dict:
    rng = np.random.default_rng(3)
    rows = []
    for design, levels in DESIGNS.items():
        for m_i in M_I:
            for cov in COVS:
                for reps in REPLICATES:
                    rows.append(dict(point(rng, levels, m_i, cov, reps, draws), design=design))
                    print(rows[-1], flush=True)
    doc = {"draws": draws, "seed": 3, "level": ALPHA / FAMILY, "family": FAMILY, "rows": rows,
           "engine": engine_cases(rng, draws)}
    RAW.write_text(json.dumps(doc, indent=1))
    return doc


def _tail_p(engine: list[dict]) -> float:
    """P(no more detections than the engine made), from the per-case rates (as measured)."""
    rows = [e for e in engine if e["spread"] == "as measured"]
    dist = np.zeros(len(rows) + 1)
    dist[0] = 1.0
    for e in rows:  # the Poisson-binomial distribution by convolution
        q = e["rocklab_hits"] / e["draws"]
        dist[1:] = dist[1:] * (1 - q) + dist[:-1] * q
        dist[0] *= 1 - q
    found = sum(bool(e["found"]) for e in rows)
    return float(dist[:found + 1].sum())


def _tail(engine: list[dict]) -> str:
    return f"{_tail_p(engine):.0%}"


def report() -> str:
    doc = json.loads(RAW.read_text())
    L = ["# What curvature the data hold: rocklab's test against the best possible test", "",
         "Rendered by `python validation/diagnosis/curvature_bound.py report` from "
         f"`curvature_bound.json` ({doc['draws']} realisations per design, seed {doc['seed']}; "
         "the script's docstring describes the data). Hoek–Brown peaks, sigma_ci 100 MPa, "
         "confinements 10–50 MPa (0.1–0.5 sigma_ci); the model's straight line, 5 seeds at 4 %. "
         f"Level {doc['level']:.4f} (family-wise 0.01, first Holm step of {doc['family']} checks). "
         "`bound`: power of the most powerful test with the variances and the alternative known "
         "(no test does better); `rocklab`: detection rate of the diagnosis's likelihood-ratio "
         "test.", ""]
    for design in DESIGNS:
        L += [f"## {design}", "",
              "| m_i | replicate CoV | " + " | ".join(f"{n} replicates: bound / rocklab"
                                                     for n in REPLICATES) + " |",
              "|---|---|" + "---|" * len(REPLICATES)]
        for m_i in M_I:
            for cov in COVS:
                cells = []
                for n in REPLICATES:
                    r = next(x for x in doc["rows"] if x["design"] == design and x["m_i"] == m_i
                             and x["cov_measured"] == cov and x["replicates"] == n)
                    cells.append(f"{r['bound']:.2f} / {r['rocklab_hits'] / r['draws']:.2f}")
                L.append(f"| {m_i:g} | {cov:.0%} | " + " | ".join(cells) + " |")
        L.append("")
    if doc.get("engine"):
        L += ["## The engine cases of `curvature_fast.md`", "",
              "2 replicates at UCS + 6 confinements, with the simulated spread and seeds of the "
              "engine run, and the simulated envelope's own shape (its level means, where the "
              "run recorded them; else a line plus its quadratic term): the curvature the model "
              "shares, which the residual test rightly does not count. Measured spread either as "
              "the run estimated it (7 degrees of freedom) or the generator's 4 %.", "",
              "| data set | m_i | measured CoV | simulated CoV | simulated quadratic term [1/MPa] "
              "| bound | rocklab | the engine run: t, Holm p, found |",
              "|---|---|---|---|---|---|---|---|"]
        for e in doc["engine"]:
            L.append(f"| {e['data_set']} ({e['spread']}) | {e['m_i']:g} | "
                     f"{e['cov_measured']:.1%} | {e['cov_simulated']:.1%} | "
                     f"{e['simulated_quadratic_coef']:.4f} | {e['bound']:.2f} | "
                     f"{e['rocklab_hits'] / e['draws']:.2f} | {e['t']:.2f}, {e['holm_p']:.3f}, "
                     f"{e['found']} (commit {e['commit']}) |")
        L.append("")
    def cell(design, m_i, cov, reps):
        r = next(x for x in doc["rows"] if x["design"] == design and x["m_i"] == m_i
                 and x["cov_measured"] == cov and x["replicates"] == reps)
        return r["bound"], r["rocklab_hits"] / r["draws"]

    with_ucs, without = list(DESIGNS)
    at4 = [cell(with_ucs, m, 0.04, 2) for m in M_I]
    gap = {n: np.mean([b - h for b, h in (cell(with_ucs, m, c, n) for m in M_I for c in COVS)])
           for n in REPLICATES}
    best_without = max(x["bound"] for x in doc["rows"] if x["design"] == without)
    L += ["## Reading", "",
          f"* {with_ucs}, 2 replicates, 4 % scatter: rocklab's test finds m_i "
          + ", ".join(f"{m:g}" for m in M_I) + " in "
          + ", ".join(f"{h:.0%}" for _, h in at4) + " of the realisations; the best possible "
          "test in " + ", ".join(f"{b:.0%}" for b, _ in at4) + ".",
          f"* {without} (no UCS peaks): no design in the table gives even the best test more "
          f"than {best_without:.0%}. A Hoek–Brown envelope bends most between 0 and 0.1 "
          "sigma_ci; without a peak there, 0.1–0.5 sigma_ci looks straight.",
          "* The gap between the best test and rocklab's is mostly what estimating the measured "
          "variance from the replicates costs (the quadratic against the exact Hoek–Brown shape "
          "loses 2–4 % of the signal): on average "
          + ", ".join(f"{gap[n]:.2f} with {n} replicates" for n in REPLICATES) + " (UCS + 6 "
          "confinements, over m_i and scatter). No calibrated test avoids it "
          "(`lr_calibration.md`).",
          *([] if not doc.get("engine") else [
              "* The engine cases, with the spreads each run measured: rocklab's test would find "
              "the curvature in "
              + f"{sum(e['rocklab_hits'] / e['draws'] for e in doc['engine'] if e['spread'] == 'as measured'):.1f}"
              + f" of {sum(e['spread'] == 'as measured' for e in doc['engine'])} on Gaussian "
              "data like theirs; the engine diagnosis found it in "
              + f"{sum(bool(e['found']) for e in doc['engine'] if e['spread'] == 'as measured')}. "
              f"With those rates, {_tail(doc['engine'])} of sets of "
              f"{sum(e['spread'] == 'as measured' for e in doc['engine'])} would find so few or "
              "fewer (Poisson-binomial), "
              + ("so the shortfall can be chance" if _tail_p(doc["engine"]) >= 0.05 else
                 "so chance does not explain the shortfall (below 5 %): the engine data hold "
                 "less curvature than Gaussian data with their spreads")
              + ("." if all(e.get("simulated_shape") == "level means" for e in doc["engine"])
                 else ". A possible systematic part, not measured here: the rates take the "
                      "simulated envelope's own bend from an unweighted fit, while the test "
                      "weighs the low confinements most.")]),
          "* Every curvature check in a diagnosis reports `detectable`: the smallest curvature "
          "drop it would find with 80 % probability on its data, so a \"not found\" says how "
          "much curvature it rules out.", ""]
    text = "\n".join(L)
    OUT.write_text(text)
    return text


if __name__ == "__main__":
    from validation.diagnosis.draws_cli import main  # the folder's shared command line

    main(__doc__, run, report, draws=500)
