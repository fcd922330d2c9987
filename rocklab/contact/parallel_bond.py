"""PFC's linear parallel-bond model (``linearpbond``) for 2D disks, as pure laws.

Formulation (Potyondy & Cundall 2004, IJRMMS 41:1329; Itasca PFC 5/6 manual, "Linear Parallel
Bond Model"; see ``design/notes-pbm-and-yade.md`` §1.2–1.4). Disks have out-of-plane thickness
``t`` (1 m by default):

* bond radius ``R_bar = lambda * min(R1, R2)``; area ``A_bar = 2 R_bar t``; moment of inertia
  ``I_bar = (2/3) R_bar^3 t``;
* bond stiffness per unit area ``kn_bar = E_bar / (R1 + R2)``, ``ks_bar = kn_bar / kappa_bar``;
* incremental force and moment, zero at installation (tension-positive normal force ``N``)::

      N   <- N   + kn_bar A_bar d(delta_n)      (d(delta_n) > 0 opening)
      F_s <- F_s - ks_bar A_bar d(delta_s)
      M   <- M   - kn_bar I_bar d(theta)         (d(theta) = (omega_2 - omega_1) dt)

* peripheral stresses ``sigma = N/A_bar + beta |M| R_bar / I_bar`` and ``tau = |F_s| / A_bar``
  (``beta`` the moment-contribution factor, 1 by default);
* failure: tension when ``sigma >= sigma_c``; otherwise shear when
  ``tau >= c - sigma_axial tan(phi)``, with ``sigma_axial = N/A_bar`` capped at ``sigma_c``
  (PFC's ``pbShearStrength``); ``c = K_sigma * sigma_c`` is the paper's strength ratio.
  A broken bond carries nothing; the contact reverts to the linear law.

Extensions (all off by default), used by the discrepancy analysis: per-bond strengths drawn
from a normal or Weibull distribution of given coefficient of variation (heterogeneity,
P&C 2004 §3.2); rolling resistance on the linear part (grain interlock, PFC ``rrlinear``); and a
fraction of the bondable pairs left unbonded as open microcracks whose apertures close under
load (crack closure, the concave-up toe of the stress–strain curve; Walsh 1965).

Closed forms for a lone bond (t = 1): tensile capacity ``2 R_bar sigma_c``, shear capacity
``2 R_bar c + |N| tan(phi)`` (bond in compression), bending capacity ``(2/3) R_bar^2 sigma_c/beta``.
"""
from __future__ import annotations

import math
from typing import Literal

from numba import njit
from pydantic import BaseModel, ConfigDict, Field, model_validator

#: bond state codes (PFC's ``pb_state``): never bonded, broken in tension, in shear, bonded
BOND_NONE = 0
BOND_BROKEN_TENSION = 1
BOND_BROKEN_SHEAR = 2
BOND_INTACT = 3


@njit(inline="always", cache=True)
def bond_geometry(radius_i, radius_j, radius_multiplier, thickness_m):
    """Bond radius [m], area [m^2] and moment of inertia [m^4] (2D, P&C 2004 eq. 6)."""
    rmin = radius_i if radius_i < radius_j else radius_j
    rbar = radius_multiplier * rmin
    area = 2.0 * rbar * thickness_m
    inertia = (2.0 / 3.0) * rbar * rbar * rbar * thickness_m
    return rbar, area, inertia


@njit(inline="always", cache=True)
def bond_update(normal_increment_m, shear_increment_m, rotation_increment_rad,
                normal_force_n, shear_force_n, moment_nm,
                kn_area_n_m, ks_area_n_m, kn_inertia_nm_rad):
    """Incremental bond force and moment (tension-positive normal force).

    Returns
    -------
    normal_force_n, shear_force_n, moment_nm : float
    """
    return (normal_force_n + kn_area_n_m * normal_increment_m,
            shear_force_n - ks_area_n_m * shear_increment_m,
            moment_nm - kn_inertia_nm_rad * rotation_increment_rad)


