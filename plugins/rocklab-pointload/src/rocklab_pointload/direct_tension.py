"""Direct (uniaxial) tension of a rectangular specimen pulled by two glued grips.

ISRM's direct tensile test (Bieniawski & Hawkes 1978) glues the specimen ends to two caps and
pulls them apart; its numerical counterpart in PFC (Potyondy & Cundall 2004 §4.2) prescribes
the velocity of the particles at both ends. Here:

* the *grips* are the particles whose centres lie within ``grip_depth`` mean particle diameters
  of the top and of the bottom end of the specimen. They are glued: their x, y and rotation
  velocities are prescribed (``Particles.fixed`` bit mask 7), x and rotation held at zero, y
  pulling the grips apart at ``platen_velocity_m_s`` (each grip at half of it, ramped up over
  ``ramp_steps`` steps like the platens of the compression tests);
* the *grip force* is the resultant of the contact and bond forces the specimen exerts on the
  grip particles (forces between two particles of the same grip cancel in the sum), tension
  positive; top and bottom grips are averaged and compared (quasi-static check);
* the *axial strain* is the grip separation over the gauge length ``L - 2 d_grip`` (the
  ungripped part of the specimen), extension positive;
* the *axial stress* is the mean grip force over the cross-section ``W t``, tension positive,
  so the direct tensile strength is ``sigma_t = P_max / (W t)``.

The run stops once the material has cracked and the stress has fallen below
``stop_post_peak_fraction`` of its peak (or at ``max_axial_strain``). A macro-fracture that
forms next to a grip is reported (``fracture_position`` near 0 or 1) with a warning: a laboratory
would reject such a test, and its strength is then a lower bound.

Only rocklab's public API is used: :class:`rocklab.labtests.base.TestContext` for the model,
the :class:`rocklab.engine.model.Model` accessors, and the shared records and checks of
:mod:`rocklab.labtests.base`. Sign convention: unlike the compression tests, tension is
positive in this test's curves and summary.
"""
from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
from pydantic import Field

from rocklab.engine.model import Model
from rocklab.labtests.base import (
    Frame,
    LabTestParams,
    LoadingRecord,
    TestContext,
    TestResult,
    crack_counts,
    finish_result,
    moduli_at_half_peak,
    n_bonds,
    quasi_static_checks,
    stop_rule_met,
)

#: ``Particles.fixed`` bit mask: x velocity, y velocity and rotation prescribed
GLUED = 1 | 2 | 4
#: a fracture closer than this fraction of the gauge length to a grip is a grip failure
GRIP_FAILURE_BAND = 0.1


class DirectTensionParams(LabTestParams):
    """Direct tension parameters (those of :class:`LabTestParams`, read for grips, plus the grip
    depth)."""

    platen_velocity_m_s: float = Field(
        0.05, gt=0, le=5.0,
        description="separation speed of the two grips (each moves outward at half of it) [m/s]")
    max_axial_strain: float = Field(
        0.01, gt=0, lt=0.5, description="hard stop: tensile strain of the gauge length [-]")
    grip_depth: float = Field(
        1.0, gt=0, le=5.0,
        description="depth of each grip from its end of the specimen, in mean particle "
                    "diameters [-]")


