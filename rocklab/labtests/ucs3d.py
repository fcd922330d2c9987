"""Uniaxial compression of a 3D cylinder (issue 31 item 3, first part): UCS, E and nu.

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

Not a registered lab-test plugin yet: specs cannot name 3D shapes (issue 31 item 3).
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


def _platens(model: Model3D) -> Walls3:
    """Two platens touching the specimen's ends: wall 0 at the bottom (normal +z), 1 at the
    top (normal -z), through the axis."""
    p = model.particles
    cx, cy = float(np.mean(p.x)), float(np.mean(p.y))
    bottom = float(np.min(p.z - p.radius))
    top = float(np.max(p.z + p.radius))
    return Walls3.create([(cx, cy, bottom), (cx, cy, top)], [(0, 0, 1), (0, 0, -1)])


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
    model.walls = _platens(model)
    model.__post_init__()  # new walls: fresh wall arrays and a rebuild (contacts kept)
    walls = model.walls
    gap0 = float(walls.pz[1] - walls.pz[0])
    area = math.pi * (0.5 * specimen.size_m[0]) ** 2
    cx, cy = float(walls.px[0]), float(walls.py[0])
    zc = 0.5 * float(walls.pz[0] + walls.pz[1])
    rho0 = np.hypot(p.x - cx, p.y - cy)
    band = (np.abs(p.z - zc) < gap0 / 6.0) & (rho0 > 0.25 * specimen.size_m[0])
    rb0 = rho0[band]
    curves = {"axial_strain": [0.0], "axial_stress_mpa": [0.0], "lateral_strain": [0.0]}
    peak, steps = 0.0, 0
    n_cracks0 = len(model.cracks)
    while True:
        ramp = min(1.0, (steps + params.chunk_steps) / params.ramp_steps) \
            if params.ramp_steps else 1.0
        v = 0.5 * params.platen_velocity_m_s * ramp
        walls.vz[0], walls.vz[1] = v, -v
        model.advance(params.chunk_steps, record_walls=True)
        steps += params.chunk_steps
        hist = model.last_wall_history
        force = 0.5 * (hist[:, 0, 2].mean() - hist[:, 1, 2].mean())  # compression positive
        stress = -force / area  # the spheres push the bottom platen down (f_z < 0 on it)
        strain = (gap0 - float(walls.pz[1] - walls.pz[0])) / gap0
        rho = np.hypot(p.x[band] - cx, p.y[band] - cy)
        lateral = float(np.sum(rb0 * (rho - rb0)) / np.sum(rb0 * rb0))
        curves["axial_strain"].append(strain)
        curves["axial_stress_mpa"].append(stress / 1e6)
        curves["lateral_strain"].append(-lateral)  # expansion: negative (compression +)
        peak = max(peak, stress)
        broke = len(model.cracks) > n_cracks0
        if strain >= params.max_axial_strain or (
                broke and peak > 0 and stress < params.stop_post_peak_fraction * peak):
            break
    arrays = {k: np.asarray(v) for k, v in curves.items()}
    moduli = moduli_at_half_peak(arrays["axial_strain"], arrays["axial_stress_mpa"],
                                 arrays["lateral_strain"])
    return {"ucs_mpa": moduli["peak_stress_mpa"], "young_gpa": moduli["young_gpa"],
            "poisson": moduli["poisson"], "tangent_young_gpa": moduli["tangent_young_gpa"],
            "peak_axial_strain": moduli["peak_axial_strain"],
            "n_cracks": len(model.cracks) - n_cracks0, "steps": steps,
            "wall_s": time.perf_counter() - t0, **arrays}
