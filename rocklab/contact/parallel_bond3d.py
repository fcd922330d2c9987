"""PFC's linear parallel-bond model (``linearpbond``) for spheres (3D), as a pure law.

Formulation: Potyondy & Cundall 2004, IJRMMS 41:1329, §2.3 ("Parallel-bond formulation", eqs
6-12, written there for 3D with the polar moment J); Itasca PFC 6 manual, "Linear Parallel Bond
Model" (https://docs.itascacg.com/pfc600/common/contactmodel/linearpbond/doc/manual/cmlinearpbond.html),
its force-displacement law and bond strength, 3D case. The 2D law is
:mod:`rocklab.contact.parallel_bond`; both share the strengths' semantics and failure order.

* bond radius ``R_bar = lambda min(R1, R2)``; cross-section of the bond a disk in the contact
  plane: area ``A_bar = pi R_bar^2``, moment of inertia about a diameter
  ``I_bar = pi R_bar^4 / 4``, polar moment ``J_bar = pi R_bar^4 / 2``;
* bond stiffness per unit area ``kn_bar = E_bar / (R1 + R2)``, ``ks_bar = kn_bar / kappa_bar``;
* incremental force and moment, zero at installation (tension-positive normal force ``F_bar_n``;
  the bond's force ``F_bar = -F_bar_n n + F_bar_s`` on ``j`` and its moment
  ``M_bar = M_bar_t n + M_bar_b``, twisting and bending)::

      F_bar_n <- F_bar_n + kn_bar A_bar d(delta_n)          (d(delta_n) > 0 opening)
      F_bar_s <- F_bar_s - ks_bar A_bar d(delta_s)          (two shear components)
      M_bar_t <- M_bar_t - ks_bar J_bar d(theta_t)          (twist: d(theta).n)
      M_bar_b <- M_bar_b - kn_bar I_bar d(theta_b)          (bend: d(theta) - d(theta_t) n)

  the previous vectors ``F_bar_s`` and ``M_bar`` carried into this step's contact frame first
  (:func:`rocklab.contact.law3d.rotate_history`);
* peripheral stresses (PFC 6, "Parallel-bond strength"; P&C 2004 eqs 11-12, with PFC's
  moment-contribution factor ``beta``)::

      sigma_bar = F_bar_n / A_bar + beta |M_bar_b| R_bar / I_bar
      tau_bar   = |F_bar_s| / A_bar + beta |M_bar_t| R_bar / J_bar

* failure: tension when ``sigma_bar >= sigma_c``; otherwise shear when
  ``tau_bar >= c - sigma tan(phi)`` with ``sigma = F_bar_n / A_bar`` capped at ``sigma_c``
  (PFC's shear strength ``tau_c = c - sigma tan(phi_bar)``); a broken bond carries nothing and
  the contact reverts to the linear law (:mod:`rocklab.contact.linear3d`).

Closed forms for a lone bond (each load alone): tensile capacity ``pi R_bar^2 sigma_c``; shear
capacity ``pi R_bar^2 c`` (``F_bar_n = 0``); twisting capacity ``c J_bar / (beta R_bar)
= pi R_bar^3 c / (2 beta)``; bending capacity ``sigma_c I_bar / (beta R_bar)
= pi R_bar^3 sigma_c / (4 beta)``.

Of the 2D law's extensions, the strength distributions and rolling resistance (on the linear
part, :mod:`rocklab.contact.linear3d`) exist in 3D; open microcracks do not yet, and the
material refuses them.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from rocklab.contact import linear3d as _linear
from rocklab.contact.law import ContactMaterial, ParameterError, compose_material
from rocklab.contact.law3d import log_break3, rotate_history, shear_update
from pydantic import model_validator

from rocklab.contact.parallel_bond import (
    BOND_BROKEN_SHEAR,
    BOND_BROKEN_TENSION,
    BOND_INTACT,
    BOND_NONE,
    ParallelBondLaw,
    ParallelBondModel,
    ParallelBondParams,
    ParallelBondSI,
    S_BOND,
    bond_law,
    persistent,  # noqa: F401 - the law's persistent: an intact bond holds (row layout as in 2D)
    strength_factors,
    validate_si,
)

__all__ = ["BOND_BROKEN_SHEAR", "BOND_BROKEN_TENSION", "BOND_INTACT", "BOND_NONE",
           "DIMENSION", "MODEL", "material_si"]

#: the seam's dimension (rocklab.contact.law3d)
DIMENSION = 3

#: per-contact floats: the linear law's columns first (rocklab.contact.linear3d runs on them as
#: a sub-model), then the bond's normal force, shear force and moment vectors, strengths, radius
FLOAT_FIELDS = _linear.FLOAT_FIELDS + (
    "bond_normal_force", "bond_shear_force_x", "bond_shear_force_y", "bond_shear_force_z",
    "bond_moment_x", "bond_moment_y", "bond_moment_z", "bond_tensile_pa", "bond_cohesion_pa",
    "bond_radius_m")
STATE_FIELDS = ("bond_state",)
F_BFN = len(_linear.FLOAT_FIELDS)
F_BFSX = F_BFN + 1
F_BMX = F_BFN + 4
F_BSIG = F_BFN + 7
F_BCOH = F_BFN + 8
F_BRBAR = F_BFN + 9

#: The law's parameters, SI: the 2D law's (:class:`rocklab.contact.parallel_bond.ParallelBondLaw`:
#: the linear law's, which the linear part reads from this same tuple, then the bond's)
ParallelBond3Law = ParallelBondLaw


class BondSection(NamedTuple):
    """A bond's cross-section and stiffnesses (all SI), with the reciprocals the strength
    check needs (from one division: the hot loop saves four)."""

    area_m2: float
    """``A_bar = pi R_bar^2``"""
    inertia_m4: float
    """``I_bar = pi R_bar^4 / 4``"""
    polar_m4: float
    """``J_bar = pi R_bar^4 / 2``"""
    kn_pa_m: float
    """``kn_bar = E_bar / (R1 + R2)`` [Pa/m]"""
    ks_pa_m: float
    """``ks_bar = kn_bar / kappa_bar`` [Pa/m]"""
    inv_area_m2: float
    """``1 / A_bar = 1 / (pi R_bar^2)`` [1/m^2]"""
    rbar_over_inertia_m3: float
    """``R_bar / I_bar = 4 / (pi R_bar^3)`` [1/m^3]"""


@njit(inline="always", cache=True)
def bond_section(rbar_m, ri, rj, prm):
    """The :class:`BondSection` of a bond of radius ``rbar_m`` between spheres ``ri, rj`` [m]."""
    r2 = rbar_m * rbar_m
    kn = prm.pb_emod_pa / (ri + rj)
    inv_r = 1.0 / rbar_m
    inv_pi_r2 = inv_r * inv_r * (1.0 / math.pi)
    return BondSection(math.pi * r2, 0.25 * math.pi * r2 * r2, 0.5 * math.pi * r2 * r2, kn,
                       kn * prm.pb_inv_kratio, inv_pi_r2, 4.0 * inv_pi_r2 * inv_r)


@njit(inline="always", cache=True)
def bond_failure3(normal_force_n, shear_force_n, twist_nm, bend_nm, sec, tensile_strength_pa,
                  cohesion_pa, prm):
    """Failure mode of a 3D bond: 0 intact, 1 tensile, 2 shear (module docstring). Forces and
    moments are magnitudes but the tension-positive ``normal_force_n``; ``R_bar/J_bar`` is half
    ``R_bar/I_bar``."""
    sigma_axial = normal_force_n * sec.inv_area_m2
    beta = prm.pb_moment_factor
    sigma = sigma_axial + beta * bend_nm * sec.rbar_over_inertia_m3
    if sigma >= tensile_strength_pa:
        return BOND_BROKEN_TENSION
    if sigma_axial > tensile_strength_pa:
        sigma_axial = tensile_strength_pa
    tau = shear_force_n * sec.inv_area_m2 + beta * twist_nm * 0.5 * sec.rbar_over_inertia_m3
    if tau >= cohesion_pa - sigma_axial * prm.pb_tan_friction:
        return BOND_BROKEN_SHEAR
    return 0


@njit(inline="always", cache=True)
def release(cf, cs, c):
    """Spheres apart and no bond: the linear part's history goes."""
    _linear.release(cf, cs, c)


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm):
    """Linear ``k_n + k_s`` (rotation ``k_s R^2``) plus, while bonded, ``(kn_bar + ks_bar)
    A_bar`` and ``ks_bar A_bar R^2 + max(kn_bar I_bar, ks_bar J_bar)`` (PFC manual,
    "Mechanical timestep determination": the stiffest rotational degree of freedom)."""
    ktr, kri, krj = _linear.stiffness(cf, cs, c, ri, rj, prm)
    if cs[c, S_BOND] == BOND_INTACT:
        sec = bond_section(cf[c, F_BRBAR], ri, rj, prm)
        ktr += (sec.kn_pa_m + sec.ks_pa_m) * sec.area_m2
        krot = max(sec.kn_pa_m * sec.inertia_m4, sec.ks_pa_m * sec.polar_m4)
        kri += sec.ks_pa_m * sec.area_m2 * ri * ri + krot
        krj += sec.ks_pa_m * sec.area_m2 * rj * rj + krot
    return ktr, kri, krj


