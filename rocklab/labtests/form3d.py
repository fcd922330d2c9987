"""The 3D form of the ``ucs``, ``brazilian`` and ``triaxial`` lab-test plugins (issue 31 item 3):
a spec selects it by the specimen's shape (``cylinder``, ``disk3d``), and the plugin runs the
3D procedure of :mod:`rocklab.labtests.ucs3d` on the spec's material in its 3D form
(:func:`rocklab.contact.law.model3d_of`).

The test's parameters are the plugin's own (:class:`~rocklab.labtests.base.LabTestParams`): the
3D procedure reads the ones it shares with it (platen speed, ramp, chunk, stop rules; the
triaxial's confinements and servo), and a spec that sets one it has no use for
(:data:`TWO_D_ONLY`: the adaptive schedule, frames, the side gauges) is refused at load
(:mod:`rocklab.spec.models`). The 3D-only controls keep their defaults: 20,000 relaxation steps
after bonding, a lateral boundary of 24 facets (:class:`~rocklab.labtests.ucs3d.UCS3Params`,
:class:`~rocklab.labtests.ucs3d.Triaxial3Params`).

The result is a :class:`~rocklab.labtests.base.TestResult` like the 2D one, with the same
summary keys for the properties the test ``produces`` (``ucs_mpa``, ``young_gpa``,
``poisson``; ``tensile_strength_mpa``; the confined peaks ``c<MPa>_sigma1_peak_mpa`` and the
envelope points), so ``rocklab run``, ``summary.json`` and the comparison with a data set read
a 3D run as a 2D one. ``params["dimension"]`` is 3 and ``params["contact_model_3d"]`` names the
3D form of the material that ran. The 3D tests keep no frames and no crack
log yet (their crack count is in the summary, ``n_cracks``).
"""
from __future__ import annotations

import functools
import time
from typing import Any, NamedTuple

import numpy as np

from rocklab.genesis.specimen3d import Specimen3Spec
from rocklab.labtests.base import TestContext, TestResult

#: the loading parameters of :class:`~rocklab.labtests.base.LabTestParams` that only the 2D
#: procedure reads; set in a spec on a 3D specimen, they are an error, not silently dropped
TWO_D_ONLY = ("loading", "elastic_velocity_factor", "transition_steps", "frames")


class Form3D(NamedTuple):
    """What a lab-test plugin declares of its 3D form (its ``in_3d`` class attribute): the
    specimen shape it runs on, and its parameters the 3D procedure refuses (a spec that sets
    one on a 3D specimen is an error at load, :mod:`rocklab.spec.models`). A plugin without
    it is 2D only."""

    shape: str
    two_d_only: tuple[str, ...] = TWO_D_ONLY


def on_3d(run3d):
    """A lab-test plugin's method that a 3D specimen sends to ``run3d(ctx, params, *args)``
    instead (the specimen named by ``params.specimen``); a 2D one runs the method itself."""
    def wrap(method):
        @functools.wraps(method)
        def run(self, ctx: TestContext, params, *args):
            if isinstance(ctx.specimens[params.specimen], Specimen3Spec):
                return run3d(ctx, params, *args)
            return method(self, ctx, params, *args)
        return run
    return wrap


def params3(params, cls):
    """The 3D procedure's parameters (``cls``) from a plugin's: every field they share."""
    shared = {k: getattr(params, k) for k in cls.model_fields if k in type(params).model_fields}
    if "confining_mpa" in shared:
        shared["confining_mpa"] = tuple(shared["confining_mpa"])
    return cls(**shared)


def params_record(params, ctx: TestContext) -> dict[str, Any]:
    """A 3D result's ``params``: the plugin's, ``dimension`` 3 and ``contact_model_3d``, the name
    of the 3D form that ran (``parallel_bond3d``, ``linear3d``)."""
    return {**params.model_dump(), "dimension": 3,
            "contact_model_3d": ctx.material3d.model}


