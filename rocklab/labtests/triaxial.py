"""Biaxial ("triaxial" in 2D) compression at several confinements, and the strength envelope.

Per confinement sigma_3 (Dang et al. 2021: 5, 10, 20 MPa), a fresh model of the specimen gets
two frictionless platens and two side walls. Stage 1: all four walls are servo-controlled to
sigma_3 (PFC's servo, ``v = G (sigma_target - sigma)``, ``G = a A_w / (k_n N_c dt)``). Stage 2: the
platens close at constant speed while the side walls keep sigma_3 (their area follows the
specimen height). The peak axial stress is sigma_1. Across confinements the Mohr–Coulomb line
gives theta and C by eqs. 5–6, reported with its residuals and a Hoek–Brown fit beside it.
"""
from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
from pydantic import Field, field_validator

from rocklab.mechanics import hoek_brown_fit, mohr_coulomb_fit
from rocklab.engine.state import Walls
from rocklab.labtests import form3d
from rocklab.labtests.base import (
    LabTestParams,
    TestContext,
    TestResult,
    add_platens,
    load_between_platens,
    n_bonds,
    platen_gap_m,
    quasi_static_checks,
    servo_to_confinement,
)


class TriaxialParams(LabTestParams):
    """Triaxial parameters: the confinements and the servo."""

    confining_mpa: list[float] = Field(default_factory=lambda: [5.0, 10.0, 20.0],
                                       description="confining stresses sigma_3 [MPa]")
    servo_gain: float = Field(0.5, gt=0, lt=1, description="servo factor a in (0, 1)")
    servo_max_velocity_m_s: float = Field(1.0, gt=0, description="servo wall speed cap [m/s]")
    confinement_tolerance: float = Field(0.02, gt=0, lt=0.5,
                                         description="relative stress error accepted in stage 1")
    max_confinement_steps: int = Field(100000, ge=1000)

    @field_validator("confining_mpa")
    @classmethod
    def _positive(cls, v):
        if len(v) < 1:
            raise ValueError("needs at least one confining stress")
        for s in v:
            if not s > 0:
                raise ValueError(f"confining stresses must be > 0 (got {s}); use ucs for 0")
        if len(set(v)) != len(v):
            raise ValueError(f"confining stresses repeat: {v}")
        return sorted(v)


def stage_key(sigma3: float) -> str:
    """The prefix of one confinement's summary and curve keys (``c10_`` at 10 MPa, ``c2p5_``
    at 2.5 MPa)."""
    return f"c{sigma3:g}_".replace(".", "p")


