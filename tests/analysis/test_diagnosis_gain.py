"""Cross-validated held-out gain with a bootstrap interval (issue 14, deliverable 5).

Synthetic, no engine: peaks at 6 confinements; the "extension" moves the prediction by
``theta * x`` (x grows with sigma3, as a steeper envelope does); the base model is theta = 0 and
the search evaluated theta on a grid. A real gain (theta* = 1) must survive; on the null
(theta* = 0) the verdict must not, in at most 5 % of noise seeds (the interval is a 95 %
two-sided one, so its lower end is a 2.5 % one-sided bound).
"""
from __future__ import annotations

import numpy as np
import pytest

from rocklab.analysis.diagnosis.extension_fits import verdict
from rocklab.analysis.diagnosis.gain import cross_validated_gain

GRID = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.5])
X = np.linspace(1.0, 2.0, 6)  # one unit per confinement level


def _loss(theta, seed, noise=0.3):
    rng = np.random.default_rng(seed)
    y = theta * X + rng.normal(0.0, noise, X.size)
    return (y[:, None] - GRID[None, :] * X[:, None]) ** 2


def test_a_real_gain_survives_with_an_interval_above_zero():
    r = cross_validated_gain(_loss(1.0, 3), base=0, candidates=GRID, seed=0)
    assert r["n_folds"] == 6 and r["survives"] is True
    assert r["ci"][0] > 0 and r["ci"][0] <= r["held_out_gain"] <= r["ci"][1]
    # each fold chose its candidate on the other five levels: near the hidden theta = 1
    assert all(0.75 <= c <= 1.5 for c in r["chosen"])
    assert r["relative_gain"] > 0.5


def test_survival_rates_on_real_and_null_gains():
    real = [cross_validated_gain(_loss(1.0, s), seed=s)["survives"] for s in range(100)]
    null = [cross_validated_gain(_loss(0.0, s), seed=s)["survives"] for s in range(100)]
    assert sum(real) >= 95
    assert sum(null) <= 5


def test_null_gain_interval_includes_zero_and_few_folds_never_survive():
    r = cross_validated_gain(_loss(0.0, 7), seed=1)
    assert r["survives"] is False and r["ci"][0] <= 0.0 and "includes zero" in r["reason"]
    r = cross_validated_gain(_loss(1.0, 3)[:3], seed=1)
    assert r["survives"] is False and "only 3 folds" in r["reason"]
    # the interval is reproducible from its seed
    assert cross_validated_gain(_loss(1.0, 3), seed=5)["ci"] == cross_validated_gain(
        _loss(1.0, 3), seed=5)["ci"]


def test_verdict_survives_only_when_the_cross_validated_interval_excludes_zero():
    cv_yes = cross_validated_gain(_loss(1.0, 3), candidates=GRID)
    cv_no = cross_validated_gain(_loss(0.0, 7), candidates=GRID)
    fit = {"rms_before": 2.0, "rms_after": 1.0}  # a drop in RMS on the fitted data ...
    v = verdict({"fit": fit, "cross_validation": cv_yes})
    assert "survives" in v["verdict"] and v["held_out_gain_ci"] == cv_yes["ci"]
    v = verdict({"fit": fit, "cross_validation": cv_no})
    assert "does NOT survive" in v["verdict"]  # ... is not enough on its own
    v = verdict({"fit": fit})
    assert "survives" not in v["verdict"] and v["held_out_gain"] is None
    assert v["fit_gain"] == pytest.approx(1.0)


def test_scatter_gain_is_scored_by_leave_one_specimen_out_predictive_density():
    # the loss the strength_scatter extension cross-validates: each replicate's log strength
    # given the others of its group and a candidate's simulated seed spread
    from rocklab.analysis.diagnosis.extension_fits import _scatter_loss
    from rocklab.analysis.diagnosis.simulation import SimulatedSet
    from rocklab.analysis.synthetic import strength_factors

    def sim(cov, seed):
        rng = np.random.default_rng(seed)
        runs = [{"seed": s, "ucs": {"ucs_mpa": float(100 * f), "strain": [], "stress": [],
                                    "young_gpa": 40.0, "poisson": 0.2},
                 "triaxial": {20.0: float(200 * g)}}
                for s, f, g in zip(range(1, 9), strength_factors("lognormal", cov, 8, rng),
                                   strength_factors("lognormal", cov, 8, rng))]
        return SimulatedSet({}, runs, "closed form")

    candidates = [0.0, 0.08, 0.16]
    sims = [sim(c, 7) for c in (0.04, 0.08, 0.16)]  # the base model spreads 4 % by packing
    survived = {}
    for measured_cov in (0.04, 0.16):
        hits = 0
        for seed in range(40):
            rng = np.random.default_rng(100 + seed)
            groups = {("ucs", 0.0): list(100 * strength_factors("weibull", measured_cov, 5, rng)),
                      ("triaxial", 20.0): list(200 * strength_factors("weibull", measured_cov, 5, rng))}
            loss, units = _scatter_loss(groups, sims)
            assert len(units) == 10 and len(loss[0]) == 3
            hits += cross_validated_gain(loss, base=0, candidates=candidates, seed=seed)["survives"]
        survived[measured_cov] = hits
    assert survived[0.16] >= 36  # Weibull 16 % against a 4 % model: the gain is real
    assert survived[0.04] <= 2  # null: the model's own spread
