"""Uniaxial compression (UCS, E, nu), after Dang et al. 2021 §2.1.2 and PFC's fistPkg.

Frictionless platens close at constant speed (ramped up at the start). Axial stress is the mean
platen force over the specimen width times thickness; axial strain comes from the platen gap;
lateral strain from the mean positions of gauge particles along both free sides (compression
positive, so lateral expansion is negative). The peak is the UCS; E and nu are taken at 50 % of
the UCS (eqs. 2–3), tangent moduli between 40 % and 60 % beside them.

A second measurement, inside the specimen, follows PFC's measurement circle: the best-fit
strain of the particles in a circle about the centre (:func:`~rocklab.labtests.base.best_fit_strain`),
recorded as ``circle_axial_strain`` and ``circle_lateral_strain``; ``poisson_circle`` is
``-eps_lat / eps_ax`` of that circle at 50 % of the UCS. Side gauges see surface spalling and
early cracks at the free sides as dilation; the circle does not, so the two differ once the
specimen cracks before half its peak. Measured (fast fidelity, 16 x 32 mm, seed 1, parallel bond
of Table 6 step 6 with phi_bar 60 deg, K_sigma 1.5, bonds at gaps up to 0.5 mean radii): with 5
cracks at half the peak the side gauges read nu = 1.30, the circle 0.240 (0.235 at 10 % of the
peak, where both agree within 0.02); with diffuse damage (phi_bar 85 deg, 443 cracks at half the
peak) both dilate, 0.62 and 0.51. So ``poisson`` is the circle's by default
(``poisson_from: side_gauges`` restores the gauges); both are reported, ``poisson_gauges`` and
``poisson_circle``.

The failure pattern (:func:`~rocklab.labtests.base.failure_pattern`) is in the summary: cracks
by mode, and the localization index and band angle of all cracks and of those formed after the
peak (the macroscopic fracture).
"""
from __future__ import annotations

import time
from typing import ClassVar, Literal

from pydantic import Field

from rocklab.labtests import form3d
from rocklab.labtests.base import (
    LabTestParams,
    TestContext,
    TestResult,
    between_platens,
    best_fit_strain,
    finish_result,
    failure_pattern,
    gauge_width_m,
    load_between_platens,
    measurement_circle,
    moduli_at_half_peak,
    n_bonds,
    quasi_static_checks,
    side_gauges,
)


class UCSParams(LabTestParams):
    """Uniaxial compression parameters (all of :class:`LabTestParams`, and where nu comes
    from)."""

    poisson_from: Literal["circle", "side_gauges"] = Field(
        "circle",
        description="which lateral strain gives 'poisson': the measurement circle inside the "
                    "specimen (default) or the gauge particles along the free sides")


class UCSTest:
    """Unconfined compression of a rectangular specimen."""

    name: ClassVar[str] = "ucs"
    Params: ClassVar = UCSParams
    shape: ClassVar[str] = "rectangle"
    #: its 3D form: the shape, the parameters it refuses (:mod:`rocklab.labtests.form3d`)
    in_3d: ClassVar = form3d.Form3D("cylinder", form3d.TWO_D_ONLY + ("poisson_from",))
    outputs: ClassVar[tuple[str, ...]] = (
        "ucs_mpa", "young_gpa", "poisson", "tangent_young_gpa", "secant_young_gpa",
        "tangent_poisson", "poisson_circle", "poisson_gauges", "peak_axial_strain",
        "n_cracks_tensile", "n_cracks_shear", "n_cracks_post_peak")
    produces: ClassVar[dict[str, str]] = {"ucs_mpa": "ucs_mpa", "young_gpa": "young_gpa",
                                          "poisson": "poisson"}
    # the localization indices and band angles of FAILURE_KEYS are in the summary too, but not
    # declared outputs: below 10 cracks they are NaN (no pattern to measure)

    @form3d.on_3d(form3d.ucs)
    def run(self, ctx: TestContext, params: UCSParams) -> TestResult:
        t0 = time.perf_counter()
        model, specimen = between_platens(ctx, params.specimen)
        width = specimen.width_m
        t = model.thickness_m
        band = 2.0 * float(specimen.radius.max())
        left, right = side_gauges(model, band)
        w0 = gauge_width_m(model, left, right)

        def lateral(m):
            # compression positive: expansion of the width is a negative lateral strain
            return (w0 - gauge_width_m(m, left, right)) / w0

        circle = measurement_circle(model)
        cx0, cy0 = model.particles.x[circle].copy(), model.particles.y[circle].copy()

        def inside(m):
            ax, lat = best_fit_strain(cx0, cy0, m.particles.x[circle], m.particles.y[circle])
            return {"circle_axial_strain": ax, "circle_lateral_strain": lat}

        bonds0 = n_bonds(model)
        record, frames = load_between_platens(model, params, self.name, ctx.progress,
                                              width * t, lateral=lateral, extra=inside)
        curves = record.arrays()
        mod = moduli_at_half_peak(curves["axial_strain"], curves["axial_stress_mpa"],
                                  curves["lateral_strain"])
        # nu of the measurement circle: its own axial strain against its lateral strain
        circ = moduli_at_half_peak(curves["circle_axial_strain"], curves["axial_stress_mpa"],
                                   curves["circle_lateral_strain"])
        k = int(curves["axial_stress_mpa"].argmax())
        checks, warnings = quasi_static_checks(record, k)
        summary = {
            "ucs_mpa": mod["peak_stress_mpa"],
            "young_gpa": mod["young_gpa"],
            "poisson": circ["poisson"] if params.poisson_from == "circle" else mod["poisson"],
            "tangent_young_gpa": mod["tangent_young_gpa"],
            "secant_young_gpa": mod["secant_young_gpa"],
            "tangent_poisson": mod["tangent_poisson"],
            "poisson_circle": circ["poisson"],
            "poisson_gauges": mod["poisson"],
            "peak_axial_strain": mod["peak_axial_strain"],
            **failure_pattern(model.cracks.as_arrays(), specimen.x, specimen.y, specimen.radius,
                              int(curves["step"][k])),
        }
        return finish_result(self.name, params, model, specimen, curves, summary, checks,
                             warnings, frames, t0, bonds0)
