"""Closed-form checks of rocklab.analysis.diagnosis.effects and the synthetic generators (fast)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rocklab.analysis.diagnosis import MeasuredView, SimulatedSet, run_effects
from rocklab.analysis.diagnosis.effects import (crack_closure_test, envelope_curvature_test, fit_closure,
                                      strength_ratio_test, strength_scatter_test)
from rocklab.analysis.synthetic import (ClosedFormProgramme, envelope_dataset, hoek_brown_sigma1,
                                        programme_dataset, scatter_dataset, toe_curve,
                                        toe_dataset)
from rocklab.data.dataset import DatasetError, load_dataset

LINEAR = toe_curve(0.0, 10.0, 40.0, 100.0, 0.0, 200, seed=0)  # the model's toe-free curve


def _closure(eps_c, noise=10e-6, seed=1, **kw):
    df = toe_curve(eps_c, 10.0, 40.0, 100.0, noise, 120, seed=seed)
    return crack_closure_test(df.axial_strain, df.axial_stress_mpa, LINEAR.axial_strain,
                              LINEAR.axial_stress_mpa, **kw)


# ---- crack closure ----------------------------------------------------------------------------
def test_closure_law_fit_recovers_the_toe_of_the_notes_experiment():
    # notes §3.8: sigma 1-100 MPa, E = 60 GPa, sigma_c = 15 MPa, 3 µε noise, eps_c = 1e-4
    rng = np.random.default_rng(0)
    sig = np.linspace(1, 100, 120)
    eps = sig / 60e3 + 1e-4 * (1 - np.exp(-sig / 15)) + rng.normal(0, 3e-6, sig.size)
    f = fit_closure(sig, eps)
    assert f["eps_c"] == pytest.approx(1e-4, rel=0.15)
    assert f["sigma_c_mpa"] == pytest.approx(15, rel=0.3)
    assert f["p_value"] < 1e-20 and f["delta_bic"] > 100
    null = fit_closure(sig, sig / 60e3 + rng.normal(0, 3e-6, sig.size))
    assert null["delta_bic"] < 10


def test_closure_detected_well_above_and_not_well_below_the_threshold():
    # validation/diagnosis/sensitivity.md: at 10 µε noise the threshold is eps_c ~ 1e-4
    for seed in range(5):
        assert _closure(4e-4, seed=seed).detected is True
        assert _closure(5e-6, seed=seed).detected is False
        assert _closure(0.0, seed=seed).detected is False


def test_closure_null_false_positive_rate_at_most_5_percent():
    hits = sum(bool(_closure(0.0, seed=100 + s).detected) for s in range(40))
    assert hits <= 2


def test_closure_effect_size_recovered_within_25_percent():
    r = _closure(2e-4, noise=3e-6, seed=3)
    assert r.detected
    assert r.evidence["eps_c"] == pytest.approx(2e-4, rel=0.25)
    # a toe makes E_s50 < E_t50 (notes §4.1)
    assert r.evidence["secant_over_tangent_measured"] < 0.95


def test_closure_not_testable_with_too_few_points():
    df = toe_curve(2e-4, 10.0, 40.0, 100.0, 5e-6, 12, seed=0)
    r = crack_closure_test(df.axial_strain, df.axial_stress_mpa)
    assert r.detected is None
    assert "curve points" in r.reason and "need >= 10" in r.reason


def test_closure_not_testable_when_the_toe_region_is_not_sampled():
    df = toe_curve(2e-4, 10.0, 40.0, 100.0, 5e-6, 200, seed=0)
    keep = df.axial_stress_mpa > 20  # the curve starts at 20 % of the peak
    r = crack_closure_test(df.axial_strain[keep], df.axial_stress_mpa[keep])
    assert r.detected is None and "toe region" in r.reason


def test_closure_a_toe_the_model_shares_is_not_a_finding():
    df = toe_curve(2e-4, 10.0, 40.0, 100.0, 5e-6, 120, seed=4)
    model = toe_curve(2e-4, 10.0, 40.0, 100.0, 0.0, 200, seed=0)
    alone = crack_closure_test(df.axial_strain, df.axial_stress_mpa)
    assert alone.detected is True
    r = crack_closure_test(df.axial_strain, df.axial_stress_mpa, model.axial_strain,
                           model.axial_stress_mpa)
    assert r.detected is False


# ---- envelope curvature --------------------------------------------------------------------------
def _peaks(m_i, top=0.6, cov=0.03, seed=0, reps=3, levels=6):
    rng = np.random.default_rng(seed)
    s3 = np.repeat(np.linspace(0, top * 100, levels), reps)
    mean = hoek_brown_sigma1(s3, 100.0, m_i) if m_i else 100 + 4.6 * s3
    return s3, mean * (1 + cov * rng.standard_normal(s3.size))


def test_envelope_curvature_detected_for_hoek_brown_and_not_for_a_line():
    sim3 = np.repeat(np.linspace(0, 60, 6), 5)
    sim1 = 100 + 4.6 * sim3
    for seed in range(4):
        s3, s1 = _peaks(30, seed=seed)
        r = envelope_curvature_test(s3, s1, sim3, sim1)
        assert r.detected is True, r.reason
        assert r.evidence["residual"]["quadratic_coef"] < 0
        assert r.evidence["delta_bic_hb_vs_mc"] > 0
        # Dang's symptom: |misfit of the model's straight line| grows with sigma3
        assert r.evidence["spearman_abs_residual_vs_sigma3"]["rho"] > 0
        s3, s1 = _peaks(0, seed=seed)
        assert envelope_curvature_test(s3, s1, sim3, sim1).detected is False


def test_envelope_not_testable_with_small_range_or_few_confinements():
    s3, s1 = _peaks(30, top=0.15)
    r = envelope_curvature_test(s3, s1)
    assert r.detected is None and "range too small" in r.reason and "0.15" in r.reason
    s3, s1 = _peaks(30, levels=2)
    r = envelope_curvature_test(s3, s1)
    assert r.detected is None and "2 distinct confinement" in r.reason


# ---- strength scatter ------------------------------------------------------------------------
def _groups(cov, n, seed, mean=100.0, k=2):
    rng = np.random.default_rng(seed)
    return {g: list(mean * np.exp(cov * rng.standard_normal(n))) for g in range(k)}


def test_scatter_detected_when_replicates_spread_more_than_seeds():
    r = strength_scatter_test(_groups(0.20, 6, 1), _groups(0.04, 6, 2, mean=80))
    assert r.detected is True
    assert r.evidence["cov_ratio"] > 2.5 and r.evidence["p_value"] < 0.01
    assert "levene" in r.evidence and "bartlett" in r.evidence
    r = strength_scatter_test(_groups(0.04, 6, 3), _groups(0.04, 6, 4, mean=80))
    assert r.detected is False


def test_scatter_not_testable_with_two_replicates():
    r = strength_scatter_test(_groups(0.2, 2, 1), _groups(0.04, 6, 2))
    assert r.detected is None and "replicate" in r.reason


# ---- strength ratio --------------------------------------------------------------------------
def test_strength_ratio_against_the_reachable_range():
    # ranges as the diagnosis passes them (a family's measured reach); here the parallel bond's
    # reach table on the default genesis, rocklab/data/reach/parallel_bond.csv
    from rocklab.analysis.diagnosis.checks import family_reach

    reach, _ = family_reach("parallel_bond")
    kw = dict(design_ratio_range=reach["ucs_over_ts"],
              design_friction_range=reach["friction_angle_deg"])
    hi = reach["ucs_over_ts"][1]
    assert strength_ratio_test(160.0, 160.0 / (1.2 * hi), **kw).detected is True
    assert strength_ratio_test(160.0, 160.0 / hi, **kw).detected is False
    r = strength_ratio_test(159.65, 7.84, friction_angle_deg=53.77, **kw)  # Barun dolomite
    assert r.detected is True and "UCS/TS" in r.reason and "friction angle" in r.reason
    assert r.evidence["ucs_over_ts"]["p_value"] is None  # summary values: deterministic
    assert r.evidence["outside_directions"] == ["above", "above"]
    # replicates give a one-sided t test against the range edge
    rng = np.random.default_rng(0)
    u = 160 * np.exp(0.05 * rng.standard_normal(5))
    t = 4 * np.exp(0.05 * rng.standard_normal(5))
    r = strength_ratio_test(u, t, **kw)
    assert r.detected is True and r.evidence["ucs_over_ts"]["p_value"] < 0.01
    # outside the range but the test not significant: said so, not "within reach" (issue 29)
    u = 127 * np.exp(0.4 * rng.standard_normal(3))
    t = 10 * np.exp(0.4 * rng.standard_normal(3))
    r = strength_ratio_test(u, t, design_ratio_range=(4.66, 9.19))
    assert r.evidence["ucs_over_ts"]["outside"] and r.evidence["ucs_over_ts"]["p_value"] >= 0.01
    assert r.detected is False and "within reach" not in r.reason
    assert r.reason.startswith("not significantly outside the reach: ")
    assert "above the reachable 4.66–9.19" in r.reason and "but not significantly" in r.reason
    # inside the range: within reach
    r = strength_ratio_test(80.0, 10.0, design_ratio_range=(4.66, 9.19))
    assert r.detected is False and r.reason == "within reach: UCS/TS 8 vs 4.66–9.19"
    # what the calibrated model itself reaches is reachable
    assert strength_ratio_test(160.0, 4.0, simulated_ratio=[39.0, 41.0], **kw).detected is False
    assert strength_ratio_test(160.0, None, **kw).detected is None
    # without a reach table (another genesis) only the simulation decides; with neither the
    # ratio cannot be judged
    assert strength_ratio_test(160.0, 8.0, simulated_ratio=[19.0, 21.0]).detected is False
    assert strength_ratio_test(160.0, 8.0, simulated_ratio=[12.0]).detected is True
    r = strength_ratio_test(160.0, 8.0)
    assert r.detected is None and "no reach known" in r.reason


def test_intercept_ratio_against_the_reachable_range():
    from rocklab.analysis.diagnosis.effects import intercept_ratio_test

    r = intercept_ratio_test(0.824, design_range=(1.06, 1.21), simulated_ratio=1.1)
    assert r.detected is True and r.evidence["intercept_ratio"]["direction"] == "below"
    assert r.evidence["intercept_ratio"]["range_with_margin"] == pytest.approx([0.954, 1.331])
    assert intercept_ratio_test(0.824, design_range=(1.06, 1.21), simulated_ratio=0.85).detected is False
    assert intercept_ratio_test(0.824, simulated_ratio=0.8).detected is False
    assert intercept_ratio_test(0.824).detected is None
    # above the reach: a concave envelope, left to envelope_curvature (recorded, not found)
    r = intercept_ratio_test(1.8, design_range=(1.06, 1.21))
    assert r.detected is False and r.evidence["intercept_ratio"]["direction"] == "above"
    assert "envelope_curvature" in r.reason
    assert intercept_ratio_test(None, design_range=(1.0, 1.2)).detected is None
    # from individual peaks: a one-sided t test of log R against the lower edge
    r = intercept_ratio_test(0.85, design_range=(1.06, 1.21), se_log=(0.02, 10))
    assert r.detected is True and r.evidence["p_value"] < 0.01 and not r.evidence["deterministic_finding"]
    r = intercept_ratio_test(0.85, design_range=(1.06, 1.21), se_log=(0.2, 10))
    assert r.detected is False and "not significantly" in r.reason


# ---- the orchestration on closed-form data: exactly the hidden effect -----------------------
def _fake_sim(curve_eps_c=0.0, seeds=6, cov=0.04, seed=0, conf=(), ts=10.0):
    rng = np.random.default_rng(seed)
    runs = []
    for s in range(seeds):
        df = toe_curve(curve_eps_c, 10.0, 40.0, 100.0, 0.0, 200, seed=0)
        k = math.exp(cov * rng.standard_normal())
        r = {"seed": s + 1,
             "ucs": {"strain": (df.axial_strain * k).tolist(), "stress": (df.axial_stress_mpa * k).tolist(),
                     "ucs_mpa": 100 * k, "young_gpa": 40.0, "poisson": 0.2},
             "tensile_strength_mpa": ts * math.exp(cov * rng.standard_normal())}
        if conf:
            r["triaxial"] = {c: (100 + 4.6 * c) * math.exp(cov * rng.standard_normal()) for c in conf}
        runs.append(r)
    return SimulatedSet({}, runs, "closed-form")


def test_run_effects_names_exactly_the_hidden_toe(tmp_path, paper_table5_reach):
    ds = toe_dataset(tmp_path / "toe", eps_c=3e-4, n_specimens=4, seed=1, ucs_cov=0.03)
    found = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(ds), _fake_sim(),
                                                 design_ranges=paper_table5_reach)}
    assert found["crack_closure"] is True
    assert [e for e, d in found.items() if d] == ["crack_closure"]
    null = toe_dataset(tmp_path / "null", eps_c=0.0, n_specimens=4, seed=2, ucs_cov=0.03)
    found = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(null), _fake_sim(),
                                                 design_ranges=paper_table5_reach)}
    assert not any(found.values())
    assert found["envelope_curvature"] is None  # no confinement at all: not testable


def test_run_effects_names_exactly_the_hidden_curvature(tmp_path, paper_table5_reach):
    conf = (12.0, 24.0, 36.0, 48.0, 60.0)
    ds = envelope_dataset(tmp_path / "hb", 100.0, 25.0, (0,) + conf, replicates=3, cov=0.03, seed=1)
    res = {r.effect: r for r in run_effects(MeasuredView.from_dataset(ds), _fake_sim(conf=conf),
                                                 design_ranges=paper_table5_reach)}
    assert res["envelope_curvature"].detected is True
    assert [e for e, r in res.items() if r.detected] == ["envelope_curvature"]
    assert res["crack_closure"].detected is None  # peaks only: no curves
    lin = envelope_dataset(tmp_path / "mc", 100.0, None, (0,) + conf, replicates=3, cov=0.03,
                           seed=2, friction_angle_deg=40.0)
    res = {r.effect: r for r in run_effects(MeasuredView.from_dataset(lin), _fake_sim(conf=conf),
                                                 design_ranges=paper_table5_reach)}
    assert not any(r.detected for r in res.values())


def test_programme_dataset_hides_a_toe_and_a_curvature_and_nothing_else(tmp_path, paper_table5_reach):
    # the data set benchmarks/diagnose_fast.py times: 3 curves, 12 triaxial + 3 UCS peaks
    conf = (10.0, 20.0, 35.0, 50.0)
    ds = programme_dataset(tmp_path / "both", ClosedFormProgramme(eps_c=3e-4, m_i=15.0), seed=0)
    assert sum(s.curve is not None for s in ds.specimens) == 3
    assert sum(s.test in ("ucs", "triaxial") for s in ds.specimens) == 15
    res = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(ds), _fake_sim(conf=conf),
                                                 design_ranges=paper_table5_reach)}
    assert [e for e, d in res.items() if d] == ["crack_closure", "envelope_curvature"]
    null = programme_dataset(tmp_path / "null", ClosedFormProgramme(eps_c=0.0, m_i=None, tensile_mpa=10.0),
                             seed=1)
    assert any(s.test == "brazilian" for s in null.specimens)
    res = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(null), _fake_sim(conf=conf),
                                                 design_ranges=paper_table5_reach)}
    assert not any(res.values()), res


def test_run_effects_names_exactly_the_hidden_scatter(tmp_path, paper_table5_reach):
    ds = scatter_dataset(tmp_path / "sc", 100.0, 0.25, 10.0, n=6, seed=1)
    res = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(ds), _fake_sim(),
                                                 design_ranges=paper_table5_reach)}
    assert [e for e, d in res.items() if d] == ["strength_scatter"]
    ds = scatter_dataset(tmp_path / "sc0", 100.0, 0.04, 10.0, n=6, seed=2)
    res = {r.effect: r.detected for r in run_effects(MeasuredView.from_dataset(ds), _fake_sim(),
                                                 design_ranges=paper_table5_reach)}
    assert not any(res.values())


# ---- bad input --------------------------------------------------------------------------------
def test_malformed_curve_is_a_dataset_error_naming_file_row_and_column(tmp_path):
    toe_dataset(tmp_path / "bad", eps_c=1e-4, n_specimens=1, seed=0)
    f = tmp_path / "bad" / "ucs_U1.csv"
    lines = f.read_text().splitlines()
    lines[3] = lines[3].split(",")[0] + ",abc"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(DatasetError) as exc:
        load_dataset(tmp_path / "bad")
    e = exc.value
    assert e.row == 3 and e.column == "axial_stress_mpa" and "ucs_U1.csv" in str(e)


# ---- curvature with the simulation's own variance (issue 14, deliverable 4) -------------------
def test_curvature_lr_test_finds_hoek_brown_with_2_replicates_where_the_f_test_does_not():
    # 2 replicates at 0 and 5 confinements up to 0.5 sigma_ci (issue 14's example), m_i = 10,
    # 3 % scatter; the simulation: a straight line, 6 seeds with 4 % spread, at the same levels
    from rocklab.analysis.diagnosis.effects import curvature_lr_test

    levels = np.array([0, 10, 20, 30, 40, 50.0])
    lr_hits = f_hits = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        s3 = np.repeat(levels, 2)
        s1 = hoek_brown_sigma1(s3, 100.0, 10.0) * (1 + 0.03 * rng.standard_normal(s3.size))
        t3 = np.repeat(levels, 6)
        t1 = (90 + 4.0 * t3) * np.exp(0.04 * rng.standard_normal(t3.size))
        r = envelope_curvature_test(s3, s1, t3, t1)
        lr_hits += bool(r.detected)
        assert r.evidence["likelihood_ratio"]["df_measured"] == 6
        f_hits += r.evidence["residual"]["p_value"] < 0.01 and r.evidence["residual"]["quadratic_coef"] < 0
    assert lr_hits >= 16 and lr_hits > f_hits, (lr_hits, f_hits)
    # on a straight measured envelope the one-sided LR test stays at its level
    false = 0
    for seed in range(100):
        rng = np.random.default_rng(1000 + seed)
        s3 = np.repeat(levels, 2)
        s1 = (100 + 4.6 * s3) * (1 + 0.03 * rng.standard_normal(s3.size))
        t3 = np.repeat(levels, 6)
        t1 = (90 + 4.0 * t3) * np.exp(0.04 * rng.standard_normal(t3.size))
        false += curvature_lr_test(s3, s1, t3, t1)["p_value"] < 0.01
    assert false <= 4  # nominal 1 of 100; P(> 4 | 1 %) < 0.4 %


def test_curvature_power_bound_is_the_power_of_the_known_variance_test():
    # the Neyman-Pearson test with known variances: statistic <P_perp d_obs, P_perp d>_W /
    # ||P_perp d||_W is N(||P_perp d||_W, 1) under the alternative, N(0, 1) under the line
    from scipy import stats

    from rocklab.analysis.diagnosis.effects import curvature_power_bound

    x = np.array([0.0, 10, 18, 26, 34, 42, 50])
    hb = hoek_brown_sigma1(x, 100.0, 15.0)
    d = hb - np.polyval(np.polyfit(x, hb, 1), x)
    var = (0.07 * hb) ** 2 / 2
    level = 0.01 / 3
    bound = curvature_power_bound(x, d, var, level)
    w = 1 / var
    X = np.column_stack([np.ones(x.size), x])
    proj = lambda y: y - X @ np.linalg.solve((X.T * w) @ X, (X.T * w) @ y)
    dp = proj(d)
    norm = math.sqrt(np.sum(w * dp ** 2))
    rng = np.random.default_rng(4)
    obs = d + rng.normal(0.0, np.sqrt(var), (4000, x.size))
    stat = np.array([np.sum(w * proj(y) * dp) / norm for y in obs])
    rate = float(np.mean(stat > stats.norm.ppf(1 - level)))
    assert 0.2 < bound < 0.8  # a design where the check can fail both ways
    assert abs(rate - bound) < 4 * math.sqrt(bound * (1 - bound) / 4000), (rate, bound)


def test_detectable_quadratic_is_found_at_its_power():
    # curvature of exactly the detectable size (its standard error from the true variances)
    # is found by the test about 80 % of the time
    from rocklab.analysis.diagnosis.effects import curvature_lr_test, detectable_quadratic, quadratic_wls

    levels = np.array([0.0, 10, 20, 30, 40, 50])
    rng = np.random.default_rng(0)
    line = 100 + 4.0 * levels
    s3, t3 = np.repeat(levels, 3), np.repeat(levels, 6)
    a, b = 0.03 ** 2 * line ** 2 / 3, 0.03 ** 2 * line ** 2 / 6
    _, cov, _ = quadratic_wls(levels, np.zeros(levels.size), a + b)
    df = np.sum(a + b) ** 2 / (np.sum(a) ** 2 / 12 + np.sum(b) ** 2 / 30)  # Welch, as the test
    q = detectable_quadratic(math.sqrt(cov[2, 2]), df, 0.01)
    hits = 0
    for _ in range(400):
        m1 = np.repeat(line - q * levels ** 2, 3) * np.exp(0.03 * rng.standard_normal(s3.size))
        z1 = np.repeat(line, 6) * np.exp(0.03 * rng.standard_normal(t3.size))
        hits += curvature_lr_test(s3, m1, t3, z1)["p_value"] < 0.01
    assert 0.65 <= hits / 400 <= 0.92, hits


def test_a_curvature_miss_says_what_it_could_have_found():
    levels = np.array([0.0, 10, 20, 30, 40, 50])
    rng = np.random.default_rng(2)
    s3, t3 = np.repeat(levels, 2), np.repeat(levels, 5)
    s1 = (100 + 4.6 * s3) * np.exp(0.04 * rng.standard_normal(s3.size))
    t1 = (95 + 4.6 * t3) * np.exp(0.04 * rng.standard_normal(t3.size))
    r = envelope_curvature_test(s3, s1, t3, t1)
    det = r.evidence["detectable"]
    assert r.detected is False and det["power"] == 0.8
    assert det["quadratic_coef"] < 0 and det["curvature_drop_mpa"] < 0
    # the same data with 3 replicates rule out a smaller curvature
    s3b = np.repeat(levels, 3)
    s1b = (100 + 4.6 * s3b) * np.exp(0.04 * rng.standard_normal(s3b.size))
    det3 = envelope_curvature_test(s3b, s1b, t3, t1).evidence["detectable"]
    assert abs(det3["curvature_drop_mpa"]) < abs(det["curvature_drop_mpa"])


def _convex_case(q, slope=4.0, seed=1):
    rng = np.random.default_rng(seed)
    levels = np.array([0.0, 10.0, 20.0, 35.0, 50.0])
    s3 = np.repeat(levels, 3)
    s1 = (100 + slope * s3 + q * s3 ** 2) * (1 + 0.02 * rng.standard_normal(s3.size))
    t3 = np.repeat(levels, 6)
    t1 = (100 + 4.0 * t3) * (1 + 0.02 * rng.standard_normal(t3.size))
    return s3, s1, t3, t1


def test_envelope_convexity_finds_a_convex_residual_and_not_a_slope_or_a_concave_one():
    from rocklab.analysis.diagnosis.effects import envelope_convexity_test

    found = envelope_convexity_test(*_convex_case(0.02))
    assert found.detected is True and found.evidence["likelihood_ratio"]["quadratic_coef"] > 0
    # a steeper straight envelope (a friction angle the base misses) is a slope, not convexity
    steeper = envelope_convexity_test(*_convex_case(0.0, slope=5.0))
    assert steeper.detected is False and steeper.evidence["p_value"] > 0.05
    # a concave (Hoek-Brown-like) residual is the curvature check's, never this one's
    concave = envelope_convexity_test(*_convex_case(-0.02))
    assert concave.detected is False and concave.evidence["p_value"] > 0.9
    # false alarms on straight data stay near alpha over many noise draws
    hits = sum(bool(envelope_convexity_test(*_convex_case(0.0, seed=s)).detected)
               for s in range(200))
    assert hits <= 8   # alpha 0.01: expected 2 of 200; P(more than 8) = 2e-4 (binomial)


def test_envelope_convexity_is_not_testable_without_the_data_it_needs():
    from rocklab.analysis.diagnosis.effects import envelope_convexity_test

    s3, s1, t3, t1 = _convex_case(0.02)
    assert envelope_convexity_test(s3, s1, None, None).detected is None
    low = s3 < 20  # confinements up to 10 MPa only: 0.1 sigma_ci
    assert envelope_convexity_test(s3[low], s1[low], t3, t1).detected is None
