"""PFC's ``linear`` contact model (2D disks), as a pure law.

Formulation (Itasca PFC 5/6 manual, "Linear Model"; deformability method):

* normal stiffness ``k_n = A E* / L`` with ``A = 2 r t``, ``r = min(R1, R2)``, ``L = R1 + R2``
  between two disks, and ``k_n = 2 t E*`` against a wall (``A = 2 R t``, ``L = R``);
* shear stiffness ``k_s = k_n / kappa*`` (``kappa* = k_n/k_s``);
* normal force ``F_n = k_n * overlap`` (compression positive, absolute update, no tension);
* shear force updated incrementally, ``F_s <- F_s - k_s * d(delta_s)``, then capped by Coulomb
  friction ``|F_s| <= mu F_n``.

The functions below are scalar-in/scalar-out ``@njit`` helpers: the engine inlines them in its
contact loop (scalar helpers inline to nothing; see the ``_nrt=False`` note in
``rocklab/engine/kernel_template.py`` for what array-taking ones cost).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field

from rocklab.contact.law import (
    ContactMaterial,
    MaterialParams,
    UnbondedContactModel,
    compose_material,
    contact_radii,
)


@njit(inline="always", cache=True)
def disk_disk_normal_stiffness(radius_i, radius_j, emod_pa, thickness_m):
    """Linear normal stiffness between two disks, ``k_n = 2 t E min(R1,R2) / (R1+R2)`` [N/m]."""
    rmin = radius_i if radius_i < radius_j else radius_j
    return 2.0 * thickness_m * emod_pa * rmin / (radius_i + radius_j)


@njit(inline="always", cache=True)
def linear_force(overlap_m, shear_increment_m, shear_force_n, kn_n_m, ks_n_m, friction):
    """Linear contact force for one step.

    Parameters
    ----------
    overlap_m : float
        ``R1 + R2 - d`` [m]; the law is active only for ``overlap_m > 0``.
    shear_increment_m : float
        Relative shear displacement increment of piece 2 w.r.t. piece 1 this step [m].
    shear_force_n : float
        Shear force carried from the previous step [N] (history).
    kn_n_m, ks_n_m : float
        Normal and shear stiffness [N/m].
    friction : float
        Coulomb friction coefficient ``mu``.

    Returns
    -------
    normal_force_n, shear_force_n, slipping : float, float, bool
        Compression-positive normal force, updated shear force, and whether it slips.
    """
    # branch-free (selects, not jumps): neighbouring bonds flip between tension and compression
    # often enough that a branch here is mispredicted (measured -12 % per step at 1e4 disks);
    # out of contact fn = 0, so the cap 0 clears the shear force
    fn = kn_n_m * overlap_m if overlap_m > 0.0 else 0.0
    fs = shear_force_n - ks_n_m * shear_increment_m
    cap = friction * fn
    slipping = math.fabs(fs) > cap
    fs = min(max(fs, -cap), cap)
    return fn, fs, slipping


@njit(inline="always", cache=True)
def rolling_moment(normal_force_n, rotation_increment_rad, moment_nm, kr_nm_rad, mu_r_reff_m):
    """Rolling-resistance moment on piece 2 (PFC ``rrlinear``): incremental, capped.

    ``M <- M - k_r d(theta)``, ``|M| <= mu_r R_eff F_n``; zero out of contact.
    """
    if normal_force_n <= 0.0:
        return 0.0
    m = moment_nm - kr_nm_rad * rotation_increment_rad
    cap = mu_r_reff_m * normal_force_n
    if math.fabs(m) > cap:
        m = math.copysign(cap, m)
    return m


# ---------------------------------------------------------------------------------------------
# the law (rocklab.contact.law contract)
# ---------------------------------------------------------------------------------------------
#: per-contact floats: shear force [N] (history), PFC's reference gap g_r [m] (<= 0: the contact
#: touches once closed by -g_r; genesis uses it to keep locked-in forces), rolling moment [N m]
FLOAT_FIELDS = ("shear_force", "reference_gap_m", "rolling_moment")
STATE_FIELDS: tuple[str, ...] = ()
F_FS = 0
F_RGAP = 1
F_MR = 2


class LinearLaw(NamedTuple):
    """The law's parameters, SI (what the jitted functions receive as ``prm``)."""

    emod_pa: float
    inv_kratio: float
    friction: float
    rolling_friction: float


