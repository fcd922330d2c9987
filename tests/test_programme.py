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
    for key in ("properties", "ucs_measures", "ucs_failure", "triaxial", "n_tests"):
        assert stored[key] == plain[key], key  # bit for bit
    files = sorted(tmp_path.glob("*.json"))
    assert len(files) == 2  # one per lab test
    # small enough to commit with a calibration's record (no curves, cracks or frames)
    assert all(f.stat().st_size < 8_000 for f in files), [f.stat().st_size for f in files]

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


def test_a_stored_test_reads_back_to_the_same_bits_and_an_older_pickle_store_is_read(tmp_path):
    """The JSON record of a lab test (:func:`rocklab.programme.stored_record`) keeps every float
    to the last bit, NaN included, and the confined peaks as arrays; a store of pickles (the
    format of older builds) is still read."""
    import json
    import pickle

    import numpy as np

    from rocklab.labtests.base import TestResult
    from rocklab.programme import stored_record, stored_result, stored_test

    result = TestResult(test="triaxial", params={"confining_mpa": (5.0, 10.0)},
                        summary={"sigma1_peak_mpa": 0.1 + 0.2, "odd": float("nan")},
                        curves={"envelope_sigma3_mpa": np.array([5.0, 10.0]),
                                "envelope_sigma1_mpa": np.array([1 / 3, 2 / 3]),
                                "c5_axial_stress_mpa": np.arange(1000.0)},
                        checks={"force_balance": 1e-17}, warnings=["w"], wall_s=1.25, steps=7)
    back = stored_result(json.loads(json.dumps(stored_record(result, {"a": 1}))))
    assert back.summary["sigma1_peak_mpa"] == 0.1 + 0.2 and np.isnan(back.summary["odd"])
    assert set(back.curves) == {"envelope_sigma3_mpa", "envelope_sigma1_mpa"}
    assert back.curves["envelope_sigma1_mpa"].tolist() == [1 / 3, 2 / 3]
    assert (back.checks, back.warnings, back.wall_s, back.steps) == ({"force_balance": 1e-17},
                                                                     ["w"], 1.25, 7)
    data = Programme(("ucs",), ()).spec_data("parallel_bond", STEP6, 2, "tiny")
    one = dict(data, tests=data["tests"][:1])
    from rocklab import __version__
    from rocklab.jsonio import spec_sha256

    key = spec_sha256({"rocklab": __version__, "spec": one})
    with open(tmp_path / f"{key}.pkl", "wb") as fh:
        pickle.dump(result, fh)
    assert stored_test(one, tmp_path).summary["sigma1_peak_mpa"] == 0.1 + 0.2  # not run
