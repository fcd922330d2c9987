"""rocklab.programme: the lab programme of one packing seed as a run spec, run by run_spec, the
one path of ``rocklab run``, calibration, diagnosis and studies (issue 30 item 1)."""
from __future__ import annotations

import math

import pytest

from rocklab.programme import UCS_MEASURES, Fidelity, Programme, run_programme

#: Dang et al. 2021 Table 6 step 6 on the parallel bond's fields (specs/study_l32_paper.yaml)
STEP6 = {"emod_gpa": 17.5, "pb_emod_gpa": 10.5, "kratio": 2.1, "pb_kratio": 2.1,
         "pb_tensile_mpa": 85.0, "strength_ratio": 0.8, "friction": 0.5,
         "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3}


def test_a_programme_is_a_run_spec_of_its_tests_on_the_specimens_of_their_shapes():
    spec = Programme(("ucs", "brazilian", "triaxial"), (5.0, 10.0)).run_spec(
        "parallel_bond", STEP6, seed=7, geometry="fast", genesis={"installation_gap_ratio": 0.3})
    assert [t.test for t in spec.tests] == ["ucs", "brazilian", "triaxial"]
    assert [t.specimen for t in spec.tests] == ["rect", "disk", "rect"]
    assert list(spec.tests[2].confining_mpa) == [5.0, 10.0]
    rect, disk = spec.specimens["rect"], spec.specimens["disk"]
    assert (rect.width_mm, rect.length_mm, disk.diameter_mm) == (16.0, 32.0, 20.0)
    assert rect.seed == disk.seed == spec.run.seed == 7
    assert rect.installation_gap_ratio == disk.installation_gap_ratio == 0.3
    assert all(t.frames == 0 and t.platen_velocity_m_s == 0.05 for t in spec.tests)


def test_a_geometry_of_the_users_own_sizes_and_only_the_specimens_used():
    own = Fidelity("nx-core", 54.0, 135.0, 54.0)  # 54 mm cores at L/D 2.5
    spec = Programme(("ucs",)).run_spec("parallel_bond", STEP6, seed=1, geometry=own)
    assert list(spec.specimens) == ["rect"]
    assert (spec.specimens["rect"].width_mm, spec.specimens["rect"].length_mm) == (54.0, 135.0)
    # a confined test without confinements is left out, and counted out
    assert Programme(("ucs", "triaxial"), ()).n_tests == 1
    assert Programme(("ucs", "triaxial"), (5.0, 10.0, 20.0)).n_tests == 4


def test_a_bad_parameter_is_a_spec_error_naming_the_field():
    from rocklab.spec.loader import SpecError

    with pytest.raises(SpecError, match=r"material\.parallel_bond\.kratio"):
        Programme(("ucs",)).run_spec("parallel_bond", dict(STEP6, kratio=-1.0), 1, "tiny")


def test_a_seed_keeps_the_ucs_tests_other_readings_of_e_and_nu():
    out = run_programme(Programme(tests=("ucs",)).spec_data("parallel_bond", STEP6, 1, "tiny"))
    props, measures = out["properties"], out["ucs_measures"]
    assert set(measures) == set(UCS_MEASURES)
    assert all(math.isfinite(v) for v in measures.values())
    # nu is the measurement circle's by default; the side gauges read the surface
    assert props["poisson"] == measures["poisson_circle"] != measures["poisson_gauges"]
    # past the elastic range the secant to the peak is softer than the secant at half of it
    assert measures["secant_young_gpa"] < props["young_gpa"]
    assert out["n_tests"] == 1 and "tensile_strength_mpa" not in props


@pytest.mark.slow
def test_a_seed_is_the_numbers_of_rocklab_run_on_the_same_spec():
    from rocklab.runner import run_spec

    programme = Programme(("ucs", "triaxial"), (5.0, 10.0))
    data = programme.spec_data("parallel_bond", STEP6, 3, "tiny")
    record = run_programme(data)
    outcome = run_spec(programme.run_spec("parallel_bond", STEP6, 3, "tiny"))
    for key, value in outcome.properties.items():
        assert record["properties"][key] == value  # bit for bit: one path
    peaks = {float(s3): record["properties"][f"sigma1_at_{s3:g}_mpa"] for s3 in (5.0, 10.0)}
    assert record["triaxial"] == peaks and record["n_tests"] == 3


@pytest.mark.slow
def test_a_store_keeps_every_finished_lab_test_and_gives_the_same_numbers(tmp_path, monkeypatch):
    """A killed calibration resumes without losing a finished lab test: with a store each
    test of the programme runs as its own one-test spec (the same numbers) and is kept; run
    again, nothing is run (issue 28 item 6)."""
    import rocklab.runner as runner

    data = Programme(("ucs", "triaxial"), (5.0, 10.0)).spec_data("parallel_bond", STEP6, 2, "tiny")
    plain = run_programme(data)
    stored = run_programme(data, store=str(tmp_path))
    assert stored["properties"] == plain["properties"]
    assert stored["ucs_measures"] == plain["ucs_measures"]
    assert len(list(tmp_path.glob("*.pkl"))) == 2  # one per lab test

    def no_run(*args, **kwargs):
        raise AssertionError("a stored lab test was run again")

    monkeypatch.setattr(runner, "run_spec", no_run)
    again = run_programme(data, store=str(tmp_path))
    assert again["properties"] == plain["properties"]
    # each lab test's own wall time is kept with it: a resumed calibration's CPU time counts
    # a test read back at what it took when it ran (calibration.json's cost)
    assert [t["test"] for t in stored["tests_wall_s"]] == ["ucs", "triaxial"]
    assert [t["n_tests"] for t in stored["tests_wall_s"]] == [1, 2]
    assert all(t["wall_s"] > 0 for t in stored["tests_wall_s"])
    assert again["tests_wall_s"] == stored["tests_wall_s"]
