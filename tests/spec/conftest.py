"""Fixtures of the spec tests: a valid run spec's text and a writer of spec files."""
from __future__ import annotations

import pytest

#: a run spec that loads: two specimens, a parallel-bond material, a UCS and a Brazilian test
_BASE_SPEC = """\
schema_version: 1
name: t
specimens:
  rect: {shape: rectangle, length_mm: 20, width_mm: 10}
  disk: {shape: disk, diameter_mm: 12}
material:
  model: parallel_bond
  emod_gpa: 17.5
  kratio: 2.1
  pb_emod_gpa: 10.5
  pb_kratio: 2.1
  pb_tensile_mpa: 85.0
  strength_ratio: 0.8
  friction: 0.5
  pb_friction_angle_deg: 45.0
  pb_radius_multiplier: 1.0
tests:
  - {test: ucs, specimen: rect}
  - test: brazilian
    specimen: disk
    platen_velocity_m_s: 0.1
"""


@pytest.fixture
def base_spec() -> str:
    """The text of a valid run spec (edit it with ``str.replace`` or append to it)."""
    return _BASE_SPEC


@pytest.fixture
def write_spec(tmp_path):
    """``write_spec(text, name="spec.yaml")``: ``text`` written to ``tmp_path / name``, whose
    path it returns."""
    def write(text: str, name: str = "spec.yaml"):
        p = tmp_path / name
        p.write_text(text)
        return p

    return write
