"""The direct-tension plugin: rocklab's conformance kit, registration, and its physics."""
from __future__ import annotations

import warnings

import pytest

from rocklab import plugins
from rocklab.spec.models import build_run_model
from rocklab.testing import (
    SMOKE_MATERIAL,
    check_lab_test,
    smoke_context,
    smoke_material,
    smoke_specimen,
)
from rocklab_pointload import DirectTensionTest

#: careful loading for the physical checks: slow grips, fine sampling of the peak
CAREFUL = dict(platen_velocity_m_s=0.05, chunk_steps=10, frames=0)


def _run(material=None, specimen_seed: int = 1, **params):
    spec = smoke_specimen("rectangle").model_copy(update={"seed": specimen_seed})
    ctx = smoke_context({"rect": spec}, material, seed=1)
    test = DirectTensionTest()
    return test.run(ctx, test.Params(specimen="rect", **{**CAREFUL, **params}))


def test_passes_rocklabs_conformance_kit():
    report = check_lab_test(DirectTensionTest, registered_as="direct_tension")
    res = report.result
    assert res.summary["direct_tensile_strength_mpa"] > 0
    assert "params_reject_unknown_key" in report.checks and "reproducible" in report.checks


def test_is_found_through_its_entry_point():
    info = plugins.labtests.info("direct_tension")
    assert info.obj is DirectTensionTest
    assert info.provenance() == {"name": "direct_tension", "group": "rocklab.labtests",
                                 "package": "rocklab-pointload", "version": "0.1.0"}


def test_a_run_spec_can_name_it():
    spec = build_run_model().model_validate({
        "name": "dt",
        "specimens": {"rect": {"shape": "rectangle", "length_mm": 16, "width_mm": 8}},
        "material": {"model": "parallel_bond", **SMOKE_MATERIAL},
        "tests": [{"test": "direct_tension", "specimen": "rect", "grip_depth": 1.5}],
    })
    assert spec.tests[0].grip_depth == 1.5
    with pytest.raises(Exception, match="grip_dept"):
        build_run_model().model_validate({
            "name": "dt", "specimens": {"rect": {"shape": "rectangle", "length_mm": 16,
                                                 "width_mm": 8}},
            "material": {"model": "parallel_bond", **SMOKE_MATERIAL},
            "tests": [{"test": "direct_tension", "specimen": "rect", "grip_dept": 1.5}],
        })


@pytest.mark.parametrize("specimen_seed", [1, 2])
def test_strength_scales_linearly_with_bond_strength(specimen_seed):
    """Doubling the bond strengths (tensile and, through K_sigma, cohesive) at fixed geometry,
    stiffness and seed doubles the direct tensile strength: bond breakage is the only
    non-linearity before the peak, and it sets in at a load proportional to the strengths. The
    elastic response is untouched."""
    weak = _run(smoke_material(pb_tensile_mpa=85.0), specimen_seed)
    strong = _run(smoke_material(pb_tensile_mpa=170.0), specimen_seed)
    ratio = (strong.summary["direct_tensile_strength_mpa"]
             / weak.summary["direct_tensile_strength_mpa"])
    assert ratio == pytest.approx(2.0, rel=0.05)
    assert strong.summary["tensile_young_gpa"] == pytest.approx(
        weak.summary["tensile_young_gpa"], rel=0.03)


def test_strength_is_the_peak_grip_force_over_the_cross_section():
    res = _run()
    width_m = res.summary["section_width_mm"] * 1e-3
    thickness_m = smoke_specimen("rectangle").thickness_m
    assert width_m == pytest.approx(8e-3, rel=0.05)  # the packed width of the 8 mm specimen
    peak_n = res.summary["peak_force_kn_per_m"] * 1e3 * thickness_m
    assert res.summary["direct_tensile_strength_mpa"] == pytest.approx(
        peak_n / (width_m * thickness_m) / 1e6, rel=1e-6)
    # quasi-static: both grips carry the same force at half the peak
    assert res.checks["force_imbalance_at_half_peak"] < 0.02
    # the grips pulled apart: extension and tension are positive, the run stopped post-peak
    assert res.summary["peak_axial_strain"] > 0
    assert res.curves["axial_stress_mpa"][-1] < 0.7 * res.summary["direct_tensile_strength_mpa"]


def test_bonds_break_in_tension_when_the_shear_strength_holds():
    """With a low bond friction angle the Mohr-Coulomb shear strength stays above the tensile
    one under tension (c - sigma tan(phi) > 0 up to sigma_c), so direct tension breaks bonds
    mostly in tension. (With the paper's phi_bar = 85 deg, bonds in tension fail by the shear
    criterion instead.)"""
    res = _run(smoke_material(pb_friction_angle_deg=30.0))
    assert res.summary["n_cracks_tensile"] > res.summary["n_cracks_shear"]


def test_grips_must_leave_a_gauge_length():
    short = smoke_specimen("rectangle").model_copy(update={"length_mm": 10.0})
    ctx = smoke_context({"short": short})
    with pytest.raises(ValueError, match="gauge length"):
        DirectTensionTest().run(ctx, DirectTensionTest.Params(specimen="short", grip_depth=4.0))


def test_progress_is_reported_in_tension():
    seen = []

    class Progress:
        def update(self, test, axial_strain, stress_mpa):
            seen.append((test, axial_strain, stress_mpa))

    spec = smoke_specimen("rectangle")
    ctx = smoke_context({"rect": spec})
    ctx.progress = Progress()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        DirectTensionTest().run(ctx, DirectTensionTest.Params(specimen="rect", frames=0,
                                                              platen_velocity_m_s=0.2,
                                                              chunk_steps=100))
    assert seen and all(name == "direct_tension" for name, _, _ in seen)
    assert max(s for _, _, s in seen) > 0 and seen[-1][1] > 0


def test_its_property_is_a_calibration_target_with_no_change_to_rocklab():
    """A third party's declared property (``produces``) reaches rocklab's calibration: the
    calibrator runs this plugin's test for it, at the search geometry, and scores against it
    (issue 30 item 1)."""
    from rocklab.analysis.calibration import CalibrationOptions, Calibrator
    from rocklab.runner import property_sources

    assert property_sources()["direct_tensile_strength_mpa"] == [
        ("direct_tension", "direct_tensile_strength_mpa")]
    cal = Calibrator({"direct_tensile_strength_mpa": 5.0, "young_gpa": 20.0},
                     CalibrationOptions(seeds=(1,), fidelity="tiny", max_iterations=1,
                                        search="newton"),
                     log=lambda m: None)
    assert cal._tests() == ("ucs", "direct_tension")
    res = cal.run()
    simulated = res.final.mean["direct_tensile_strength_mpa"]
    assert simulated > 0 and res.n_simulated_tests == 2
    error = res.errors_percent()["direct_tensile_strength_mpa"]
    assert error == pytest.approx(100 * abs(simulated - 5.0) / 5.0)