def _result(name: str, params, specimen, out: dict, curves: tuple[str, ...],
            summary: dict[str, float], t0: float, ctx: TestContext) -> TestResult:
    return TestResult(name, params_record(params, ctx),
                      {k: np.asarray(out[k], dtype=float) for k in curves}, summary,
                      specimen_info=dict(specimen.info), wall_s=time.perf_counter() - t0,
                      steps=int(out["steps"]))


def ucs(ctx: TestContext, params) -> TestResult:
    """The ``ucs`` plugin on a cylinder (:func:`rocklab.labtests.ucs3d.run_ucs3`)."""
    from rocklab.labtests.ucs3d import UCS3Params, run_ucs3

    t0 = time.perf_counter()
    specimen = ctx.specimen(params.specimen)
    out = run_ucs3(specimen, ctx.material3d, params3(params, UCS3Params), ctx.control, ctx.seed)
    summary = {k: float(out[k]) for k in ("ucs_mpa", "young_gpa", "poisson",
                                          "tangent_young_gpa", "peak_axial_strain")}
    summary["n_cracks"] = float(out["n_cracks"])
    return _result("ucs", params, specimen, out,
                   ("axial_strain", "axial_stress_mpa", "lateral_strain"), summary, t0, ctx)


def brazilian(ctx: TestContext, params) -> TestResult:
    """The ``brazilian`` plugin on a disk3d (:func:`rocklab.labtests.ucs3d.run_brazilian3`)."""
    from rocklab.labtests.ucs3d import UCS3Params, run_brazilian3

    t0 = time.perf_counter()
    specimen = ctx.specimen(params.specimen)
    out = run_brazilian3(specimen, ctx.material3d, params3(params, UCS3Params), ctx.control,
                         ctx.seed)
    k = int(out["split_index"])
    summary = {"tensile_strength_mpa": float(out["tensile_strength_mpa"]),
               "peak_load_kn": float(out["peak_load_n"]) / 1e3,
               "peak_axial_strain": float(out["axial_strain"][k]),
               "n_cracks": float(out["n_cracks"])}
    return _result("brazilian", params, specimen, out, ("axial_strain", "axial_stress_mpa"),
                   summary, t0, ctx)


def triaxial_stage(ctx: TestContext, params, sigma3: float) -> dict[str, Any]:
    """One confinement of the ``triaxial`` plugin on a cylinder
    (:func:`rocklab.labtests.ucs3d.triaxial3_stage`), as plain, picklable values."""
    from rocklab.labtests.ucs3d import Triaxial3Params, triaxial3_stage

    specimen = ctx.specimen(params.specimen)
    stage = triaxial3_stage(specimen, ctx.material3d, params3(params, Triaxial3Params),
                            float(sigma3), ctx.control, ctx.seed)
    return {"sigma3_mpa": float(sigma3), "stage3d": stage, "specimen_info": dict(specimen.info),
            "params": params_record(params, ctx)}


def triaxial_parts(parts: list[dict]) -> tuple[dict, dict, list[float], int, dict]:
    """The curves (``c<MPa>_`` keys, :func:`rocklab.labtests.triaxial.stage_key`), the per-stage
    summary, the peaks [MPa], the steps and the specimen's info of the 3D stages of
    :func:`triaxial_stage`."""
    from rocklab.labtests.triaxial import stage_key

    curves: dict[str, np.ndarray] = {}
    summary: dict[str, float] = {}
    peaks: list[float] = []
    steps = 0
    for part in parts:
        key = stage_key(part["sigma3_mpa"])
        stage = part["stage3d"]
        for name in ("axial_strain", "axial_stress_mpa", "lateral_stress_mpa"):
            curves[key + name] = np.asarray(stage[name], dtype=float)
        k = int(np.argmax(stage["axial_stress_mpa"]))
        peaks.append(float(stage["axial_stress_mpa"][k]))
        summary[key + "sigma1_peak_mpa"] = peaks[-1]
        summary[key + "peak_axial_strain"] = float(stage["axial_strain"][k])
        summary[key + "n_cracks"] = float(stage["n_cracks"])
        steps += int(stage["confinement_steps"]) + int(stage["steps"])
    return curves, summary, peaks, steps, parts[-1]["specimen_info"]
