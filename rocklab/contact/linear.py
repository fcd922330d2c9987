"""PFC's ``linear`` contact model (2D disks), as a pure law.

Formulation (Itasca PFC 5/6 manual, "Linear Model"; deformability method):

* normal stiffness ``k_n = A E* / L`` with ``A = 2 r t``, ``r = min(R1, R2)``, ``L = R1 + R2``
  between two disks, and ``k_n = 2 t E*`` against a wall (``A = 2 R t``, ``L = R``);
* shear stiffness ``k_s = k_n / kappa*`` (``kappa* = k_n/k_s``);
* normal force ``F_n = k_n * overlap`` (compression positive, absolute update, no tension);
* shear force updated incrementally, ``F_s <- F_s - k_s * d(delta_s)``, then capped by Coulomb
  friction ``|F_s| <= mu F_n``.

The functions below are scalar-in/scalar-out ``@njit`` helpers: the engine inlines them in its
contact loop (array-taking helpers in the hot loop are 10x slower, notes-performance §3.7).
"""
from __future__ import annotations

import math

from numba import njit
from pydantic import BaseModel, ConfigDict, Field


@njit(inline="always", cache=True)
def disk_disk_normal_stiffness(radius_i, radius_j, emod_pa, thickness_m):
    """Linear normal stiffness between two disks, ``k_n = 2 t E min(R1,R2) / (R1+R2)`` [N/m]."""
    rmin = radius_i if radius_i < radius_j else radius_j
    return 2.0 * thickness_m * emod_pa * rmin / (radius_i + radius_j)


@njit(inline="always", cache=True)
def disk_wall_normal_stiffness(emod_pa, thickness_m):
    """Linear normal stiffness of a disk against a wall, ``k_n = 2 t E`` [N/m] (radius-free)."""
    return 2.0 * thickness_m * emod_pa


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


class LinearParams(BaseModel):
    """Parameters of the linear contact model, in the paper's units (Table 2/4)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    emod_gpa: float = Field(gt=0, description="effective modulus E_c [GPa]")
    kratio: float = Field(gt=0, description="normal-to-shear stiffness ratio k_n/k_s [-]")
    friction: float = Field(ge=0, description="friction coefficient mu [-]")
    rolling_friction: float = Field(0.0, ge=0, le=2.0,
                                    description="rolling-resistance coefficient mu_r [-]")


class LinearModel:
    """Contact-model plugin object for ``linear`` (unbonded granular material)."""

    name = "linear"
    Params = LinearParams
    bonded = False
    description = "PFC linear contact: k_n = A E*/L, k_s = k_n/kappa, no tension, Coulomb friction"

    def material(self, params: LinearParams):
        from rocklab.engine.state import MaterialParams

        return MaterialParams.from_values(
            emod_pa=params.emod_gpa * 1e9,
            kratio=params.kratio,
            friction=params.friction,
            pb_emod_pa=0.0,
            pb_kratio=1.0,
            pb_tensile_pa=0.0,
            pb_cohesion_pa=0.0,
            pb_friction_angle_deg=0.0,
            pb_radius_multiplier=1.0,
            pb_moment_factor=1.0,
            rolling_friction=params.rolling_friction,
        )


MODEL = LinearModel()
