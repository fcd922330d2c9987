"""Uniaxial compression of a 3D cylinder and the Brazilian test of a 3D disk (issue 31 item 3,
first part): UCS, E, nu and TS.

The 2D UCS's procedure (:mod:`rocklab.labtests.ucs`, Dang et al. 2021 eqs. 2-3) on a
:class:`~rocklab.genesis.specimen3d.Specimen3` of ``shape: cylinder``:

* the specimen is bonded with a 3D material (:func:`build_model3`: bonds at the bondable pairs,
  the packing's locked-in forces kept, the vessel removed, relaxed: P&C 2004 §3.1 step 5);
* two frictionless platens (planes z = const) close at ``platen_velocity_m_s`` (each at half
  of it, after a linear ramp over ``ramp_steps``);
* axial stress = the mean platen force over the nominal cross-section ``pi D^2 / 4``; axial
  strain = the platens' closure over their starting gap (compression positive);
* lateral strain from the radial displacement of the spheres in the mid-height third whose
  starting distance from the axis exceeds half the radius: the least-squares ratio
  ``sum(rho0 d rho) / sum(rho0^2)`` (a uniform radial strain ``d rho = eps_r rho0``), so
  ``nu = eps_r / eps_axial`` at half the peak, as the 2D measurement circle reads it;
* the test stops once the stress has fallen below ``stop_post_peak_fraction`` of its peak after
  bonds broke, or at ``max_axial_strain``.

The Brazilian (:func:`run_brazilian3`) loads a ``disk3d`` across a diameter between the same
platens and reads ``TS = 2 P / (pi D t)``.

Not registered lab-test plugins yet: specs cannot name 3D shapes (issue 31 item 3).
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rocklab.engine.model3d import Model3D
from rocklab.engine.state import RunControl
from rocklab.engine.state3d import Particles3, Walls3
from rocklab.genesis.packing import relax
from rocklab.genesis.specimen3d import Specimen3
from rocklab.labtests.base import moduli_at_half_peak


class UCS3Params(BaseModel):
    """Loading of the 3D UCS (the 2D :class:`~rocklab.labtests.base.LabTestParams`' names)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    platen_velocity_m_s: float = Field(0.05, gt=0, le=5.0,
                                       description="closing speed of the platens [m/s]")
    ramp_steps: int = Field(2000, ge=0, description="steps over which the speed ramps up")
    chunk_steps: int = Field(250, ge=10, le=100000, description="steps between measurements")
    stop_post_peak_fraction: float = Field(0.7, gt=0, lt=1,
                                           description="stop below this fraction of the peak")
    max_axial_strain: float = Field(0.05, gt=0, lt=0.5, description="hard stop strain [-]")
    relax_steps: int = Field(20000, ge=0, description="relaxation after bonding, vessel gone")


def build_model3(specimen: Specimen3, material, control: RunControl | None = None,
                 seed: int = 0, relax_steps: int = 20000) -> Model3D:
    """A bonded 3D model of ``specimen``: the material's bonds at its bondable pairs (strengths
    drawn from ``seed``), the packing's locked-in contact forces kept, no walls, relaxed (the
    2D :func:`rocklab.genesis.specimen.build_model`)."""
    control = control or RunControl()
    s = specimen.spec
    gap_m = s.installation_gap_ratio * float(np.mean(specimen.radius))
    skin_m = control.skin_m if control.skin_m > 0 else 0.2 * float(specimen.radius.min())
    if skin_m < 1.1 * gap_m:  # the bondable pairs must be neighbour candidates
        control = dataclasses.replace(control, skin_m=1.1 * gap_m)
    p = Particles3.create(specimen.x, specimen.y, specimen.z, specimen.radius, s.density_kg_m3)
    model = Model3D(p, Walls3.empty(), material, control)
    material.plugin.install(model, specimen.bond_pairs, np.random.default_rng(seed),
                            s.packing_emod_gpa * 1e9)
    if relax_steps > 0:
        relax(model, relax_steps, ratio=1e-3)
    return model


#: the loading axis of each test: its index in (x, y, z)
AXES = {"x": 0, "y": 1, "z": 2}


def add_platens3(model: Model3D, axis: str) -> None:
    """Two frictionless platens touching the specimen across ``axis``: wall 0 at its low end
    (normal +axis), wall 1 at its high end (normal -axis), through the specimen's centroid;
    the model takes them (fresh wall arrays and a rebuild, its contacts kept)."""
    p = model.particles
    coords = (p.x, p.y, p.z)
    k = AXES[axis]
    centre = [float(np.mean(c)) for c in coords]
    low, high = list(centre), list(centre)
    low[k] = float(np.min(coords[k] - p.radius))
    high[k] = float(np.max(coords[k] + p.radius))
    normal = [0.0, 0.0, 0.0]
    normal[k] = 1.0
    model.walls = Walls3.create([low, high], [normal, [-v for v in normal]])
    model.__post_init__()


