"""Fixtures of the spec tests: a valid run spec's text and a writer of spec files."""
from __future__ import annotations

import pytest


@pytest.fixture
def base_spec(run_spec_yaml) -> str:
    """The text of a valid run spec (edit it with ``str.replace`` or append to it): two
    specimens, the tests' parallel-bond material, a UCS and a Brazilian test."""
    return run_spec_yaml(
        "t", "  rect: {shape: rectangle, length_mm: 20, width_mm: 10}\n"
             "  disk: {shape: disk, diameter_mm: 12}\n",
        "  - {test: ucs, specimen: rect}\n"
        "  - test: brazilian\n    specimen: disk\n    platen_velocity_m_s: 0.1\n")


@pytest.fixture
def write_spec(tmp_path):
    """``write_spec(text, name="spec.yaml")``: ``text`` written to ``tmp_path / name``, whose
    path it returns."""
    def write(text: str, name: str = "spec.yaml"):
        p = tmp_path / name
        p.write_text(text)
        return p

    return write
