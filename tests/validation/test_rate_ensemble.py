"""validation/quasistatic/rate_ensemble.py: the seed-paired verdict on a velocity halving."""
from __future__ import annotations

import math

import pytest


def _rows(ucs_fast, ucs_slow, test="ucs"):
    """UCS rows at 0.1 and 0.05 m/s for seeds 1..n (E and nu equal at both speeds)."""
    rows = []
    for seed, (fast, slow) in enumerate(zip(ucs_fast, ucs_slow), start=1):
        for v, ucs in ((0.1, fast), (0.05, slow)):
            rows.append(dict(test=test, loading="constant", platen_velocity_m_s=v, seed=seed,
                             steps=1000, wall_s=1.0, ucs_mpa=ucs, young_gpa=20.0, poisson=0.3))
    return rows


def test_a_change_whose_whole_interval_lies_outside_the_limit_fails(rate_ensemble):
    # the slow runs are 10 % weaker on every seed, give or take 1 %
    fast = [60.0, 62.0, 58.0, 61.0, 59.0, 60.5]
    slow = [f * (0.9 + 0.002 * (-1) ** i) for i, f in enumerate(fast)]
    ch = rate_ensemble.paired_changes(_rows(fast, slow), "constant", 0.1, 0.05)
    u = ch["ucs_mpa"]
    assert u["n_seeds"] == 6
    assert u["mean_percent"] == pytest.approx(-10.0, abs=0.1)
    assert u["ci95_high_percent"] < -2.0
    assert u["verdict"] == "fails"
    # E and nu did not change at all: their interval is a point at 0, inside the limit
    assert ch["young_gpa"]["verdict"] == "holds"
    assert ch["poisson"]["mean_percent"] == 0.0


def test_a_small_change_is_unresolved_while_the_scatter_straddles_the_limit(rate_ensemble):
    # mean change about 0 %, but seed-to-seed differences of +-6 %: the interval reaches past 2 %
    fast = [60.0, 60.0, 60.0, 60.0]
    slow = [63.6, 56.4, 63.0, 57.0]
    u = rate_ensemble.paired_changes(_rows(fast, slow), "constant", 0.1, 0.05)["ucs_mpa"]
    assert abs(u["mean_percent"]) < 1.0
    assert u["ci95_low_percent"] < -2.0 < 2.0 < u["ci95_high_percent"]
    assert u["verdict"] == "unresolved"
    # the same changes ten times smaller: the whole interval lies inside 2 %
    slow_small = [60 + (s - 60) / 10 for s in slow]
    u = rate_ensemble.paired_changes(_rows(fast, slow_small), "constant", 0.1, 0.05)["ucs_mpa"]
    assert u["verdict"] == "holds"


def test_the_interval_is_the_student_t_one_of_the_paired_differences(rate_ensemble):
    from scipy import stats

    fast = [50.0, 50.0, 50.0]
    slow = [49.0, 50.0, 51.5]   # changes -2, 0, +3 %
    u = rate_ensemble.paired_changes(_rows(fast, slow), "constant", 0.1, 0.05)["ucs_mpa"]
    d = [-2.0, 0.0, 3.0]
    mean = sum(d) / 3
    sd = math.sqrt(sum((x - mean) ** 2 for x in d) / 2)
    half = stats.t.ppf(0.975, 2) * sd / math.sqrt(3)
    assert u["mean_percent"] == pytest.approx(mean)
    assert u["ci95_low_percent"] == pytest.approx(mean - half)
    assert u["ci95_high_percent"] == pytest.approx(mean + half)


def test_only_seeds_run_at_both_speeds_are_paired(rate_ensemble):
    rows = _rows([60.0, 60.0, 60.0], [59.0, 59.0, 59.0])
    rows = [r for r in rows if not (r["seed"] == 3 and r["platen_velocity_m_s"] == 0.05)]
    doc = rate_ensemble.summarize(rows)
    (h,) = doc["halvings"]
    assert (h["from_m_s"], h["to_m_s"]) == (0.1, 0.05)
    assert h["changes"]["ucs_mpa"]["n_seeds"] == 2
    counts = {c["platen_velocity_m_s"]: c["n_seeds"] for c in doc["conditions"]}
    assert counts == {0.1: 3, 0.05: 2}


def test_other_schedules_are_compared_with_the_default_on_the_same_seeds(rate_ensemble):
    rows = _rows([60.0, 61.0, 62.0], [59.0, 60.0, 61.0])   # constant 0.1 and 0.05 (default)
    for seed, ucs in ((1, 59.5), (2, 60.5)):
        rows.append(dict(test="ucs", loading="adaptive", platen_velocity_m_s=0.05, seed=seed,
                         steps=900, wall_s=1.0, ucs_mpa=ucs, young_gpa=20.0, poisson=0.3))
    doc = rate_ensemble.summarize(rows)
    # constant 0.1 is the halving's, not repeated; adaptive 0.05 is paired on seeds 1 and 2
    (a,) = doc["against_default"]
    assert (a["loading"], a["platen_velocity_m_s"]) == ("adaptive", 0.05)
    u = a["changes"]["ucs_mpa"]
    assert u["n_seeds"] == 2
    assert u["mean_percent"] == pytest.approx(100 * (0.5 / 59 + 0.5 / 60) / 2)