def load_between_platens3(model: Model3D, axis: str, params: UCS3Params, area_m2: float,
                          measure=None) -> dict:
    """Close the platens of :func:`add_platens3` at ``params.platen_velocity_m_s`` (each at
    half, after the ramp) until the post-peak rule or the hard stop; per chunk record the
    closure strain, the mean platen force over ``area_m2`` [MPa] and ``measure(model)`` (a dict
    of more columns). Returns the columns as arrays (a zero row first), ``steps`` and
    ``n_cracks``."""
    k = AXES[axis]
    walls = model.walls
    pos = (walls.px, walls.py, walls.pz)[k]
    vel = (walls.vx, walls.vy, walls.vz)[k]
    gap0 = float(pos[1] - pos[0])
    first = measure(model) if measure is not None else {}
    curves = {"axial_strain": [0.0], "axial_stress_mpa": [0.0],
              **{name: [0.0] for name in first}}
    peak, steps = 0.0, 0
    n_cracks0 = len(model.cracks)
    while True:
        ramp = min(1.0, (steps + params.chunk_steps) / params.ramp_steps) \
            if params.ramp_steps else 1.0
        vel[0] = 0.5 * params.platen_velocity_m_s * ramp
        vel[1] = -vel[0]
        model.advance(params.chunk_steps, record_walls=True)
        steps += params.chunk_steps
        hist = model.last_wall_history
        # the spheres push the low platen toward -axis and the high one toward +axis
        stress = 0.5 * (hist[:, 1, k].mean() - hist[:, 0, k].mean()) / area_m2
        strain = (gap0 - float(pos[1] - pos[0])) / gap0
        curves["axial_strain"].append(strain)
        curves["axial_stress_mpa"].append(stress / 1e6)
        for name, value in (measure(model) if measure is not None else {}).items():
            curves[name].append(value)
        peak = max(peak, stress)
        broke = len(model.cracks) > n_cracks0
        if strain >= params.max_axial_strain or (
                broke and peak > 0 and stress < params.stop_post_peak_fraction * peak):
            break
    return {**{name: np.asarray(v) for name, v in curves.items()}, "steps": steps,
            "n_cracks": len(model.cracks) - n_cracks0}


def run_ucs3(specimen: Specimen3, material, params: UCS3Params = UCS3Params(),
             control: RunControl | None = None, seed: int = 0) -> dict:
    """The UCS of a cylinder (module docstring). Returns ``ucs_mpa``, ``young_gpa`` and
    ``poisson`` (at half the peak), ``peak_axial_strain``, ``tangent_young_gpa``, ``n_cracks``,
    ``steps``, ``wall_s`` and the curves ``axial_strain``, ``axial_stress_mpa``,
    ``lateral_strain``."""
    if specimen.spec.shape != "cylinder":
        raise ValueError(f"run_ucs3: a {specimen.spec.shape} specimen given, a cylinder needed")
    t0 = time.perf_counter()
    model = build_model3(specimen, material, control, seed, params.relax_steps)
    p = model.particles
    add_platens3(model, "z")
    walls = model.walls
    cx, cy = float(walls.px[0]), float(walls.py[0])
    zc = 0.5 * float(walls.pz[0] + walls.pz[1])
    rho0 = np.hypot(p.x - cx, p.y - cy)
    band = (np.abs(p.z - zc) < float(walls.pz[1] - walls.pz[0]) / 6.0) \
        & (rho0 > 0.25 * specimen.size_m[0])
    rb0 = rho0[band]

    def lateral(m: Model3D) -> dict:
        rho = np.hypot(m.particles.x[band] - cx, m.particles.y[band] - cy)
        # expansion is negative (compression positive)
        return {"lateral_strain": -float(np.sum(rb0 * (rho - rb0)) / np.sum(rb0 * rb0))}

    out = load_between_platens3(model, "z", params, math.pi * (0.5 * specimen.size_m[0]) ** 2,
                                lateral)
    moduli = moduli_at_half_peak(out["axial_strain"], out["axial_stress_mpa"],
                                 out["lateral_strain"])
    return {"ucs_mpa": moduli["peak_stress_mpa"], "young_gpa": moduli["young_gpa"],
            "poisson": moduli["poisson"], "tangent_young_gpa": moduli["tangent_young_gpa"],
            "peak_axial_strain": moduli["peak_axial_strain"],
            "wall_s": time.perf_counter() - t0, **out}


def run_brazilian3(specimen: Specimen3, material, params: UCS3Params = UCS3Params(),
                   control: RunControl | None = None, seed: int = 0) -> dict:
    """The Brazilian test of a disk3d (ISRM 1978; Dang et al. 2021 eq. 4 in 3D): platens
    across y load the disk along a diameter; ``tensile_strength_mpa = 2 P / (pi D t)`` at the
    peak load ``P`` [N], ``D`` and ``t`` the servoed disk's diameter and thickness. Returns
    it, the peak load ``peak_load_n``, ``n_cracks``, ``steps``, ``wall_s`` and the curves
    (``axial_stress_mpa`` is ``P / (D t)``)."""
    if specimen.spec.shape != "disk3d":
        raise ValueError(f"run_brazilian3: a {specimen.spec.shape} specimen given, a disk3d "
                         "needed")
    t0 = time.perf_counter()
    model = build_model3(specimen, material, control, seed, params.relax_steps)
    add_platens3(model, "y")
    diameter, thickness = specimen.size_m
    out = load_between_platens3(model, "y", params, diameter * thickness)
    peak_load = float(np.max(out["axial_stress_mpa"])) * 1e6 * diameter * thickness
    return {"tensile_strength_mpa": 2.0 * peak_load / (math.pi * diameter * thickness) / 1e6,
            "peak_load_n": peak_load, "wall_s": time.perf_counter() - t0, **out}
