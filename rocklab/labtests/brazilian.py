"""Brazilian (diametral compression) test: TS = 2 P / (pi D t), Dang et al. 2021 eq. (4), at
the load P at which the disk splits (ISRM 1978: the load at failure).

A disk specimen is loaded between two flat frictionless platens closing at constant speed. The
loading goes on past the split, to the shared stop rule; the halves of a split disk, pressed on,
can carry more than the disk did (11 of 26 paper-geometry Brazilians of the Barun calibration;
validation/calibration/barun_auto/brazilian_first_peak.json), so P is the load at the first
peak after which the load falls by more than :data:`SPLIT_DROP` (:func:`first_peak`), not the
curve's maximum. Revision 1 of the test (:attr:`BrazilianTest.revision`) reported the maximum.
"""
from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np

from rocklab.labtests import form3d
from rocklab.labtests.base import (
    LabTestParams,
    TestContext,
    TestResult,
    between_platens,
    finish_result,
    load_between_platens,
    n_bonds,
    quasi_static_checks,
)


#: the fall of the load after a peak that marks the disk's split [-] (a fraction of the peak)
SPLIT_DROP = 0.10


def first_peak(stress, drop: float) -> tuple[float, int]:
    """The first local maximum of ``stress`` above 30 % of its maximum after which it falls
    below ``(1 - drop)`` of that maximum before exceeding it: (value, index). The maximum
    itself when no such fall comes first. The load at which a Brazilian disk splits, where the
    curve goes on (its halves pressed on) past the split."""
    best, at = -math.inf, 0
    floor = 0.3 * float(max(stress)) if len(stress) else 0.0
    for k, v in enumerate(stress):
        v = float(v)
        if v > best:
            best, at = v, k
        elif v < (1.0 - drop) * best and best > floor:
            return best, at
    return best, at


def split_index(stress) -> tuple[int, int]:
    """The indices of the maximum of a Brazilian's ``stress`` curve and of the load at which the
    disk split (:func:`first_peak` with :data:`SPLIT_DROP`; the same index when the curve has
    one peak)."""
    return int(np.argmax(stress)), first_peak(stress, SPLIT_DROP)[1]


class BrazilianParams(LabTestParams):
    """Brazilian test parameters (all of :class:`LabTestParams`)."""


class BrazilianTest:
    """Diametral compression of a disk."""

    name: ClassVar[str] = "brazilian"
    #: what the test reads from its curve: 1 TS at the curve's maximum (to commit 3b52179),
    #: 2 TS at the split (:func:`first_peak`). A stored result of another revision is run
    #: again (:func:`rocklab.programme.stored_test`); every result records it.
    revision: ClassVar[int] = 2
    Params: ClassVar = BrazilianParams
    shape: ClassVar[str] = "disk"
    #: its 3D form: the shape, the parameters it refuses (:mod:`rocklab.labtests.form3d`)
    in_3d: ClassVar = form3d.Form3D("disk3d")
    outputs: ClassVar[tuple[str, ...]] = ("tensile_strength_mpa", "peak_load_kn_per_m",
                                           "n_cracks_tensile", "n_cracks_shear")
    produces: ClassVar[dict[str, str]] = {"tensile_strength_mpa": "tensile_strength_mpa"}

    @form3d.on_3d(form3d.brazilian)
    def run(self, ctx: TestContext, params: BrazilianParams) -> TestResult:
        t0 = time.perf_counter()
        model, specimen = between_platens(ctx, params.specimen)
        diameter = specimen.width_m
        t = model.thickness_m
        bonds0 = n_bonds(model)
        # stress_area = D t, so "axial stress" is P/(D t); TS = (2/pi) of it at the split (eq. 4)
        record, frames = load_between_platens(model, params, self.name, ctx.progress,
                                              diameter * t)
        curves = record.arrays()
        stress = curves["axial_stress_mpa"]
        k, at = split_index(stress)
        checks, warnings = quasi_static_checks(record, at)
        if at < k:
            # the halves of a split disk, pressed on, can carry more than the disk did; the
            # load at failure is the split's (ISRM 1978), the maximum is kept for comparison
            warnings.append(
                f"the disk split at {float(stress[at]) * 2.0 / math.pi:.4g} MPa of TS (step "
                f"{int(curves['step'][at])}: the load then fell by more than "
                f"{SPLIT_DROP:.0%}), the TS reported; its halves, pressed on, carried up to "
                f"{float(stress[k]) * 2.0 / math.pi:.4g} MPa")
        split_load_n = float(stress[at]) * 1e6 * diameter * t
        summary = {
            "tensile_strength_mpa": 2.0 * split_load_n / (math.pi * diameter * t) / 1e6,
            "peak_load_kn_per_m": split_load_n / t / 1e3,
            "peak_axial_strain": float(curves["axial_strain"][at]),
            # what revision 1 reported: the same as TS unless the halves were loaded again
            "tensile_strength_at_maximum_mpa": float(stress[k]) * 2.0 / math.pi,
        }
        return finish_result(self.name, params, model, specimen, curves, summary, checks,
                             warnings, frames, t0, bonds0)