class TriaxialTest:
    """Confined compression at each sigma_3, then the Mohr–Coulomb and Hoek–Brown fits."""

    name: ClassVar[str] = "triaxial"
    Params: ClassVar = TriaxialParams
    shape: ClassVar[str] = "rectangle"
    #: its 3D form: the shape, the parameters it refuses (:mod:`rocklab.labtests.form3d`)
    in_3d: ClassVar = form3d.Form3D("cylinder")
    outputs: ClassVar[tuple[str, ...]] = ("friction_angle_deg", "cohesion_mpa", "mc_slope_k",
                                           "mc_intercept_mpa", "hb_sigma_ci_mpa", "hb_m_i")
    # theta and C of the confined peaks alone; with envelope_points the runner refits them
    # through the UCS where the spec asks (run.envelope_fit: with_ucs)
    produces: ClassVar[dict[str, str]] = {"friction_angle_deg": "friction_angle_deg",
                                          "cohesion_mpa": "cohesion_mpa"}
    envelope_points: ClassVar[bool] = True

    def run(self, ctx: TestContext, params: TriaxialParams) -> TestResult:
        t0 = time.perf_counter()
        parts = [self.run_stage(ctx, params, s) for s in self.stages(params)]
        return self.combine(params, parts, t0)

    # the confinements are independent (a fresh model each): the runner may run them in
    # parallel through these three methods and get the numbers of ``run``
    def stages(self, params: TriaxialParams) -> list[float]:
        """The independent stages of the test: one per confining stress [MPa]."""
        return list(params.confining_mpa)

    def stage_cost(self, params: TriaxialParams, sigma3: float) -> float:
        """Relative expected cost of the stage at ``sigma3`` MPa, for the runner's schedule
        (longest first): a higher confinement takes more steps, as its peak comes at a larger
        strain and the stop rule runs to a multiple of it. The main job at the paper's
        geometry: 486,750 / 602,750 / 847,750 steps at 5 / 10 / 20 MPa
        (benchmarks/results/session9/main_job_lpt.json). Only the order matters."""
        return float(sigma3)

    @form3d.on_3d(form3d.triaxial_stage)
    def run_stage(self, ctx: TestContext, params: TriaxialParams, sigma3: float) -> dict:
        """Confine and load one fresh model at ``sigma3`` MPa (plain, picklable values)."""
        record, fr, model, spec_info = self._stage(ctx, params, sigma3)
        return {"sigma3_mpa": float(sigma3), "record": record, "frames": fr,
                "cracks": {n: v for n, v in model.cracks.as_arrays().items()},
                "steps": int(model.step), "specimen_info": spec_info}

    def combine(self, params: TriaxialParams, parts: list[dict], started_s: float) -> TestResult:
        """The :class:`TestResult` from the stages of :meth:`stages`, in their order."""
        if parts and "stage3d" in parts[0]:
            curves, summary, peaks, steps, info = form3d.triaxial_parts(parts)
            warnings: list[str] = []
            self._envelope(params, peaks, curves, summary, warnings)
            return TestResult(self.name, parts[0]["params"], curves,
                              summary, {}, {}, warnings, [], info,
                              time.perf_counter() - started_s, steps)
        curves: dict[str, np.ndarray] = {}
        summary: dict[str, float] = {}
        checks: dict[str, float] = {}
        warnings: list[str] = []
        frames = []
        cracks = {}
        peaks = []
        steps = 0
        info = {}
        for part in parts:
            sigma3 = part["sigma3_mpa"]
            key = stage_key(sigma3)
            record, fr = part["record"], part["frames"]
            info = part["specimen_info"]
            arr = record.arrays()
            k = int(arr["axial_stress_mpa"].argmax())
            peak = float(arr["axial_stress_mpa"][k])
            peaks.append(peak)
            for name, values in arr.items():
                curves[key + name] = values
            summary[key + "sigma1_peak_mpa"] = peak
            summary[key + "peak_axial_strain"] = float(arr["axial_strain"][k])
            summary[key + "n_cracks_tensile"] = float(arr["n_cracks_tensile"][-1])
            summary[key + "n_cracks_shear"] = float(arr["n_cracks_shear"][-1])
            c, w = quasi_static_checks(record, k)
            checks.update({key + n: v for n, v in c.items()})
            warnings += [f"sigma3 = {sigma3:g} MPa: {m}" for m in w]
            for f in fr:
                f.label = f"{key}{f.label}"
            frames += fr
            cracks = part["cracks"]  # last stage's log
            steps += part["steps"]
        self._envelope(params, peaks, curves, summary, warnings)
        return TestResult(self.name, params.model_dump(), curves, summary, cracks, checks,
                          warnings, frames, info, time.perf_counter() - started_s, steps)

    def _envelope(self, params: TriaxialParams, peaks: list[float], curves: dict,
                  summary: dict, warnings: list[str]) -> None:
        """The envelope points and the Mohr-Coulomb and Hoek-Brown fits of the confined
        ``peaks`` [MPa], into ``curves``, ``summary`` and ``warnings`` (2D and 3D alike)."""
        s3 = np.asarray(params.confining_mpa, dtype=float)
        s1 = np.asarray(peaks)
        curves["envelope_sigma3_mpa"] = s3
        curves["envelope_sigma1_mpa"] = s1
        if len(s3) >= 2:
            mc = mohr_coulomb_fit(s3, s1)
            hb = hoek_brown_fit(s3, s1)
            summary.update(friction_angle_deg=mc["friction_angle_deg"],
                           cohesion_mpa=mc["cohesion_mpa"], mc_slope_k=mc["slope_k"],
                           mc_intercept_mpa=mc["intercept_mpa"],
                           mc_rms_residual_mpa=mc["rms_residual_mpa"],
                           hb_sigma_ci_mpa=hb["sigma_ci_mpa"], hb_m_i=hb["m_i"],
                           hb_rms_residual_mpa=hb["rms_residual_mpa"])
            curves["envelope_mc_residual_mpa"] = np.asarray(mc["residuals_mpa"])
            curves["envelope_hb_residual_mpa"] = np.asarray(hb["residuals_mpa"])
        else:
            for k in self.outputs:
                summary[k] = math.nan
            warnings.append("one confinement only: no envelope (theta, C) can be fitted")

    def _stage(self, ctx: TestContext, params: TriaxialParams, sigma3_mpa: float):
        model, specimen = ctx.model(params.specimen)
        t = model.thickness_m
        p = model.particles
        xmin = float(np.min(p.x - p.radius))
        xmax = float(np.max(p.x + p.radius))
        ybot = float(np.min(p.y - p.radius))
        ytop = float(np.max(p.y + p.radius))
        h = ytop - ybot
        sides = Walls.create([(xmax, ybot - h), (xmin, ytop + h)],
                             [(xmax, ytop + h), (xmin, ybot - h)], [(-1.0, 0.0), (1.0, 0.0)])
        add_platens(model, specimen.width_m, extra_walls=sides)
        walls = model.walls
        target = sigma3_mpa * 1e6
        walls.servo[:] = 1
        walls.servo_target_pa[:] = target
        walls.servo_gain[:] = params.servo_gain
        walls.servo_vmax_m_s[:] = params.servo_max_velocity_m_s

        def width():
            return float(walls.x0[2] - walls.x0[3])

        def update_areas(m=None):
            walls.servo_area_m2[0:2] = width() * t
            walls.servo_area_m2[2:4] = platen_gap_m(model) * t

        # stage 1: isotropic confinement
        def confine_chunk() -> np.ndarray:
            update_areas()
            model.advance(params.chunk_steps)
            return np.array([walls.normal_force_n(k) for k in range(4)]) / walls.servo_area_m2

        done, sig, settled = servo_to_confinement(
            confine_chunk, target, params.confinement_tolerance, params.chunk_steps,
            params.max_confinement_steps)
        if not settled:
            raise RuntimeError(
                f"triaxial: confinement {sigma3_mpa} MPa not reached within "
                f"{params.max_confinement_steps} steps (stresses {sig / 1e6} MPa)")
        # stage 2: platens at constant speed, side walls servo
        walls.servo[0:2] = 0
        w0 = width()

        def lateral(m):
            return (w0 - width()) / w0

        record, frames = load_between_platens(
            model, params, f"{self.name} {sigma3_mpa:g} MPa", ctx.progress, w0 * t,
            lateral=lateral, servo_update=update_areas, stress_offset_mpa=sigma3_mpa)
        return record, frames, model, dict(specimen.info, n_bonds_initial=n_bonds(model))