@njit(inline="always", cache=True)
def bond_failure(normal_force_n, shear_force_n, moment_nm, inv_area_m2, rbar_over_inertia_m3,
                 tensile_strength_pa, cohesion_pa, tan_friction, moment_factor):
    """Failure mode of a bond: 0 intact, 1 tensile, 2 shear (PFC ``pbSMax``/``pbShearStrength``).

    Takes ``1/A_bar`` and ``R_bar/I_bar`` (reciprocals: the hot loop saves two divisions).
    """
    sigma_axial = normal_force_n * inv_area_m2
    sigma = sigma_axial + moment_factor * math.fabs(moment_nm) * rbar_over_inertia_m3
    if sigma >= tensile_strength_pa:
        return BOND_BROKEN_TENSION
    if sigma_axial > tensile_strength_pa:
        sigma_axial = tensile_strength_pa
    tau = math.fabs(shear_force_n) * inv_area_m2
    # sigma_axial is tension-positive, so compression raises the shear strength
    if tau >= cohesion_pa - sigma_axial * tan_friction:
        return BOND_BROKEN_SHEAR
    return 0


class ParallelBondParams(BaseModel):
    """Micro-parameters of the parallel-bond material, in the paper's units (Tables 2 and 4)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    emod_gpa: float = Field(gt=0, description="particle effective modulus E_c [GPa]")
    kratio: float = Field(gt=0, description="particle stiffness ratio k_n/k_s [-]")
    pb_emod_gpa: float = Field(gt=0, description="bond effective modulus E_bar [GPa]")
    pb_kratio: float = Field(gt=0, description="bond stiffness ratio kn_bar/ks_bar [-]")
    pb_tensile_mpa: float = Field(gt=0, description="bond tensile strength sigma_c_bar [MPa]")
    strength_ratio: float = Field(gt=0, description="K_sigma = c_bar / sigma_c_bar [-]")
    friction: float = Field(ge=0, description="particle friction coefficient mu [-]")
    pb_friction_angle_deg: float = Field(ge=0, lt=90, description="bond friction angle phi_bar [deg]")
    pb_radius_multiplier: float = Field(gt=0, description="bond radius multiplier lambda [-]")
    pb_moment_factor: float = Field(1.0, ge=0, le=1, description="moment-contribution factor beta [-]")
    strength_distribution: Literal["uniform", "normal", "weibull"] = Field(
        "uniform", description="per-bond strength distribution ('uniform' = every bond the mean)")
    strength_cov: float = Field(0.0, ge=0, lt=1.0,
                                description="coefficient of variation of bond strengths [-]")
    rolling_friction: float = Field(
        0.0, ge=0, le=2.0, description="rolling-resistance coefficient mu_r (0: off) [-]")
    crack_fraction: float = Field(
        0.0, ge=0, lt=0.9,
        description="fraction of bondable pairs left as open microcracks (0: off) [-]")
    crack_closure_strain: float = Field(
        0.0, ge=0, lt=0.05,
        description="largest microcrack aperture over R1+R2: apertures uniform in [0, this] [-]")

    @model_validator(mode="after")
    def _spread_needs_distribution(self):
        if self.strength_cov > 0 and self.strength_distribution == "uniform":
            raise ValueError("strength_cov > 0 needs strength_distribution 'normal' or 'weibull'")
        if (self.crack_fraction > 0) != (self.crack_closure_strain > 0):
            raise ValueError("crack_fraction and crack_closure_strain are set together (both > 0)")
        return self


class ParallelBondModel:
    """Contact-model plugin object for ``parallel_bond`` (linear + linear parallel bond)."""

    name = "parallel_bond"
    Params = ParallelBondParams
    bonded = True
    description = ("PFC linearpbond: linear contact in parallel with a finite-size elastic bond "
                   "carrying force and moment; tensile / Mohr-Coulomb shear failure")

    def material(self, params: ParallelBondParams):
        from rocklab.engine.state import MaterialParams

        return MaterialParams.from_values(
            emod_pa=params.emod_gpa * 1e9,
            kratio=params.kratio,
            friction=params.friction,
            pb_emod_pa=params.pb_emod_gpa * 1e9,
            pb_kratio=params.pb_kratio,
            pb_tensile_pa=params.pb_tensile_mpa * 1e6,
            pb_cohesion_pa=params.strength_ratio * params.pb_tensile_mpa * 1e6,
            pb_friction_angle_deg=params.pb_friction_angle_deg,
            pb_radius_multiplier=params.pb_radius_multiplier,
            pb_moment_factor=params.pb_moment_factor,
            strength_distribution=params.strength_distribution,
            strength_cov=params.strength_cov,
            rolling_friction=params.rolling_friction,
            crack_fraction=params.crack_fraction,
            crack_closure_strain=params.crack_closure_strain,
        )


MODEL = ParallelBondModel()
