"""Calibration recovers a hidden parameter set from the engine's own results (tiny specimens)."""
from __future__ import annotations

import math

import pytest

from rocklab.analysis.calibration import Calibrator, reachability, regression_start

TRUTH = dict(emod_gpa=20.0, kratio=2.0, pb_emod_gpa=12.0, pb_kratio=2.0, pb_tensile_mpa=60.0,
             strength_ratio=1.0, friction=0.5, pb_friction_angle_deg=30.0,
             pb_radius_multiplier=1.0)
SEEDS = (11, 12, 13)


def test_calibration_recovers_hidden_targets_within_5_percent():
    # "measured" = the engine itself at TRUTH, averaged over the same three packings; TS is left
    # out here: 10 mm disks (tiny fidelity) hold ~200 particles and their TS scatters by tens
    # of per cent between seeds
    probe = Calibrator({"ucs_mpa": 1, "young_gpa": 1, "poisson": 0.2}, seeds=SEEDS,
                       fidelity="tiny", tests=("ucs",), log=lambda m: None)
    truth = probe.evaluate(TRUTH)
    targets = {k: truth.mean[k] for k in ("ucs_mpa", "young_gpa", "poisson")}
    start = dict(TRUTH, emod_gpa=8.0, pb_emod_gpa=4.8, kratio=1.3, pb_kratio=1.3,
                 pb_tensile_mpa=25.0)
    cal = Calibrator(targets, seeds=SEEDS, fidelity="tiny", start=start, max_iterations=6,
                     tests=("ucs",), log=lambda m: None)
    res = cal.run()
    assert res.converged, res.errors_percent()
    assert max(res.errors_percent().values()) <= 5.0
    # the exact scalings recover the moduli and strength; nu pins k_n/k_s
    assert res.final.params["emod_gpa"] == pytest.approx(20.0, rel=0.08)
    assert res.final.params["kratio"] == pytest.approx(2.0, rel=0.15)
    assert res.n_simulated_tests == len(res.history) * len(SEEDS)
    assert len(res.history) <= 6


def test_reachability_flags_barun_friction_angle_and_cohesion():
    # Barun dolomite (Dang et al. 2021 Table 1) against the paper's own PFC2D design (Table 5)
    targets = {"ucs_mpa": 159.65, "tensile_strength_mpa": 7.84, "young_gpa": 24.16,
               "poisson": 0.238, "friction_angle_deg": 53.77, "cohesion_mpa": 21.52}
    notes = {n["target"]: n for n in reachability(targets)}
    # Table 5's theta spans 17.91–47.14 deg: 53.77 lies 14 % above its top
    assert notes["friction_angle_deg"]["reachable"] is False
    assert notes["friction_angle_deg"]["design_range"] == [17.91, 47.14]
    # UCS/TS = 20.4 is inside Table 5's 11.2–30.4 range
    assert notes["ucs_over_ts"]["reachable"] is True
    # a straight MC line through UCS at 53.77 deg has C = 26.1 MPa, not 21.52
    c_line = 159.65 * (1 - math.sin(math.radians(53.77))) / (2 * math.cos(math.radians(53.77)))
    assert notes["cohesion_mpa"]["consistent_value"] == pytest.approx(c_line)
    assert notes["cohesion_mpa"]["reachable"] is False


def test_regression_start_inverts_eqs_11_and_13():
    p = regression_start({"ucs_mpa": 159.65, "young_gpa": 24.16, "friction_angle_deg": 40.0})
    lam = p["pb_radius_multiplier"]
    assert 2.12 * p["pb_tensile_mpa"] + 141.15 * lam - 127.85 == pytest.approx(159.65)
    assert 0.56 * p["emod_gpa"] + 1.0 * p["pb_emod_gpa"] + 23.32 * lam - 21.90 == pytest.approx(24.16)