@njit(inline="always", cache=True)
def persistent(cf, cs, c):
    """Unbonded grains: a contact lives only while its particles touch (2D and 3D)."""
    return False


@njit(inline="always", cache=True)
def release(cf, cs, c):
    cf[c, F_FS] = 0.0
    cf[c, F_MR] = 0.0


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm, t):
    """``k_n + k_s`` and the rotational ``k_s R^2`` of each disk."""
    kn = disk_disk_normal_stiffness(ri, rj, prm.emod_pa, t)
    ks = kn * prm.inv_kratio
    return kn + ks, ks * ri * ri, ks * rj * rj


@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of the linear contact with its reference gap and optional rolling resistance;
    returns ``(F_n, F_s, M_r, nev)`` on ``j`` (contract of :mod:`rocklab.contact.law`; no
    breaks, so ``nev = log.nev``)."""
    ri = pair.ri
    rj = pair.rj
    rmin = ri if ri < rj else rj
    inv_l = 1.0 / (ri + rj)
    kn = 2.0 * pair.thickness_m * prm.emod_pa * rmin * inv_l
    fn, fs, _slip = linear_force(pair.overlap + cf[c, F_RGAP], pair.dus, cf[c, F_FS], kn,
                                 kn * prm.inv_kratio, prm.friction)
    cf[c, F_FS] = fs
    mom = 0.0
    if prm.rolling_friction > 0.0:
        reff = ri * rj * inv_l
        mr = rolling_moment(fn, pair.dtheta, cf[c, F_MR], kn * prm.inv_kratio * reff * reff,
                            prm.rolling_friction * reff)
        cf[c, F_MR] = mr
        mom = mr
    return fn, fs, mom, log.nev


def material_si(emod_pa: float, kratio: float, friction: float, rolling_friction: float = 0.0,
                plugin=None) -> ContactMaterial:
    """The engine material of an unbonded linear material in SI units."""
    law = LinearLaw(float(emod_pa), 1.0 / float(kratio), float(friction), float(rolling_friction))
    return compose_material(__name__, law, plugin or MODEL, emod_pa,
                            2.0 * float(emod_pa) * (1.0 + law.inv_kratio))


# -- Python-side helpers shared by the laws built on the linear contact ----------------------
def linear_normal_stiffness(model) -> np.ndarray:
    """``k_n = 2 t E min(R1,R2)/(R1+R2)`` of each live contact [N/m]."""
    ri, rj = contact_radii(model)
    return 2.0 * model.thickness_m * model.material.law.emod_pa * np.minimum(ri, rj) / (ri + rj)


def normal_forces(model) -> np.ndarray:
    """Compression-positive linear normal force of each live contact [N]: ``k_n (u + g_r)``,
    the overlap ``u`` shifted by the reference gap ``g_r``, as :func:`interact` pushes."""
    *_, overlap = model.contact_geometry()
    c = model.contacts
    return linear_normal_stiffness(model) * np.maximum(overlap + c.cf[: c.count, F_RGAP], 0.0)


def strain_energy_j(model) -> float:
    """Energy in the linear springs of the live contacts and the wall contacts [J]:
    ``k_n (u + g_r)^2 / 2 + F_s^2 / (2 k_s)`` per touching contact (the spring :func:`interact`
    pushes with), ``k_n,w u^2 / 2`` per wall contact."""
    c = model.contacts
    n = c.count
    e = 0.0
    if n:
        *_, overlap = model.contact_geometry()
        kn = linear_normal_stiffness(model)
        ks = kn * model.material.law.inv_kratio
        ov = np.maximum(overlap + c.cf[:n, F_RGAP], 0.0)
        e += float(np.sum(0.5 * kn * ov**2 + 0.5 * np.where(ov > 0, c.cf[:n, F_FS], 0.0) ** 2 / ks))
    wc = model.wall_contacts
    if wc.count:
        pw = wc.particle[: wc.count]
        ww = wc.wall[: wc.count]
        w = model.walls
        p = model.particles
        sd = (p.x[pw] - w.x0[ww]) * w.nx[ww] + (p.y[pw] - w.y0[ww]) * w.ny[ww]
        ov = np.maximum(p.radius[pw] - sd, 0.0)
        e += float(np.sum(0.5 * 2 * model.thickness_m * model.material.wall_emod_pa * ov**2))
    return e


def keep_locked_in_forces(model, packing_emod_pa: float, emod_pa: float) -> None:
    """Give each touching contact the reference gap that keeps its genesis force.

    Locked-in forces follow the installation stress, not the material: genesis packed with
    ``E_pack``, so each overlap ``u0`` gets ``g_r = -(1 - E_pack/E) u0``, which makes
    ``k_n(E) (u0 + g_r)`` equal the packing force ``k_n(E_pack) u0`` (PFC packs with the material
    itself and gets sigma_0 either way; this keeps the exact stiffness scaling of a calibration).
    """
    c = model.contacts
    *_, overlap = model.contact_geometry()
    touching = overlap > 0
    c.reference_gap_m[: c.count][touching] = -(1.0 - packing_emod_pa / emod_pa) * overlap[touching]


class LinearParams(MaterialParams):
    """Parameters of the linear contact model, in the paper's units (Table 2/4).

    The upper limits are physical (a modulus above 1000 GPa, stiffer than diamond, is a typo);
    the shared base refuses a value that overflows in SI units.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    emod_gpa: float = Field(gt=0, le=1000.0, description="effective modulus E_c [GPa]")
    kratio: float = Field(gt=0, le=100.0,
                          description="normal-to-shear stiffness ratio k_n/k_s [-]")
    friction: float = Field(ge=0, le=10.0, description="friction coefficient mu [-]")
    rolling_friction: float = Field(0.0, ge=0, le=2.0,
                                    description="rolling-resistance coefficient mu_r [-]")


