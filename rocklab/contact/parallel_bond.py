"""PFC's linear parallel-bond model (``linearpbond``) for 2D disks, as pure laws.

Formulation (Potyondy & Cundall 2004, IJRMMS 41:1329; Itasca PFC 5/6 manual, "Linear Parallel
Bond Model", its sections on the force-displacement law and bond strength). Disks have out-of-plane thickness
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
from dataclasses import dataclass
from typing import ClassVar, Literal, NamedTuple

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field, model_validator

from rocklab.contact import linear as _linear
from rocklab.contact.law import (
    ContactMaterial,
    MaterialParams,
    ParameterError,
    compose_material,
    log_break,
)

#: bond state codes (PFC's ``pb_state``): never bonded, broken in tension, in shear, bonded
BOND_NONE = 0
BOND_BROKEN_TENSION = 1
BOND_BROKEN_SHEAR = 2
BOND_INTACT = 3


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


# ---------------------------------------------------------------------------------------------
# the law (rocklab.contact.law contract): the linear contact in parallel with the bond
# ---------------------------------------------------------------------------------------------
#: per-contact float columns: the linear law's own columns first (shear force, reference gap,
#: rolling moment: rocklab.contact.linear runs on them as a sub-model), then the bond's force,
#: moment, strengths and radius
FLOAT_FIELDS = _linear.FLOAT_FIELDS + ("bond_normal_force", "bond_shear_force", "bond_moment",
                                       "bond_tensile_pa", "bond_cohesion_pa", "bond_radius_m")
#: per-contact state column: PFC's pb_state
STATE_FIELDS = ("bond_state",)
F_FS = 0
F_RGAP = 1
F_MR = 2
F_BFN = 3
F_BFS = 4
F_BM = 5
F_BSIG = 6
F_BCOH = 7
F_BRBAR = 8
S_BOND = 0


#: The law's parameters, SI (what the jitted functions receive as ``prm``): the linear law's
#: (:class:`rocklab.contact.linear.LinearLaw`, under its names, which the linear part
#: :func:`rocklab.contact.linear.interact` reads from this same tuple), then the bond's.
ParallelBondLaw = NamedTuple("ParallelBondLaw", [
    *_linear.LinearLaw.__annotations__.items(),
    ("pb_emod_pa", float), ("pb_inv_kratio", float), ("pb_tan_friction", float),
    ("pb_moment_factor", float)])


@njit(inline="always", cache=True)
def persistent(cf, cs, c):
    """An intact bond holds its pair together, touching or not."""
    return cs[c, S_BOND] == BOND_INTACT


@njit(inline="always", cache=True)
def release(cf, cs, c):
    """Disks apart and no bond: the linear part's history goes (its own ``release``)."""
    _linear.release(cf, cs, c)


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm, t):
    """Linear ``k_n + k_s`` (rotation ``k_s R^2``) plus, while bonded, ``(kn_bar + ks_bar) A_bar``
    and ``ks_bar A_bar R^2 + kn_bar I_bar`` (PFC manual, "Mechanical timestep determination")."""
    ktr, kri, krj = _linear.stiffness(cf, cs, c, ri, rj, prm, t)
    if cs[c, S_BOND] == BOND_INTACT:
        rbar = cf[c, F_BRBAR]
        area = 2.0 * rbar * t
        inert = (2.0 / 3.0) * rbar * rbar * rbar * t
        knb = prm.pb_emod_pa / (ri + rj)
        ksb = knb * prm.pb_inv_kratio
        ktr += (knb + ksb) * area
        kri += ksb * area * ri * ri + knb * inert
        krj += ksb * area * rj * rj + knb * inert
    return ktr, kri, krj