class DirectTensionTest:
    """Direct tension: the specimen's end rows glued to two grips pulled apart."""

    name: ClassVar[str] = "direct_tension"
    Params: ClassVar = DirectTensionParams
    shape: ClassVar[str] = "rectangle"
    outputs: ClassVar[tuple[str, ...]] = (
        "direct_tensile_strength_mpa", "peak_force_kn_per_m", "peak_axial_strain",
        "tensile_young_gpa", "n_cracks_tensile", "n_cracks_shear")
    # the macro-property this test gives: rocklab's runner, studies and calibration find it
    # through this declaration (a calibration target like the data-set format's properties)
    produces: ClassVar[dict[str, str]] = {
        "direct_tensile_strength_mpa": "direct_tensile_strength_mpa"}

    def run(self, ctx: TestContext, params: DirectTensionParams) -> TestResult:
        t0 = time.perf_counter()
        model, specimen = ctx.model(params.specimen)
        p = model.particles
        t = model.thickness_m
        width = specimen.width_m
        ybot = float(np.min(p.y - p.radius))
        ytop = float(np.max(p.y + p.radius))
        length = ytop - ybot
        depth = params.grip_depth * 2.0 * float(np.mean(p.radius))
        gauge = length - 2.0 * depth
        if gauge < 0.5 * length:
            raise ValueError(
                f"direct_tension: grip_depth {params.grip_depth} leaves a gauge length of "
                f"{gauge * 1e3:.3g} mm on a {length * 1e3:.3g} mm specimen; the grips may take "
                f"at most a quarter of the length each")
        top = np.nonzero(p.y >= ytop - depth)[0]
        bottom = np.nonzero(p.y <= ybot + depth)[0]
        for grip in (top, bottom):
            p.fixed[grip] = GLUED
            p.vx[grip] = 0.0
            p.vy[grip] = 0.0
            p.omega[grip] = 0.0
        bonds0 = n_bonds(model)
        separation0 = _separation(model, top, bottom)

        record = LoadingRecord()
        frames: list[Frame] = [Frame.capture(model, "start", 0.0)] if params.frames else []
        peak = -math.inf
        peak_step = 0
        peak_frame: Frame | None = None
        steps_done = 0
        while True:
            ramp = 1.0 if params.ramp_steps == 0 else min(1.0, (steps_done + 1) / params.ramp_steps)
            half = 0.5 * ramp * params.platen_velocity_m_s
            p.vy[top] = half
            p.vy[bottom] = -half
            model.advance(params.chunk_steps)
            steps_done += params.chunk_steps
            # the force the specimen exerts on a grip pulls it back: tension positive
            top_force = -float(np.sum(p.fy[top]))
            bottom_force = float(np.sum(p.fy[bottom]))
            stress = 0.5 * (top_force + bottom_force) / (width * t) / 1e6
            strain = (_separation(model, top, bottom) - separation0) / gauge
            nt, ns = crack_counts(model)
            record.add(axial_strain=strain, axial_stress_mpa=stress, top_force_n=top_force,
                       bottom_force_n=bottom_force, n_cracks_tensile=nt, n_cracks_shear=ns,
                       kinetic_energy_j=model.kinetic_energy_j(),
                       strain_energy_j=model.strain_energy_j(), step=model.step,
                       time_s=model.time_s)
            ctx.progress.update(self.name, strain, stress)
            if stress > peak:
                peak = stress
                peak_step = model.step
                if params.frames >= 3:
                    peak_frame = Frame.capture(model, "peak", strain)
            if stop_rule_met(model, params, stress, peak, strain):
                break
        if peak_frame is not None:
            frames.append(peak_frame)
        if params.frames >= 2:
            frames.append(Frame.capture(model, "end", record.columns["axial_strain"][-1]))

        curves = record.arrays()
        k = int(np.argmax(curves["axial_stress_mpa"]))
        checks, warnings = quasi_static_checks(record, k)
        warnings = [w.replace("platen", "grip") for w in warnings]
        mod = moduli_at_half_peak(curves["axial_strain"], curves["axial_stress_mpa"])
        position = _fracture_position(model, peak_step, ybot + depth, gauge)
        if math.isfinite(position) and not GRIP_FAILURE_BAND <= position <= 1 - GRIP_FAILURE_BAND:
            warnings.append(
                f"the specimen broke next to a grip (fracture at {100 * position:.0f} % of the "
                f"gauge length): the strength is a lower bound")
        peak_force_n = mod["peak_stress_mpa"] * 1e6 * width * t
        summary = {
            "direct_tensile_strength_mpa": mod["peak_stress_mpa"],
            "peak_force_kn_per_m": peak_force_n / t / 1e3,
            "peak_axial_strain": mod["peak_axial_strain"],
            "tensile_young_gpa": mod["young_gpa"],
            "fracture_position": position,
            "gauge_length_mm": gauge * 1e3,
            "section_width_mm": width * 1e3,
            "n_grip_particles": float(len(top) + len(bottom)),
        }
        return finish_result(self.name, params, model, specimen, curves, summary, checks,
                             warnings, frames, t0, bonds0)


def _separation(model: Model, top: np.ndarray, bottom: np.ndarray) -> float:
    y = model.particles.y
    return float(np.mean(y[top]) - np.mean(y[bottom]))


def _fracture_position(model: Model, peak_step: int, gauge_start_m: float, gauge_m: float) -> float:
    """Median height of the cracks formed after the peak, as a fraction of the gauge length
    (0 at the bottom grip, 1 at the top one); NaN when nothing broke after the peak."""
    steps = np.asarray(model.cracks.step, dtype=np.int64)
    ys = np.asarray(model.cracks.y_m, dtype=float)
    post = ys[steps >= peak_step]
    if len(post) == 0:
        return math.nan
    return float((np.median(post) - gauge_start_m) / gauge_m)