class LinearModel(UnbondedContactModel):
    """Contact-model plugin object for ``linear`` (unbonded granular material)."""

    name = "linear"
    Params = LinearParams
    #: the plugin of the same model on spheres (:func:`rocklab.contact.law.model3d_of`)
    model3d = "rocklab.contact.linear3d:MODEL"
    description = "PFC linear contact: k_n = A E*/L, k_s = k_n/kappa, no tension, Coulomb friction"

    def material(self, params: LinearParams) -> ContactMaterial:
        return material_si(params.emod_gpa * 1e9, params.kratio, params.friction,
                           params.rolling_friction, plugin=self)

    # -- Python-side hooks (rocklab.contact.law) ---------------------------------------------
    def validate(self, material: ContactMaterial) -> None:
        from rocklab.contact.law import ParameterError

        law = material.law
        for name, value in (("emod_pa", law.emod_pa), ("kratio", 1.0 / law.inv_kratio)):
            if not (value > 0) or not math.isfinite(value):
                raise ParameterError(f"{name}: must be > 0 (got {value!r})")
        if not (law.friction >= 0) or not math.isfinite(law.friction):
            raise ParameterError(f"friction: must be >= 0 and finite (got {law.friction!r})")

    def install(self, model, pairs, rng, packing_emod_pa: float | None = None) -> int:
        """No bonds; with ``packing_emod_pa`` the locked-in forces are kept (reference gaps)."""
        model.prepare()
        if packing_emod_pa is not None:
            keep_locked_in_forces(model, packing_emod_pa, model.material.law.emod_pa)
        return 0

    normal_forces = staticmethod(normal_forces)
    strain_energy_j = staticmethod(strain_energy_j)


MODEL = LinearModel()