def test_the_confined_peak_is_held_to_the_ucs_limit(rate_ensemble):
    t = "triaxial_10"
    assert rate_ensemble.TEST_OUTPUTS[t] == ("sigma1_peak_mpa",)
    rows = []
    for seed, (fast, slow) in enumerate([(140.0, 130.0), (142.0, 131.0), (139.0, 129.5)], 1):
        for v, peak in ((0.1, fast), (0.05, slow)):
            rows.append(dict(test=t, loading="constant", platen_velocity_m_s=v, seed=seed,
                             steps=1000, wall_s=1.0, sigma1_peak_mpa=peak))
    # the same peaks at 20 MPa, 5 % higher: each confinement is its own row
    rows += [dict(r, test="triaxial_20", sigma1_peak_mpa=1.05 * r["sigma1_peak_mpa"])
             for r in rows]
    (h,) = rate_ensemble.summarize(rows)["halvings"]
    c = h["changes"]["sigma1_peak_mpa at 10 MPa"]
    assert c["limit_percent"] == rate_ensemble.LIMITS["ucs_mpa"]
    assert c["mean_percent"] < -6 and c["verdict"] == "fails"
    c20 = h["changes"]["sigma1_peak_mpa at 20 MPa"]
    assert c20["n_seeds"] == 3
    assert c20["mean_percent"] == pytest.approx(c["mean_percent"])


def test_a_row_without_its_own_wall_time_is_counted_in_the_steps_not_the_wall(rate_ensemble):
    rows = _rows([60.0, 61.0], [59.0, 60.0])
    rows[0]["wall_s"] = None    # a row taken from a lab-programme run (rows_from_run)
    doc = rate_ensemble.summarize(rows)
    fast = next(c for c in doc["conditions"] if c["platen_velocity_m_s"] == 0.1)
    assert fast["n_seeds"] == 2 and fast["wall_s_median"] == 1.0


@pytest.mark.slow
def test_a_programme_runs_triaxial_stage_is_the_one_confinement_test(rate_ensemble, tmp_path):
    """rows_from_run takes a ``rocklab run`` with packing seeds apart into the ensemble's rows:
    each triaxial stage equals, to the last digit and step, the one-confinement test the
    ensemble itself runs on the same packing seed (a stage builds its model afresh)."""
    from pathlib import Path

    from rocklab.labtests.base import TestContext
    from rocklab.labtests.triaxial import TriaxialTest
    from rocklab.runner import control_from_spec, material_from_spec, run_spec
    from rocklab.results.store import RunWriter
    from rocklab.spec.models import load_run_spec
    from ruamel.yaml import YAML

    spec_path = tmp_path / "spec.yaml"
    YAML().dump({"schema_version": 1, "name": "stage-identity",
                 "specimens": {"rect": {"shape": "rectangle", "length_mm": 16, "width_mm": 8,
                                        "r_min_mm": 0.3, "r_ratio": 1.66, "seed": 1}},
                 "material": {"model": "parallel_bond", "emod_gpa": 17.5, "kratio": 2.1,
                              "pb_emod_gpa": 10.5, "pb_kratio": 2.1, "pb_tensile_mpa": 85.0,
                              "strength_ratio": 0.8, "friction": 0.5,
                              "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3},
                 "tests": [{"test": "triaxial", "specimen": "rect", "confining_mpa": [5, 10],
                            "platen_velocity_m_s": 0.2}],
                 "run": {"seed": 1, "packing_seeds": [2, 3]}}, spec_path)
    spec = load_run_spec(spec_path)
    out = tmp_path / "run"
    with RunWriter(out / "result.h5") as writer:
        outcome = run_spec(spec, on_test_done=writer.add_test, workers=1)
    rows = rate_ensemble.rows_from_run(Path(out), "barun")
    assert sorted((r["test"], r["seed"]) for r in rows) == [
        ("triaxial_10", 2), ("triaxial_10", 3), ("triaxial_5", 2), ("triaxial_5", 3)]
    assert all(r["wall_s"] is None and r["platen_velocity_m_s"] == 0.2 for r in rows)
    row = next(r for r in rows if r["test"] == "triaxial_10" and r["seed"] == 3)
    one = spec.model_copy(update={"specimens": {"rect": spec.specimens["rect"].model_copy(
        update={"seed": 3})}})
    ctx = TestContext(dict(one.specimens), material_from_spec(one)[0], control_from_spec(one),
                      seed=3)
    alone = TriaxialTest().run(ctx, TriaxialTest.Params(specimen="rect", confining_mpa=[10.0],
                                                        platen_velocity_m_s=0.2, frames=0))
    assert row["sigma1_peak_mpa"] == alone.summary["c10_sigma1_peak_mpa"]
    assert row["steps"] == alone.steps
    assert outcome.properties_per_seed[3]
