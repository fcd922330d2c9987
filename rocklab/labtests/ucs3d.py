"""Uniaxial compression and the triaxial of a 3D cylinder, and the Brazilian test of a 3D disk
(issue 31 item 3, first part): UCS, E, nu, TS, and the confined peaks with their Mohr-Coulomb
envelope.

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

The triaxial (:func:`run_triaxial3`) confines the cylinder with a servoed boundary of planar
facets (fistPkg's servoed cylindrical wall, faceted) and loads it axially at each confinement.

A spec runs them through the ``ucs``, ``brazilian`` and ``triaxial`` plugins by naming a 3D
shape (:mod:`rocklab.labtests.form3d`).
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
from rocklab.labtests.base import moduli_at_half_peak, servo_to_confinement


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
    post_peak_strain_factor: float = Field(
        2.0, gt=1.0, description="also stop once the strain reaches this multiple of the peak "
                                 "strain with the load below the peak (confined specimens "
                                 "soften too little to reach the fraction rule)")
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


def load_between_platens3(model: Model3D, axis: str, params: UCS3Params, area_m2,
                          measure=None, servo_update=None,
                          stress_offset_mpa: float = 0.0) -> dict:
    """Close the platens of :func:`add_platens3` at ``params.platen_velocity_m_s`` (each at
    half, after the ramp) until the post-peak rule or the hard stop; per chunk record the
    closure strain, the mean platen force over ``area_m2`` [MPa] (a number, or a callable of the
    model: the present cross-section) and ``measure(model)`` (a dict of more columns);
    ``servo_update(model)`` runs before every chunk (a servoed boundary's areas). The stop
    rules are the 2D ones: the stress less ``stress_offset_mpa`` (a confinement) below
    ``stop_post_peak_fraction`` of its peak after bonds broke, or the strain at
    ``post_peak_strain_factor`` times the peak's with the stress below the peak, or the hard
    stop. Returns the columns as arrays (a zero row first), ``steps`` and
    ``n_cracks``."""
    k = AXES[axis]
    walls = model.walls
    pos = (walls.px, walls.py, walls.pz)[k]
    vel = (walls.vx, walls.vy, walls.vz)[k]
    gap0 = float(pos[1] - pos[0])
    first = measure(model) if measure is not None else {}
    curves = {"axial_strain": [0.0], "axial_stress_mpa": [0.0],
              **{name: [0.0] for name in first}}
    peak, peak_strain, steps = 0.0, 0.0, 0
    offset = stress_offset_mpa * 1e6
    n_cracks0 = len(model.cracks)
    while True:
        ramp = min(1.0, (steps + params.chunk_steps) / params.ramp_steps) \
            if params.ramp_steps else 1.0
        vel[0] = 0.5 * params.platen_velocity_m_s * ramp
        vel[1] = -vel[0]
        if servo_update is not None:
            servo_update(model)
        model.advance(params.chunk_steps, record_walls=True)
        steps += params.chunk_steps
        hist = model.last_wall_history
        # the spheres push the low platen toward -axis and the high one toward +axis
        area = area_m2(model) if callable(area_m2) else area_m2
        stress = 0.5 * (hist[:, 1, k].mean() - hist[:, 0, k].mean()) / area
        strain = (gap0 - float(pos[1] - pos[0])) / gap0
        curves["axial_strain"].append(strain)
        curves["axial_stress_mpa"].append(stress / 1e6)
        for name, value in (measure(model) if measure is not None else {}).items():
            curves[name].append(value)
        if stress > peak:
            peak, peak_strain = stress, strain
        broke = len(model.cracks) > n_cracks0
        if strain >= params.max_axial_strain or (
                broke and peak > offset
                and stress - offset < params.stop_post_peak_fraction * (peak - offset)) or (
                broke and peak_strain > 0 and stress < peak
                and strain >= params.post_peak_strain_factor * peak_strain):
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
    load ``P`` [N] at which the disk split (:func:`rocklab.labtests.brazilian.split_index`),
    ``D`` and ``t`` the servoed disk's diameter and thickness. Returns it, that load
    ``peak_load_n``, the curves' index of the split (``split_index``), ``n_cracks``, ``steps``,
    ``wall_s`` and the curves
    (``axial_stress_mpa`` is ``P / (D t)``)."""
    if specimen.spec.shape != "disk3d":
        raise ValueError(f"run_brazilian3: a {specimen.spec.shape} specimen given, a disk3d "
                         "needed")
    t0 = time.perf_counter()
    model = build_model3(specimen, material, control, seed, params.relax_steps)
    add_platens3(model, "y")
    diameter, thickness = specimen.size_m
    out = load_between_platens3(model, "y", params, diameter * thickness)
    # the load at the split, not the maximum of its halves pressed on (as in 2D:
    # rocklab.labtests.brazilian.first_peak)
    from rocklab.labtests.brazilian import split_index

    split = split_index(out["axial_stress_mpa"])[1]
    peak_load = float(out["axial_stress_mpa"][split]) * 1e6 * diameter * thickness
    return {"tensile_strength_mpa": 2.0 * peak_load / (math.pi * diameter * thickness) / 1e6,
            "peak_load_n": peak_load, "split_index": split,
            "wall_s": time.perf_counter() - t0, **out}


class Triaxial3Params(UCS3Params):
    """The 3D triaxial: the confinements and the lateral servo (the 2D
    :class:`~rocklab.labtests.triaxial.TriaxialParams`' names and defaults)."""

    confining_mpa: tuple[float, ...] = Field((5.0, 10.0, 20.0), min_length=1,
                                             description="confining stresses sigma_3 [MPa]")
    facets: int = Field(24, ge=8, le=256, description="facets of the lateral boundary")
    servo_gain: float = Field(0.5, gt=0, lt=1, description="servo factor a in (0, 1)")
    servo_max_velocity_m_s: float = Field(1.0, gt=0, description="servo wall speed cap [m/s]")
    confinement_tolerance: float = Field(0.02, gt=0, lt=0.5,
                                         description="relative stress error accepted in stage 1")
    max_confinement_steps: int = Field(100000, ge=1000)


def add_lateral_facets(model: Model3D, facets: int) -> tuple[float, float]:
    """The platens of :func:`add_platens3` (axis z, walls 0 and 1) and a lateral boundary of
    ``facets`` planes (walls 2..) about the specimen's axis, each touching the outermost
    sphere: a rigid-wall "servo membrane" as fistPkg's triaxial cylinder uses (Potyondy 2017,
    ``ct`` test: a cylindrical wall servoed to the confinement), faceted because rocklab's 3D
    walls are planes. Returns the axis ``(cx, cy)``."""
    p = model.particles
    cx, cy = float(np.mean(p.x)), float(np.mean(p.y))
    zc = float(np.mean(p.z))
    bottom = float(np.min(p.z - p.radius))
    top = float(np.max(p.z + p.radius))
    apothem = float(np.max(np.hypot(p.x - cx, p.y - cy) + p.radius))
    pts = [(cx, cy, bottom), (cx, cy, top)]
    nrm = [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
    for k in range(facets):
        phi = 2.0 * math.pi * k / facets
        pts.append((cx + apothem * math.cos(phi), cy + apothem * math.sin(phi), zc))
        nrm.append((-math.cos(phi), -math.sin(phi), 0.0))
    model.walls = Walls3.create(pts, nrm)
    model.__post_init__()
    return cx, cy


def _facet_apothems(walls: Walls3, cx: float, cy: float) -> np.ndarray:
    return walls.nx[2:] * (cx - walls.px[2:]) + walls.ny[2:] * (cy - walls.py[2:])


def _wall_stresses_pa(model: Model3D, walls: slice) -> np.ndarray:
    """The compressive normal stress on each of ``walls`` over the last chunk [Pa]: the mean
    recorded force along the wall's inward normal, reversed, over its servo area."""
    w = model.walls
    f = model.last_wall_history[:, walls, 0:3].mean(axis=0)
    return -(f[:, 0] * w.nx[walls] + f[:, 1] * w.ny[walls] + f[:, 2] * w.nz[walls]) \
        / w.servo_area_m2[walls]


def run_triaxial3(specimen: Specimen3, material, params: Triaxial3Params = Triaxial3Params(),
                  control: RunControl | None = None, seed: int = 0) -> dict:
    """The triaxial of a cylinder at each confinement, a fresh bonded model for each (as the 2D
    triaxial's stages). Stage 1: every wall servoed to sigma_3 until all are within
    ``confinement_tolerance`` for 4 chunks in a row; stage 2: the platens close at the platen
    speed while the facets keep sigma_3 (their areas follow the specimen). sigma_1 is the
    platen force over the boundary's present cross-section ``N a^2 tan(pi/N)``. Returns
    ``sigma1_peak_mpa`` per confinement, the Mohr-Coulomb fit of the peaks
    (:func:`rocklab.mechanics.mohr_coulomb_fit`: ``friction_angle_deg``, ``cohesion_mpa``) when
    there are two or more, ``steps``, ``wall_s`` and each stage's curves (prefix ``c<MPa>_``;
    ``lateral_stress_mpa`` is the facets' mean stress)."""
    from rocklab.mechanics import mohr_coulomb_fit

    if specimen.spec.shape != "cylinder":
        raise ValueError(f"run_triaxial3: a {specimen.spec.shape} specimen given, a cylinder "
                         "needed")
    t0 = time.perf_counter()
    out: dict = {"sigma1_peak_mpa": [], "confining_mpa": list(params.confining_mpa)}
    total = 0
    for sigma3 in params.confining_mpa:
        stage = triaxial3_stage(specimen, material, params, sigma3, control, seed)
        prefix = f"c{sigma3:g}_"
        out["sigma1_peak_mpa"].append(float(np.max(stage["axial_stress_mpa"])))
        out.update({prefix + k: v for k, v in stage.items() if k != "confinement_steps"})
        total += stage["confinement_steps"] + stage["steps"]
    if len(params.confining_mpa) >= 2:
        mc = mohr_coulomb_fit(params.confining_mpa, out["sigma1_peak_mpa"])
        out["friction_angle_deg"] = float(mc["friction_angle_deg"])
        out["cohesion_mpa"] = float(mc["cohesion_mpa"])
    out["steps"] = total
    out["wall_s"] = time.perf_counter() - t0
    return out


def triaxial3_stage(specimen: Specimen3, material, params: Triaxial3Params, sigma3: float,
                    control: RunControl | None = None, seed: int = 0) -> dict:
    """One confinement of :func:`run_triaxial3` on a fresh bonded model: stage 1 (every wall
    servoed to ``sigma3`` MPa), stage 2 (the platens driven, the facets keeping it). Returns the
    columns of :func:`load_between_platens3` (with ``lateral_stress_mpa``), its ``steps`` and
    ``n_cracks``, and ``confinement_steps`` (stage 1's)."""
    n = params.facets
    tan = math.tan(math.pi / n)
    model = build_model3(specimen, material, control, seed, params.relax_steps)
    cx, cy = add_lateral_facets(model, n)
    walls = model.walls
    target = sigma3 * 1e6

    def cross_section(m: Model3D) -> float:
        a = float(np.mean(_facet_apothems(m.walls, cx, cy)))
        return n * a * a * tan

    def update_areas(m: Model3D) -> None:
        w = m.walls
        a = float(np.mean(_facet_apothems(w, cx, cy)))
        w.servo_area_m2[0:2] = n * a * a * tan
        w.servo_area_m2[2:] = 2.0 * a * tan * float(w.pz[1] - w.pz[0])

    walls.servo[:] = 1
    walls.servo_target_pa[:] = target
    walls.servo_gain[:] = params.servo_gain
    walls.servo_vmax_m_s[:] = params.servo_max_velocity_m_s

    def confine_chunk() -> np.ndarray:
        update_areas(model)
        model.advance(params.chunk_steps, record_walls=True)
        return _wall_stresses_pa(model, slice(None))

    done, sig, settled = servo_to_confinement(
        confine_chunk, target, params.confinement_tolerance, params.chunk_steps,
        params.max_confinement_steps)
    if not settled:
        raise RuntimeError(f"triaxial3: confinement {sigma3} MPa not reached within "
                           f"{params.max_confinement_steps} steps (stresses "
                           f"{np.round(sig / 1e6, 3)} MPa)")
    walls.servo[0:2] = 0  # stage 2: the platens are driven, the facets keep sigma_3

    def lateral_stress(m: Model3D) -> dict:
        if len(m.last_wall_history) == 0:
            return {"lateral_stress_mpa": sigma3}
        return {"lateral_stress_mpa": float(np.mean(_wall_stresses_pa(m, slice(2, None))))
                / 1e6}

    stage = load_between_platens3(model, "z", params, cross_section, lateral_stress,
                                  servo_update=update_areas, stress_offset_mpa=sigma3)
    stage["confinement_steps"] = int(done)
    return stage