@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of the linear contact in parallel with the bond while intact; returns
    ``(F_n, F_sx, F_sy, F_sz, M_x, M_y, M_z, nev)`` on ``j`` (contract of
    :mod:`rocklab.contact.law3d`). The bond's tension-positive ``F_bar_n`` enters as
    ``-F_bar_n``; the bond's updates and strength are the module docstring's."""
    fn, fx, fy, fz, mx, my, mz, nev = _linear.interact(cf, cs, c, pair, prm, log)
    if cs[c, S_BOND] == BOND_INTACT:
        nx = pair.nx
        ny = pair.ny
        nz = pair.nz
        rbar = cf[c, F_BRBAR]
        sec = bond_section(rbar, pair.ri, pair.rj, prm)
        kna = sec.kn_pa_m * sec.area_m2
        ksa = sec.ks_pa_m * sec.area_m2
        bfn = cf[c, F_BFN] + kna * pair.dun
        # shear force: carried into this frame, incremented, kept in the plane
        sx, sy, sz = shear_update(pair, cf[c, F_BFSX], cf[c, F_BFSX + 1], cf[c, F_BFSX + 2], ksa)
        # moment: carried into this frame, split into twist (along n) and bend (in the plane)
        bx, by, bz = rotate_history(pair, cf[c, F_BMX], cf[c, F_BMX + 1], cf[c, F_BMX + 2])
        mt = bx * nx + by * ny + bz * nz
        bx -= mt * nx
        by -= mt * ny
        bz -= mt * nz
        dtt = pair.dthx * nx + pair.dthy * ny + pair.dthz * nz
        mt -= sec.ks_pa_m * sec.polar_m4 * dtt
        kni = sec.kn_pa_m * sec.inertia_m4
        bx -= kni * (pair.dthx - dtt * nx)
        by -= kni * (pair.dthy - dtt * ny)
        bz -= kni * (pair.dthz - dtt * nz)
        fs_mag = math.sqrt(sx * sx + sy * sy + sz * sz)
        mb_mag = math.sqrt(bx * bx + by * by + bz * bz)
        mode = bond_failure3(bfn, fs_mag, math.fabs(mt), mb_mag, sec, cf[c, F_BSIG],
                             cf[c, F_BCOH], prm)
        if mode != 0:
            nev = log_break3(log, nev, pair, pair.px, pair.py, pair.pz, mode, bfn, fs_mag,
                             math.fabs(mt), mb_mag)
            cs[c, S_BOND] = mode
            for k in range(F_BFN, F_BMX + 3):
                cf[c, k] = 0.0
        else:
            cf[c, F_BFN] = bfn
            cf[c, F_BFSX] = sx
            cf[c, F_BFSX + 1] = sy
            cf[c, F_BFSX + 2] = sz
            mx += bx + mt * nx
            my += by + mt * ny
            mz += bz + mt * nz
            cf[c, F_BMX] = bx + mt * nx
            cf[c, F_BMX + 1] = by + mt * ny
            cf[c, F_BMX + 2] = bz + mt * nz
            fn -= bfn
            fx += sx
            fy += sy
            fz += sz
    return fn, fx, fy, fz, mx, my, mz, nev


def material_si(plugin=None, **values) -> ContactMaterial:
    """The engine material of a 3D parallel-bond (or, with ``pb_emod_pa = 0``, a linear sphere)
    material given in SI units, the fields of
    :class:`rocklab.contact.parallel_bond.ParallelBondSI` (validated as in 2D); open
    microcracks are 2D only so far and refused here."""
    si = ParallelBondSI(**values)
    validate_si(si)
    if not (si.rolling_friction >= 0) or not math.isfinite(si.rolling_friction):
        raise ParameterError(f"rolling_friction: must be >= 0 and finite "
                             f"(got {si.rolling_friction!r})")
    for name in ("crack_fraction", "crack_closure_strain"):
        if getattr(si, name) != 0:
            raise ParameterError(f"{name}: not available in 3D yet (got {getattr(si, name)!r})")
    law = bond_law(si)
    return compose_material(__name__, law, plugin or MODEL, si.emod_pa,
                            math.pi * float(si.emod_pa) * (1.0 + law.inv_kratio), si.bonded, si)


class ParallelBond3Params(ParallelBondParams):
    """The 2D parallel bond's micro-parameters (:class:`rocklab.contact.parallel_bond.
    ParallelBondParams`: the same names, units, limits and calibration bounds), for spheres;
    open microcracks are 2D only so far and refused."""

    @model_validator(mode="after")
    def _no_2d_only_extensions(self):
        for name in ("crack_fraction", "crack_closure_strain"):
            if getattr(self, name) != 0:
                raise ValueError(f"{name}: not available in 3D yet (must be 0)")
        return self


class ParallelBond3Model(ParallelBondModel):
    """The plugin object of ``parallel_bond3d`` (linear + linear parallel bond, spheres): the
    3D form of ``parallel_bond`` (its ``model3d``), which a spec with 3D specimens runs; not an
    entry point of its own. The 2D plugin's ``validate``, ``bond_summary``, ``max_breaks`` and
    ``normal_forces``, on the 3D rows."""

    name = "parallel_bond3d"
    Params = ParallelBond3Params
    model3d = None  # it is the 3D form
    linear_part = _linear
    bond_normal_column = F_BFN
    description = ("PFC3D linearpbond: linear sphere contact in parallel with a disk-shaped "
                   "elastic bond carrying force, twisting and bending moment; tensile / "
                   "Mohr-Coulomb shear failure")

    def material(self, params: ParallelBond3Params) -> ContactMaterial:
        """The engine material of ``params`` in SI units (the 2D plugin's conversion)."""
        return material_si(
            plugin=self, emod_pa=params.emod_gpa * 1e9, kratio=params.kratio,
            friction=params.friction, pb_emod_pa=params.pb_emod_gpa * 1e9,
            pb_kratio=params.pb_kratio, pb_tensile_pa=params.pb_tensile_mpa * 1e6,
            pb_cohesion_pa=params.strength_ratio * params.pb_tensile_mpa * 1e6,
            pb_friction_angle_deg=params.pb_friction_angle_deg,
            pb_radius_multiplier=params.pb_radius_multiplier,
            pb_moment_factor=params.pb_moment_factor,
            strength_distribution=params.strength_distribution,
            strength_cov=params.strength_cov, rolling_friction=params.rolling_friction)

    def install(self, model, pairs: np.ndarray, rng: np.random.Generator,
                packing_emod_pa: float | None = None) -> int:
        """Bond the contacts of ``pairs`` ((B, 2), i < j), stress-free, with per-bond strengths
        from the material's distribution (P&C 2004 §3.1 step 5); with ``packing_emod_pa`` the
        touching contacts keep their packing forces through their reference gaps (as in 2D).
        Returns the number of bonds."""
        si = model.material.params
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        model.prepare()
        if packing_emod_pa is not None:
            _linear.keep_locked_in_forces(model, packing_emod_pa, si.emod_pa)
        if not si.bonded or not len(pairs):
            return 0
        rows = np.sort(model.contact_rows(pairs))
        c = model.contacts
        r = model.particles.radius
        c.bond_state[rows] = BOND_INTACT
        c.cf[rows, F_BFN:F_BMX + 3] = 0.0
        c.bond_radius_m[rows] = si.pb_radius_multiplier * np.minimum(r[c.i[rows]], r[c.j[rows]])
        factor = strength_factors(si.strength_distribution, si.strength_cov, len(rows), rng)
        c.bond_tensile_pa[rows] = si.pb_tensile_pa * factor
        c.bond_cohesion_pa[rows] = si.pb_cohesion_pa * factor
        model.bonds_changed()
        return len(rows)

    def strain_energy_j(self, model) -> float:
        """Elastic energy in the linear springs and the intact bonds [J]:
        ``F_n^2/(2 kn A) + |F_s|^2/(2 ks A) + M_t^2/(2 ks J) + |M_b|^2/(2 kn I)`` per bond."""
        c = model.contacts
        n = c.count
        e = _linear.strain_energy_j(model)
        b = np.nonzero(c.cs[:n, S_BOND] == BOND_INTACT)[0]
        if len(b):
            law = model.material.law
            r = model.particles.radius
            # split with the normal the moment was computed with (the engine's, per contact)
            nx, ny, nz = c.nrm[b, 0], c.nrm[b, 1], c.nrm[b, 2]
            rbar = c.cf[b, F_BRBAR]
            area = math.pi * rbar**2
            inert = 0.25 * math.pi * rbar**4
            knb = law.pb_emod_pa / (r[c.i[b]] + r[c.j[b]])
            ksb = knb * law.pb_inv_kratio
            m = c.cf[b, F_BMX:F_BMX + 3]
            mt = m[:, 0] * nx + m[:, 1] * ny + m[:, 2] * nz
            mb2 = np.sum(m**2, axis=1) - mt**2
            fs2 = np.sum(c.cf[b, F_BFSX:F_BFSX + 3] ** 2, axis=1)
            e += float(np.sum(0.5 * c.cf[b, F_BFN] ** 2 / (knb * area)
                              + 0.5 * fs2 / (ksb * area)
                              + 0.5 * mt**2 / (ksb * 2 * inert)
                              + 0.5 * mb2 / (knb * inert)))
        return e


MODEL = ParallelBond3Model()