@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of the linear contact (with its reference gap and optional rolling resistance)
    in parallel with the bond while intact; returns ``(F_n, F_s, M, nev)`` on ``j`` (contract of
    :mod:`rocklab.contact.law`). The bond's tension-positive ``N_bar`` enters as ``-N_bar``.

    The linear part is the linear law itself (:func:`rocklab.contact.linear.interact`, a
    sub-model on the first columns of the row, with its reference gap for open microcracks and
    its rolling resistance); the bond is added on top."""
    fn, fs, mom, nev = _linear.interact(cf, cs, c, pair, prm, log)
    t = pair.thickness_m
    inv_l = 1.0 / (pair.ri + pair.rj)
    if cs[c, S_BOND] == BOND_INTACT:
        rbar = cf[c, F_BRBAR]
        inv_rbar = 1.0 / rbar
        inv_t = 1.0 / t
        area = 2.0 * rbar * t
        inert = (2.0 / 3.0) * rbar * rbar * rbar * t
        knb = prm.pb_emod_pa * inv_l
        bfn, bfs, bm = bond_update(pair.dun, pair.dus, pair.dtheta, cf[c, F_BFN], cf[c, F_BFS],
                                   cf[c, F_BM], knb * area, knb * prm.pb_inv_kratio * area,
                                   knb * inert)
        # 1/A = 1/(2 R t) and R/I = 3/(2 R^2 t), from one division
        mode = bond_failure(bfn, bfs, bm, 0.5 * inv_rbar * inv_t,
                            1.5 * inv_rbar * inv_rbar * inv_t,
                            cf[c, F_BSIG], cf[c, F_BCOH], prm.pb_tan_friction,
                            prm.pb_moment_factor)
        if mode != 0:
            nev = log_break(log, nev, pair, pair.px, pair.py, mode, bfn, bfs, bm)
            cs[c, S_BOND] = mode
            cf[c, F_BFN] = 0.0
            cf[c, F_BFS] = 0.0
            cf[c, F_BM] = 0.0
        else:
            cf[c, F_BFN] = bfn
            cf[c, F_BFS] = bfs
            cf[c, F_BM] = bm
            fn -= bfn
            fs += bfs
            mom += bm
    return fn, fs, mom, nev


@dataclass(frozen=True)
class ParallelBondSI:
    """The parallel-bond material in SI units (what ``material_si`` takes; tests and the YADE
    cross-check build materials this way, the spec path through :class:`ParallelBondParams`)."""

    emod_pa: float
    kratio: float
    friction: float
    pb_emod_pa: float
    pb_kratio: float
    pb_tensile_pa: float
    pb_cohesion_pa: float
    pb_friction_angle_deg: float
    pb_radius_multiplier: float
    pb_moment_factor: float = 1.0
    strength_distribution: str = "uniform"
    strength_cov: float = 0.0
    rolling_friction: float = 0.0
    crack_fraction: float = 0.0
    crack_closure_strain: float = 0.0

    @property
    def bonded(self) -> bool:
        return self.pb_emod_pa > 0


def material_si(plugin=None, **values) -> ContactMaterial:
    """The engine material of a parallel-bond (or, with ``pb_emod_pa = 0``, a linear) material
    given in SI units (the fields of :class:`ParallelBondSI`); rejects non-physical values
    (:class:`~rocklab.contact.law.ParameterError` naming the field and value)."""
    si = ParallelBondSI(**values)
    validate_si(si)
    law = bond_law(si)
    return compose_material(__name__, law, plugin or MODEL, si.emod_pa,
                            2.0 * float(si.emod_pa) * (1.0 + law.inv_kratio), si.bonded, si)


def bond_law(si: ParallelBondSI) -> ParallelBondLaw:
    """The law's parameters (what the jitted functions receive) of the SI material ``si``, 2D
    and 3D: the reciprocal stiffness ratios and ``tan(phi_bar)``."""
    return ParallelBondLaw(
        emod_pa=float(si.emod_pa), inv_kratio=1.0 / float(si.kratio), friction=float(si.friction),
        rolling_friction=float(si.rolling_friction), pb_emod_pa=float(si.pb_emod_pa),
        pb_inv_kratio=1.0 / float(si.pb_kratio),
        pb_tan_friction=math.tan(math.radians(si.pb_friction_angle_deg)),
        pb_moment_factor=float(si.pb_moment_factor))


def _check_positive(name: str, value: float) -> None:
    if not (value > 0) or not math.isfinite(value):
        raise ParameterError(f"{name}: must be > 0 (got {value!r})")


def validate_si(si: ParallelBondSI) -> None:
    """Reject non-physical SI micro-parameters with a message naming the field and value."""
    _check_positive("emod_pa", si.emod_pa)
    _check_positive("kratio", si.kratio)
    if not (si.friction >= 0) or not math.isfinite(si.friction):
        raise ParameterError(f"friction: must be >= 0 and finite (got {si.friction!r})")
    if si.bonded:
        _check_positive("pb_emod_pa", si.pb_emod_pa)
        _check_positive("pb_kratio", si.pb_kratio)
        _check_positive("pb_tensile_pa", si.pb_tensile_pa)
        _check_positive("pb_cohesion_pa", si.pb_cohesion_pa)
        _check_positive("pb_radius_multiplier (lambda)", si.pb_radius_multiplier)
        if not 0 <= si.pb_friction_angle_deg < 90:
            raise ParameterError(
                f"pb_friction_angle_deg: must be in [0, 90) (got {si.pb_friction_angle_deg!r})")
    elif si.pb_emod_pa < 0:
        raise ParameterError(f"pb_emod_pa: must be >= 0 (got {si.pb_emod_pa!r})")


class ParallelBondParams(MaterialParams):
    """Micro-parameters of the parallel-bond material, in the paper's units (Tables 2 and 4).

    ``BOUNDS`` are the physical ranges a calibration searches in: the paper's Table 4 levels
    widened (moduli 1-200 GPa, stiffness ratios 1-5, K_sigma 0.5-3, mu 0.05-1.5, lambda
    0.5-1.5), and phi_bar up to the 85 deg of the paper's own calibrated step 6; a parameter that
    ends on one of them is reported by ``rocklab calibrate``. The Field limits are wider, only
    physical (moduli up to 1000 GPa, stiffer than diamond; bond strengths up to 10 GPa, about
    E/10 of the stiffest solids): beyond them a value is a typo, and the shared base refuses a
    value that overflows in SI units.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "emod_gpa": (1.0, 200.0), "kratio": (1.0, 5.0), "pb_emod_gpa": (1.0, 200.0),
        "pb_kratio": (1.0, 5.0), "pb_tensile_mpa": (1.0, 1000.0), "strength_ratio": (0.5, 3.0),
        "friction": (0.05, 1.5), "pb_friction_angle_deg": (0.0, 85.0),
        "pb_radius_multiplier": (0.5, 1.5)}

    emod_gpa: float = Field(gt=0, le=1000.0, description="particle effective modulus E_c [GPa]")
    kratio: float = Field(gt=0, le=100.0, description="particle stiffness ratio k_n/k_s [-]")
    pb_emod_gpa: float = Field(gt=0, le=1000.0, description="bond effective modulus E_bar [GPa]")
    pb_kratio: float = Field(gt=0, le=100.0, description="bond stiffness ratio kn_bar/ks_bar [-]")
    pb_tensile_mpa: float = Field(gt=0, le=10000.0,
                                  description="bond tensile strength sigma_c_bar [MPa]")
    strength_ratio: float = Field(gt=0, le=100.0, description="K_sigma = c_bar / sigma_c_bar [-]")
    friction: float = Field(ge=0, le=10.0, description="particle friction coefficient mu [-]")
    pb_friction_angle_deg: float = Field(ge=0, lt=90, description="bond friction angle phi_bar [deg]")
    pb_radius_multiplier: float = Field(gt=0, le=10.0,
                                        description="bond radius multiplier lambda [-]")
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
    #: the linear part's module and the row's column of the bond's normal force (the 3D
    #: plugin's differ: :class:`rocklab.contact.parallel_bond3d.ParallelBond3Model`)
    linear_part = _linear
    bond_normal_column = F_BFN
    #: the plugin of the same model on spheres, which a spec with 3D specimens runs
    #: (:func:`rocklab.contact.law.model3d_of`)
    model3d = "rocklab.contact.parallel_bond3d:MODEL"

    def material(self, params: ParallelBondParams) -> ContactMaterial:
        return material_si(
            plugin=self,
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

    # -- Python-side hooks (rocklab.contact.law) ---------------------------------------------
    def validate(self, material: ContactMaterial) -> None:
        validate_si(material.params)

    def install(self, model, pairs: np.ndarray, rng: np.random.Generator,
                packing_emod_pa: float | None = None) -> int:
        """Hand a packed specimen over to the material (P&C 2004 §3.1 step 5).

        A random fraction ``crack_fraction`` of the bondable ``pairs`` stays unbonded as open
        microcracks; bonds go on the others, stress-free, with per-bond strengths from the
        material's distribution (drawn from ``rng``); with ``packing_emod_pa`` the locked-in
        forces of the touching contacts are kept through their reference gaps. Returns the
        number of bonds.
        """
        si = material_si_of(model)
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        cracks = np.zeros((0, 2), dtype=np.int64)
        if si.crack_fraction > 0 and len(pairs):
            # open microcracks: a random subset of the bondable pairs stays unbonded, with an
            # aperture uniform in [0, crack_closure_strain * (R1 + R2)] (a negative reference gap)
            pick = rng.random(len(pairs)) < si.crack_fraction
            cracks, pairs = pairs[pick], pairs[~pick]
        nb = 0
        model.prepare()
        if si.bonded and len(pairs):
            nb = install_bonds(model, model.contact_rows(pairs), rng)
        c = model.contacts
        if packing_emod_pa is not None:
            _linear.keep_locked_in_forces(model, packing_emod_pa, si.emod_pa)
        if len(cracks):
            idx = model.contact_rows(cracks)
            r = model.particles.radius
            aperture = rng.random(len(cracks)) * si.crack_closure_strain * (
                r[cracks[:, 0]] + r[cracks[:, 1]])
            c.reference_gap_m[idx] = -aperture
        return nb

    def bond_summary(self, cf: np.ndarray, cs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per contact row: the bond state (0 none, 1/2 broken in tension/shear, 3 intact) and
        the bond's tension-positive normal force [N]."""
        return cs[:, S_BOND].copy(), cf[:, self.bond_normal_column].copy()

    def max_breaks(self, cf: np.ndarray, cs: np.ndarray) -> int:
        return int(np.count_nonzero(cs[:, S_BOND] == BOND_INTACT))

    def normal_forces(self, model) -> np.ndarray:
        """Compression-positive normal force of each live contact, linear part minus bond [N]."""
        c = model.contacts
        n = c.count
        fn = self.linear_part.normal_forces(model)
        bonded = c.cs[:n, S_BOND] == BOND_INTACT
        return fn - np.where(bonded, c.cf[:n, self.bond_normal_column], 0.0)

    def strain_energy_j(self, model) -> float:
        """Elastic energy in the linear springs and the intact bonds [J]."""
        c = model.contacts
        n = c.count
        e = _linear.strain_energy_j(model)
        bonded = np.nonzero(c.cs[:n, S_BOND] == BOND_INTACT)[0]
        law = model.material.law
        if len(bonded):
            r = model.particles.radius
            rsum = r[c.i[bonded]] + r[c.j[bonded]]
            rbar = c.cf[bonded, F_BRBAR]
            area = 2 * rbar * model.thickness_m
            inert = (2.0 / 3.0) * rbar**3 * model.thickness_m
            knb = law.pb_emod_pa / rsum
            ksb = knb * law.pb_inv_kratio
            e += float(np.sum(0.5 * c.cf[bonded, F_BFN] ** 2 / (knb * area)
                              + 0.5 * c.cf[bonded, F_BFS] ** 2 / (ksb * area)
                              + 0.5 * c.cf[bonded, F_BM] ** 2 / (knb * inert)))
        return e


def material_si_of(model) -> ParallelBondSI:
    return model.material.params


def install_bonds(model, rows: np.ndarray, rng: np.random.Generator) -> int:
    """Bond the contact ``rows``: state intact, force and moment zero (P&C 2004), radius
    ``lambda min(R)``, strengths the means or drawn per bond (normal truncated at > 0, or
    Weibull, same mean and coefficient of variation). Returns the number of bonds."""
    si = model.material.params
    c = model.contacts
    p = model.particles
    # draws follow the contacts' (sorted) order, whatever the order of the pairs asked for
    rows = np.sort(np.asarray(rows, dtype=np.int64))
    nb = len(rows)
    c.bond_state[rows] = BOND_INTACT
    c.bond_normal_force[rows] = 0.0
    c.bond_shear_force[rows] = 0.0
    c.bond_moment[rows] = 0.0
    rmin = np.minimum(p.radius[c.i[rows]], p.radius[c.j[rows]])
    c.bond_radius_m[rows] = si.pb_radius_multiplier * rmin
    factor = strength_factors(si.strength_distribution, si.strength_cov, nb, rng)
    c.bond_tensile_pa[rows] = si.pb_tensile_pa * factor
    # one draw per bond scales both strengths, keeping K_sigma = c/sigma_c per bond
    c.bond_cohesion_pa[rows] = si.pb_cohesion_pa * factor
    # the bonds add stiffness: the critical timestep must be re-estimated with them
    model.bonds_changed()
    return nb


def strength_factors(distribution: str, cov: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """Per-bond multipliers of the mean strength (mean 1, coefficient of variation ``cov``)."""
    if distribution == "uniform" or cov == 0 or n == 0:
        return np.ones(n)
    if distribution == "normal":
        f = rng.normal(1.0, cov, n)
        # truncate at > 0 by redrawing (P&C 2004 used normal strengths, necessarily positive)
        bad = f <= 0.05
        while bad.any():
            f[bad] = rng.normal(1.0, cov, int(bad.sum()))
            bad = f <= 0.05
        return f
    if distribution == "weibull":
        from scipy.optimize import brentq
        from scipy.special import gamma

        def cov_of(m):
            g1 = gamma(1 + 1 / m)
            return math.sqrt(gamma(1 + 2 / m) - g1 * g1) / g1

        m = brentq(lambda mm: cov_of(mm) - cov, 0.3, 200.0)
        scale = 1.0 / gamma(1 + 1 / m)
        return scale * rng.weibull(m, n)
    raise ValueError(f"strength_distribution: unknown {distribution!r}")


MODEL = ParallelBondModel()
