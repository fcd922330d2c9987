"""One Effect object per effect (issue 12): check, cause and extension together;
an effect whose extension does not exist yet; the interlock findings (strength ratio, envelope intercept) sent to the flat joint (issue 11)."""
from __future__ import annotations

import pytest

from rocklab.analysis.diagnosis import effects as fx
from rocklab.analysis.diagnosis import (CATALOGUE, FLAT_JOINT, Effect, Extension, get_effect,
                                        register_effect)
from rocklab.analysis.diagnosis.checks import family_reach
from rocklab.analysis.diagnosis.extension_fits import ExtensionRun
from rocklab.analysis.diagnosis.pipeline import fit_extensions
from rocklab.analysis.diagnosis.effects import EffectResult


def test_catalogue_holds_each_effect_with_its_check_cause_and_extension():
    assert tuple(CATALOGUE) == ("crack_closure", "envelope_curvature", "envelope_convexity",
                                "strength_scatter", "strength_ratio", "envelope_intercept")
    for name, eff in CATALOGUE.items():
        assert eff.name == name and callable(eff.check) and eff.cause
        assert eff.extension is not None and eff.extension.available
    assert CATALOGUE["crack_closure"].extension.contact_model == "pb_microcracks"
    assert CATALOGUE["envelope_curvature"].extension.parameters == ("rolling_friction",)
    # a convex residual (confined strength gained faster than the model's) is interlock: the
    # rolling-resistance extension, fitted to the confined peaks
    assert CATALOGUE["envelope_convexity"].extension.contact_model == "pb_rolling"
    with pytest.raises(ValueError, match="already registered"):
        register_effect(CATALOGUE["crack_closure"])
    with pytest.raises(KeyError, match="unknown effect"):
        get_effect("dilatancy")


def test_an_effect_can_name_an_extension_before_it_exists(tmp_path):
    planned = Extension("clumps", ("clump_size",), "grain shape: clumps (planned)", None, "clumps")
    eff = Effect("envelope_slope", lambda m, s, c: EffectResult("envelope_slope", True, {}, "steeper"),
                 "no grain interlock", planned)
    register_effect(eff)
    try:
        assert tuple(CATALOGUE)[-1] == "envelope_slope"
        run = ExtensionRun(None, {}, [1], "tiny", ("ucs",), ())
        (rec,) = fit_extensions([EffectResult("envelope_slope", True, {}, "steeper")], run)
        assert rec["contact_model"] == "clumps" and "not available yet" in rec["verdict"]
    finally:
        del CATALOGUE["envelope_slope"]


def test_the_interlock_findings_share_the_flat_joint_extension():
    assert FLAT_JOINT.available and FLAT_JOINT.contact_model == "flat_joint"
    from rocklab import plugins

    assert "flat_joint" in plugins.contact_models.names()
    for name in ("strength_ratio", "envelope_intercept"):
        assert CATALOGUE[name].extension is FLAT_JOINT


def test_a_friction_angle_below_the_reach_is_not_sent_to_interlock():
    reach, _ = family_reach("parallel_bond")
    lo, hi = reach["friction_angle_deg"]
    # Dunnville sandstone's kind: theta below the family's measured reach minus 10 %
    r = fx.strength_ratio_test(None, None, friction_angle_deg=0.85 * lo, design_friction_range=(lo, hi))
    assert r.detected is True and r.evidence["outside_directions"] == ["below"]
    cause, ext = get_effect("strength_ratio").resolve(r)
    assert "pore collapse" in cause and not ext.available
    # above the reach (Barun dolomite, 53.8 deg) it is the flat joint
    r = fx.strength_ratio_test(None, None, friction_angle_deg=53.77, design_friction_range=(lo, hi))
    assert r.detected is True
    assert get_effect("strength_ratio").resolve(r)[1].contact_model == "flat_joint"
    run = ExtensionRun(None, {}, [1], "tiny", ("ucs",), ())
    below = fx.strength_ratio_test(None, None, friction_angle_deg=0.8 * lo,
                                   design_friction_range=(lo, hi))
    (rec,) = fit_extensions([below], run)
    assert "declared discrepancy" in rec["verdict"] and rec["findings"] == ["strength_ratio"]


def test_a_concave_envelope_that_rises_too_slowly_is_not_sent_to_rolling_resistance():
    # Dunnville sandstone's kind: the measured envelope bends down and its residual against
    # the model falls with sigma3 (the rock gains less strength with confinement); rolling
    # resistance would steepen the model further, so no extension in rocklab is proposed
    eff = get_effect("envelope_curvature")
    falling = EffectResult("envelope_curvature", True, {"residual": {"linear_coefs": [5.0, -1.4]}}, "")
    cause, ext = eff.resolve(falling)
    assert "pore collapse" in cause and not ext.available
    rising = EffectResult("envelope_curvature", True, {"residual": {"linear_coefs": [5.0, 0.3]}}, "")
    assert eff.resolve(rising)[1].contact_model == "pb_rolling"
    run = ExtensionRun(None, {}, [1], "tiny", ("ucs",), ())
    (rec,) = fit_extensions([falling], run)
    assert "declared discrepancy" in rec["verdict"]
