"""Tables name each property with its unit, from one mapping (rocklab.labels; issue 29)."""
from __future__ import annotations

from types import SimpleNamespace

from rocklab.data.dataset import PROPERTY_KEYS
from rocklab.labels import label, unit


def test_every_property_has_a_name_with_its_unit():
    assert [label(k) for k in PROPERTY_KEYS] == [
        "UCS [MPa]", "TS [MPa]", "E [GPa]", "ν [-]", "θ [°]", "C [MPa]"]
    # the paper's Table 5 columns read the same
    assert [label(k) for k in ("UCS_MPa", "TS_MPa", "E_GPa", "nu", "theta_deg", "C_MPa")] == [
        "UCS [MPa]", "TS [MPa]", "E [GPa]", "ν [-]", "θ [°]", "C [MPa]"]
    assert label("emod_gpa") == "E_c [GPa]" and label("pb_radius_multiplier") == "λ [-]"
    assert unit("n_cracks_shear") == "-" and unit("crack_band_angle_deg_post_peak") == "°"
    assert label("some_column") == "some_column"


def test_run_table_names_properties_with_units(capsys):
    from rocklab.cli import commands

    spec = SimpleNamespace(name="t", run=SimpleNamespace(packing_seeds=None))
    outcome = SimpleNamespace(spec=spec, tests=[], properties={"ucs_mpa": 150.0, "poisson": 0.2})
    commands._print_outcome(outcome, None)
    text = capsys.readouterr().out
    assert "UCS [MPa]" in text and "ν [-]" in text and "ucs_mpa" not in text
    rows = [{"property": "young_gpa", "measured": 24.16, "simulated": 24.0, "error_percent": 0.7,
             "simulated_sd": None}]
    commands._print_outcome(outcome, rows)
    assert "E [GPa]" in capsys.readouterr().out
