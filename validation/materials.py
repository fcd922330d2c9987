"""The materials the validation scripts simulate, named once so that their raw files, the
reports rendered from them and the tests that replay them agree on what was run."""
from __future__ import annotations

BASE = dict(emod_gpa=20.0, kratio=2.0, pb_emod_gpa=12.0, pb_kratio=2.0, pb_tensile_mpa=60.0,
            strength_ratio=1.0, friction=0.5, pb_friction_angle_deg=30.0,
            pb_radius_multiplier=1.0)
"""The diagnosis's base material: a parallel bond at tiny-fidelity strengths. The engine-data
diagnoses (interlock_tiny, interlock_fast, interlock_flat_joint, the engine baseline of power)
and tests/analysis/test_diagnosis*.py simulate it, with or without a hidden mechanism."""
