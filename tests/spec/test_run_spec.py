"""Run specs: plugin-validated parameters, error messages with file, line and field."""
from __future__ import annotations

import textwrap

import pytest

from rocklab.spec.loader import SpecError
from rocklab.spec.models import load_run_spec, run_schema, spec_hash


def test_the_shipped_specs_load():
    for name in ("barun_dolomite", "barun_dolomite_paper_step6", "quick_demo"):
        spec = load_run_spec(f"specs/{name}.yaml")
        assert spec.tests[0].test == "ucs"


def test_plugin_parameter_error_names_file_line_and_field(tmp_path, base_spec, write_spec):
    p = write_spec(base_spec.replace("platen_velocity_m_s: 0.1", "platen_velocity_m_s: -0.1"))
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    msg = str(exc.value)
    assert f"{p}:21: tests[1].brazilian.platen_velocity_m_s: must be > 0 (got -0.1)" in msg


def test_unknown_plugin_lists_the_available_ones(tmp_path, base_spec, write_spec):
    p = write_spec(base_spec.replace("test: brazilian", "test: brazillian"))
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    from rocklab import plugins

    names = ", ".join(plugins.labtests.names())  # built-ins plus any installed plugin
    assert "brazilian" in names and "ucs" in names
    assert f"unknown lab test 'brazillian'; available: {names}" in str(exc.value)


def test_unknown_key_and_wrong_specimen_shape(tmp_path, base_spec, write_spec):
    with pytest.raises(SpecError, match=r"material.parallel_bond: unknown key .youngs."):
        load_run_spec(write_spec(base_spec.replace("  kratio: 2.1", "  kratio: 2.1\n  youngs: 3")))
    with pytest.raises(SpecError, match="needs a disk specimen"):
        load_run_spec(write_spec(base_spec.replace("specimen: disk", "specimen: rect")))


def test_non_physical_material_is_rejected(tmp_path, base_spec, write_spec):
    with pytest.raises(SpecError, match=r"material.parallel_bond.pb_radius_multiplier: must be > 0"):
        load_run_spec(write_spec(base_spec.replace("pb_radius_multiplier: 1.0",
                                                    "pb_radius_multiplier: 0")))


def test_hash_changes_with_content_and_schema_lists_plugins(tmp_path, base_spec, write_spec):
    a = load_run_spec(write_spec(base_spec))
    b = load_run_spec(write_spec(base_spec.replace("emod_gpa: 17.5", "emod_gpa: 17.6")))
    assert spec_hash(a) != spec_hash(b)
    assert "triaxial" in str(run_schema())


def test_loading_schedule_is_checked_at_the_spec_boundary(tmp_path, base_spec, write_spec):
    ok = load_run_spec(write_spec(base_spec.replace("{test: ucs, specimen: rect}",
                                                     "{test: ucs, specimen: rect, loading: adaptive}")))
    assert ok.tests[0].loading == "adaptive" and ok.tests[1].loading == "constant"
    p = write_spec(base_spec.replace("{test: ucs, specimen: rect}",
                                      "{test: ucs, specimen: rect, loading: fast}"))
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    assert (f"{p}:18: tests[0].ucs.loading: must be one of 'adaptive' or 'constant' "
            f"(got 'fast')") in str(exc.value)
