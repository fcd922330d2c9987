"""Uniaxial compression (UCS, E, nu), after Dang et al. 2021 §2.1.2 and PFC's fistPkg.

Frictionless platens close at constant speed (ramped up at the start). Axial stress is the mean
platen force over the specimen width times thickness; axial strain comes from the platen gap;
lateral strain from the mean positions of gauge particles along both free sides (compression
positive, so lateral expansion is negative). The peak is the UCS; E and nu are taken at 50 % of
the UCS (eqs. 2–3), tangent moduli between 40 % and 60 % beside them.
"""
from __future__ import annotations

import time
from typing import ClassVar

from rocklab.labtests.base import (
    LabTestParams,
    TestContext,
    TestResult,
    add_platens,
    finish_result,
    gauge_width_m,
    load_between_platens,
    moduli_at_half_peak,
    n_bonds,
    quasi_static_checks,
    side_gauges,
)


class UCSParams(LabTestParams):
    """Uniaxial compression parameters (all of :class:`LabTestParams`)."""


class UCSTest:
    """Unconfined compression of a rectangular specimen."""

    name: ClassVar[str] = "ucs"
    Params: ClassVar = UCSParams
    shape: ClassVar[str] = "rectangle"
    outputs: ClassVar[tuple[str, ...]] = (
        "ucs_mpa", "young_gpa", "poisson", "tangent_young_gpa", "secant_young_gpa",
        "tangent_poisson", "peak_axial_strain", "n_cracks_tensile", "n_cracks_shear")

    def run(self, ctx: TestContext, params: UCSParams) -> TestResult:
        t0 = time.perf_counter()
        model, specimen = ctx.model(params.specimen)
        width = specimen.width_m
        t = model.thickness_m
        add_platens(model, width)
        band = 2.0 * float(specimen.radius.max())
        left, right = side_gauges(model, band)
        w0 = gauge_width_m(model, left, right)

        def lateral(m):
            # compression positive: expansion of the width is a negative lateral strain
            return (w0 - gauge_width_m(m, left, right)) / w0

        bonds0 = n_bonds(model)
        record, frames = load_between_platens(model, params, self.name, ctx.progress,
                                              width * t, lateral=lateral)
        curves = record.arrays()
        mod = moduli_at_half_peak(curves["axial_strain"], curves["axial_stress_mpa"],
                                  curves["lateral_strain"])
        k = int(curves["axial_stress_mpa"].argmax())
        checks, warnings = quasi_static_checks(record, k)
        summary = {
            "ucs_mpa": mod["peak_stress_mpa"],
            "young_gpa": mod["young_gpa"],
            "poisson": mod["poisson"],
            "tangent_young_gpa": mod["tangent_young_gpa"],
            "secant_young_gpa": mod["secant_young_gpa"],
            "tangent_poisson": mod["tangent_poisson"],
            "peak_axial_strain": mod["peak_axial_strain"],
        }
        return finish_result(self.name, params, model, specimen, curves, summary, checks,
                             warnings, frames, t0, bonds0)
