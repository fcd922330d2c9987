"""rocklab.programme.run_seed: one seed's lab programme, as calibration, studies and the
reference-set script call it."""
from __future__ import annotations

import math

from rocklab.programme import UCS_MEASURES, Programme, run_seed

#: Dang et al. 2021 Table 6 step 6 on the parallel bond's fields (specs/study_l32_paper.yaml)
STEP6 = {"emod_gpa": 17.5, "pb_emod_gpa": 10.5, "kratio": 2.1, "pb_kratio": 2.1,
         "pb_tensile_mpa": 85.0, "strength_ratio": 0.8, "friction": 0.5,
         "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3}


def test_run_seed_keeps_the_ucs_tests_other_readings_of_e_and_nu():
    out = run_seed("parallel_bond", STEP6, seed=1, fid="tiny", programme=Programme(tests=("ucs",)))
    props, measures = out["properties"], out["ucs_measures"]
    assert set(measures) == set(UCS_MEASURES)
    assert all(math.isfinite(v) for v in measures.values())
    # nu is the measurement circle's by default; the side gauges read the surface
    assert props["poisson"] == measures["poisson_circle"] != measures["poisson_gauges"]
    # past the elastic range the secant to the peak is softer than the secant at half of it
    assert measures["secant_young_gpa"] < props["young_gpa"]
    assert out["n_tests"] == 1 and "tensile_strength_mpa" not in props
