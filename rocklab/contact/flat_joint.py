"""PFC's flat-joint contact model (``flatjoint``, PFC 5/6/7, 2D) as a law behind the contact seam.

Sources: Itasca, "Flat-Joint Model" (PFC 7.0 manual, ``cmflatjoint.html``; read in full in the
mirror ``funj-student/itasca-docs-cn``), cited as [S1 eq.N]; Potyondy (2015), Geosystem
Engineering 18(1):1-28 [S4]; the fistPkg25 scripts ``Test-TwoGrains``/``mpParams`` [S6] of
Itasca's PFC-fishPKG (section numbers §N below follow the manual page's: 1 geometry, 2
kinematics, 3 force-displacement, 4 stiffness, 5 strength, 6 genesis). Tags: [Doc] stated by
the manual, [Inf] derived here (and checked by quadrature or closed form in the tests).

Sign conventions
----------------
Inside this module the manual's convention holds: the element normal force ``F_n`` and stress
``sigma`` are **tension-positive**, gaps ``g > 0`` are open. What :func:`interact` returns to
the engine is the seam's convention: ``fn`` **compression-positive**. The Python-side hooks
(:meth:`FlatJointModel.normal_forces`) report compression-positive forces; the crack log and
:meth:`FlatJointModel.bond_summary` report the element/bond force tension-positive, as the
parallel bond's crack log does.

Frame: ``n`` from disk ``i`` (piece 1) to disk ``j`` (piece 2), ``t = (-n_y, n_x)``; the
interface is centred on the contact point and follows ``n`` every step [S1, §1].

Geometry (§1; [S1 eqs.2, 19])
-----------------------------
* interface of length ``2 R_bar`` and thickness ``t``, ``R_bar = lambda min(R1, R2)``, fixed at
  installation;
* ``N_r`` elements of half-length ``r_bar = R_bar / N_r`` and area ``A = 2 r_bar t``; element
  ``e = 1..N_r`` has its centroid at ``x_c + rho(e) t`` with
  ``rho(e) = R_bar (N_r + 1 - 2e) / N_r`` (``e = 1`` at the ``+t`` end).

Kinematics (§2; [S1 eqs.3, 4, 18-20])
-------------------------------------
Accumulated, never recomputed from positions (they start at ``g_0``, 0, 0 at installation)::

    g_s     <- g_s + d(delta_n)            (surface gap, opening positive; starts at g_0)
    theta_b <- theta_b + d(theta)          (relative rotation, d(theta) = (w_j - w_i) dt)
    delta_s <- delta_s + d(delta_s)        (only for the activity test in 2D)

Gap along the interface (small angle): ``g(rho) = g_s - rho theta_b`` [S1 eq.3, mapping Inf].
Element ends: ``g_a = g_s - (rho + r_bar) theta_b`` (toward ``+t``), ``g_b = g_s - (rho - r_bar)
theta_b``; centroid gap ``g(e) = g_s - rho theta_b``.

Normal stress [S1 eq.17]: ``sigma = k_n g`` if the element is bonded or ``g < 0``, else 0.
Stiffness per unit area, deformability method [S1 eq.29]: ``k_n = E* / (R1 + R2)``,
``k_s = k_n / kappa*``.

Closed-form element integrals [S1 eqs.30-36; checked by quadrature in the tests]
--------------------------------------------------------------------------------
``F_n = int sigma dA`` and the element moment about its centroid ``M_b`` (positive in the
sense of ``rho F_n``)::

    bonded, or g_a <= 0 and g_b <= 0:   F_n = k_n r_bar t (g_a + g_b)
                                        M_b = k_n r_bar^2 t (g_a - g_b) / 3
    unbonded, g_a >= 0 and g_b >= 0:    F_n = M_b = 0
    unbonded, g_a < 0 < g_b:            F_n = k_n r_bar t g_a^2 / (g_a - g_b)
                                        M_b = k_n r_bar^2 t g_a^2 (g_a - 3 g_b) / (3 (g_b - g_a)^2)
    unbonded, g_b < 0 < g_a:            F_n = k_n r_bar t g_b^2 / (g_b - g_a)
                                        M_b = k_n r_bar^2 t g_b^2 (3 g_a - g_b) / (3 (g_b - g_a)^2)

(the last ``M_b`` is the manual's ``[-(g_b - g_a)^3 - g_a^2 (g_a - 3 g_b)] / (3 (g_b - g_a)^2)``
simplified [Inf]).

Per-element update, in the manual's order (§3; [S1 steps 1-3])
---------------------------------------------------------------
1. Normal: ``F_n`` from the closed forms, ``sigma(e) = F_n / A``.
   Bonded and ``sigma(e) > sigma_c``: tensile break, state 1, ``F_n = F_s = 0`` this step, crack
   logged, step 2 skipped. Unbonded and ``sigma(e) >= 0``: ``F_s = 0``, step 2 skipped.
2. Shear: trial ``F_s' = F_s - k_s A alpha d(delta_s)`` with ``alpha = g1 / (g1 - g0)`` if the
   element is unbonded and its centroid gap went from ``g0 > 0`` to ``g1 < 0`` this step, else
   ``alpha = 1`` (T10). ``tau' = |F_s'| / A``.
   Unbonded: ``tau_c = -mu sigma(e)``; ``F_s = F_s'`` if ``tau' <= tau_c``, else
   ``F_s = sign(F_s') tau_c A`` (Coulomb sliding).
   Bonded: ``tau_c = c - sigma(e) tan(phi)``; if ``tau' > tau_c``: shear break, state 2,
   ``F_s = 0`` (residual mode ``M_r = 0``, no residual cohesion), ``F_n`` recomputed as unbonded,
   crack logged.
3. Bending: ``M_b`` from the closed forms with the element's (new) state.

Resultants on piece 2 [S1 eqs.12-16]: ``F = sum_e (-F_n(e) n + F_s(e) t)``,
``M = sum_e [rho(e) F_n(e) + M_b(e)]`` (about the contact point; the engine adds the lever-arm
moments of ``F``). So :func:`interact` returns ``fn = -sum F_n``, ``fs = sum F_s``, ``moment = M``.
Elements that broke keep compression and friction, so a damaged interface resists rotation
(T6, §7).

Failure codes and cracks (§5; [S1, S6 ck.fis])
----------------------------------------------
Element states (PFC's): 0 unbonded (slit or gapped), 1 broken in tension, 2 broken in shear,
3 bonded. Every element break logs one crack with :func:`rocklab.contact.law.log_break` at the
element centroid ``x_c + rho(e) t``, with the element's ``F_n`` (tension-positive), ``F_s`` (the
trial force for a shear break) and ``M_b`` at failure.

Activity (§5; [S1])
-------------------
The interface stays active while any element is bonded or ``sqrt(g_s^2 + delta_s^2) <= 2 R_bar``.
Once that fails (checked at the end of each step) it is deactivated (``fj_kind = 2``): its
float state is zeroed, its element states are kept as a record (0/1/2), and from the next step
the pair is an ordinary linear contact. (PFC re-activates an inactive flat joint whose pieces
touch again with fresh unbonded surfaces; here it stays linear: new contacts of a flat-jointed
material get the linear model anyway [S1, S7, §6].)

Linear branch (``fj_kind`` 0 or 2; a row of zeros is a fresh linear contact)
----------------------------------------------------------------------------
PFC's linear model, :func:`rocklab.contact.linear.linear_force` with the overlap shifted by the
reference gap (``overlap + reference_gap_m``), ``k_n = 2 t E_lin min(R)/(R1 + R2)``,
``k_s = k_n / kappa_lin``, friction ``mu_lin``. The linear group defaults to the flat joint's
``E*``, ``kappa*`` and ``mu`` (fistPkg's ``mpParams`` set it separately [S6]).

Timestep stiffness (§4; manual section not retrieved, fully bonded values bound every damage
state [Inf, as the parallel bond])
-------------------------------------------------------------------------------------------------
Flat joint: ``k_tr = (k_n + k_s) 2 R_bar t``; ``k_rot,i = k_s 2 R_bar t R_i^2 + k_n I`` with
``I = (2/3) t R_bar^3``. Linear rows: ``k_n + k_s`` and ``k_s R_i^2``.

Energy [S1 eqs.25-28] (per element, exact for bonded and fully closed elements)::

    E_k(e) = 1/2 [F_n^2 / (k_n A) + F_s^2 / (k_s A) + M_b^2 / (k_n I_e)],  I_e = (2/3) t r_bar^3

Per-contact state layout (``ContactMaterial.float_fields`` / ``state_fields``)
---------------------------------------------------------------------------------
float64: ``linear_shear_force_n`` [N] (linear branch history), ``reference_gap_m`` [m] (linear
branch reference gap), ``fj_radius_m`` R_bar [m], ``fj_gap_m`` g_s [m], ``fj_rotation_rad``
theta_b [rad], ``fj_shear_m`` delta_s [m], ``fj_tensile_pa`` sigma_c [Pa], ``fj_cohesion_pa``
c [Pa], then per element ``e = 1..N_r``: ``fj_shear_force_n_<e>`` F_s [N],
``fj_normal_force_n_<e>`` F_n [N, tension +], ``fj_moment_nm_<e>`` M_b [N m].
int8: ``fj_kind`` (0 linear contact, 1 flat-joint interface, 2 deactivated interface, linear),
then ``fj_state_<e>`` (0 unbonded, 1 broken in tension, 2 broken in shear, 3 bonded).
"""
from __future__ import annotations

import math
from typing import NamedTuple, Optional

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field, model_validator

from rocklab.contact.law import (BREAK_SHEAR, BREAK_TENSION, ContactMaterial, MaterialParams,
                                 log_break)
from rocklab.contact.linear import disk_disk_normal_stiffness, linear_force

# ---- state layout --------------------------------------------------------------------------
#: float columns before the per-element block
F_LINEAR_SHEAR = 0
F_REFERENCE_GAP = 1
F_RADIUS = 2
F_GAP = 3
F_ROTATION = 4
F_SHEAR = 5
F_TENSILE = 6
F_COHESION = 7
F_ELEMENTS = 8  # element e (0-based): shear at F_ELEMENTS + 3e, normal + 1, moment + 2
#: int8 columns
S_KIND = 0
S_ELEMENTS = 1  # element e (0-based) state at S_ELEMENTS + e

FLOAT_HEAD = ("linear_shear_force_n", "reference_gap_m", "fj_radius_m", "fj_gap_m",
              "fj_rotation_rad", "fj_shear_m", "fj_tensile_pa", "fj_cohesion_pa")

#: fj_kind values
KIND_LINEAR = 0
KIND_FLAT_JOINT = 1
KIND_DEACTIVATED = 2
#: element states (PFC's fj_state)
ELEMENT_UNBONDED = 0
ELEMENT_BROKEN_TENSION = 1
ELEMENT_BROKEN_SHEAR = 2
ELEMENT_BONDED = 3

MAX_ELEMENTS = 8


def layout(n_elements: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Float and int8 column names for an interface of ``n_elements`` elements."""
    floats = list(FLOAT_HEAD)
    for e in range(1, n_elements + 1):
        floats += [f"fj_shear_force_n_{e}", f"fj_normal_force_n_{e}", f"fj_moment_nm_{e}"]
    states = ["fj_kind"] + [f"fj_state_{e}" for e in range(1, n_elements + 1)]
    return tuple(floats), tuple(states)


class FlatJointLaw(NamedTuple):
    """Parameters of the jitted law (floats only; SI units)."""

    emod_pa: float  # E* [Pa]: k_n = E*/(R1+R2) per unit area
    inv_kratio: float  # 1/kappa* [-]
    tan_friction_angle: float  # tan(phi) [-]
    friction: float  # mu of broken/unbonded elements [-]
    n_elements: float  # N_r (integer-valued)
    radius_multiplier: float  # lambda [-] (installation only)
    linear_emod_pa: float  # linear-group E* [Pa]
    linear_inv_kratio: float  # linear-group 1/kappa* [-]
    linear_friction: float  # linear-group mu [-]


# ---- pure scalar helpers -------------------------------------------------------------------
@njit(inline="always", cache=True)
def element_normal(ga, gb, bonded, kn, rh, t):
    """Closed-form element force and moment [S1 eqs.30-36].

    ``ga``, ``gb`` end gaps [m] (``ga`` toward ``+t``), ``kn`` [Pa/m], ``rh`` = r_bar [m],
    ``t`` thickness [m]. Returns ``(F_n, M_b)``: tension-positive normal force [N] and moment
    about the element centroid [N m], positive in the sense of ``rho F_n``.
    """
    if bonded or (ga <= 0.0 and gb <= 0.0):
        return kn * rh * t * (ga + gb), kn * rh * rh * t * (ga - gb) / 3.0
    if ga >= 0.0 and gb >= 0.0:
        return 0.0, 0.0
    # the closed fraction of the element, x = g_a/(g_a - g_b) in (0, 1), taken first: the
    # manual's g_a^2/(g_a - g_b) and g_a^2 (...)/(g_b - g_a)^2 underflow to 0/0 = NaN once the
    # gaps fall below ~1e-154 m (a pair settling to rest decays geometrically towards 0)
    if ga < 0.0:  # closed toward +t
        x = ga / (ga - gb)
        return kn * rh * t * ga * x, kn * rh * rh * t * x * x * (ga - 3.0 * gb) / 3.0
    x = gb / (gb - ga)
    return kn * rh * t * gb * x, kn * rh * rh * t * x * x * (3.0 * ga - gb) / 3.0


@njit(inline="always", cache=True)
def _deactivate(cf, c):
    """Zero the float state of an interface (its element states stay as a record)."""
    for k in range(cf.shape[1]):
        cf[c, k] = 0.0


# ---- the law-module functions of the seam (rocklab.contact.law) ----------------------------
@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of contact ``c``; returns ``(fn compression +, fs, moment on j, nev)``: ``nev``
    is ``log.nev`` plus one per element that broke (contract of :mod:`rocklab.contact.law`)."""
    ri = pair.ri
    rj = pair.rj
    t = pair.thickness_m
    dus = pair.dus
    nev = log.nev
    if cs[c, S_KIND] != KIND_FLAT_JOINT:
        kn = disk_disk_normal_stiffness(ri, rj, prm.linear_emod_pa, t)
        fn, fs, _slip = linear_force(pair.overlap + cf[c, F_REFERENCE_GAP], dus,
                                     cf[c, F_LINEAR_SHEAR], kn, kn * prm.linear_inv_kratio,
                                     prm.linear_friction)
        cf[c, F_LINEAR_SHEAR] = fs
        return fn, fs, 0.0, nev
    nr = int(prm.n_elements)
    rbar = cf[c, F_RADIUS]
    rh = rbar / nr
    area = 2.0 * rh * t
    inv_area = 1.0 / area
    kn = prm.emod_pa / (ri + rj)
    ks_area = kn * prm.inv_kratio * area
    gs0 = cf[c, F_GAP]
    th0 = cf[c, F_ROTATION]
    gs = gs0 + pair.dun
    th = th0 + pair.dtheta
    ds = cf[c, F_SHEAR] + dus
    cf[c, F_GAP] = gs
    cf[c, F_ROTATION] = th
    cf[c, F_SHEAR] = ds
    sig_c = cf[c, F_TENSILE]
    coh = cf[c, F_COHESION]
    mu = prm.friction
    tanphi = prm.tan_friction_angle
    tx = -pair.ny
    ty = pair.nx
    fn_sum = 0.0
    fs_sum = 0.0
    m_sum = 0.0
    n_bonded = 0
    for e in range(nr):
        rho = (nr - 1 - 2 * e) * rh  # = R_bar (N_r + 1 - 2 e') / N_r, e' = e + 1
        ga = gs - (rho + rh) * th
        gb = gs - (rho - rh) * th
        col = F_ELEMENTS + 3 * e
        state = cs[c, S_ELEMENTS + e]
        bonded = state == ELEMENT_BONDED
        fne, mbe = element_normal(ga, gb, bonded, kn, rh, t)
        fse = cf[c, col]
        sigma = fne * inv_area
        if bonded and sigma > sig_c:
            # step 1: tensile break; nothing carried this step
            nev = log_break(log, nev, pair, pair.px + rho * tx, pair.py + rho * ty,
                            BREAK_TENSION, fne, fse, mbe)
            cs[c, S_ELEMENTS + e] = ELEMENT_BROKEN_TENSION
            fne = 0.0
            fse = 0.0
            mbe = element_normal(ga, gb, False, kn, rh, t)[1]
        elif not bonded and sigma >= 0.0:
            fse = 0.0  # open unbonded element: shear memory lost
        else:
            # step 2: shear trial with the alpha rule
            alpha = 1.0
            if not bonded:
                g0 = gs0 - rho * th0
                g1 = gs - rho * th
                if g0 > 0.0 and g1 < 0.0:
                    alpha = g1 / (g1 - g0)
            trial = fse - ks_area * alpha * dus
            tau = math.fabs(trial) * inv_area
            if bonded:
                if tau <= coh - sigma * tanphi:
                    fse = trial
                    n_bonded += 1
                else:
                    nev = log_break(log, nev, pair, pair.px + rho * tx, pair.py + rho * ty,
                                    BREAK_SHEAR, fne, trial, mbe)
                    cs[c, S_ELEMENTS + e] = ELEMENT_BROKEN_SHEAR
                    fse = 0.0
                    fne, mbe = element_normal(ga, gb, False, kn, rh, t)
            else:
                cap = -mu * sigma * area
                if math.fabs(trial) <= cap:
                    fse = trial
                else:
                    fse = math.copysign(cap, trial)
        cf[c, col] = fse
        cf[c, col + 1] = fne
        cf[c, col + 2] = mbe
        fn_sum += fne
        fs_sum += fse
        m_sum += rho * fne + mbe
    if n_bonded == 0 and gs * gs + ds * ds > 4.0 * rbar * rbar:
        _deactivate(cf, c)
        cs[c, S_KIND] = KIND_DEACTIVATED
    return -fn_sum, fs_sum, m_sum, nev


@njit(inline="always", cache=True)
def persistent(cf, cs, c):
    """An active flat-joint interface is kept and computed although the disks are apart."""
    return cs[c, S_KIND] == KIND_FLAT_JOINT


@njit(inline="always", cache=True)
def release(cf, cs, c):
    """Clear the linear history of a non-persistent contact whose disks are apart."""
    if cs[c, S_KIND] == KIND_FLAT_JOINT:  # not reached (interfaces are persistent); be safe
        _deactivate(cf, c)
        cs[c, S_KIND] = KIND_DEACTIVATED
    cf[c, F_LINEAR_SHEAR] = 0.0


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm, t):
    """Timestep stiffness ``(k_translation [N/m], k_rotation_i, k_rotation_j [N m/rad])``."""
    if cs[c, S_KIND] == KIND_FLAT_JOINT:
        rbar = cf[c, F_RADIUS]
        kn = prm.emod_pa / (ri + rj)
        ks = kn * prm.inv_kratio
        area = 2.0 * rbar * t
        kni = kn * (2.0 / 3.0) * t * rbar * rbar * rbar
        return (kn + ks) * area, ks * area * ri * ri + kni, ks * area * rj * rj + kni
    kn = disk_disk_normal_stiffness(ri, rj, prm.linear_emod_pa, t)
    ks = kn * prm.linear_inv_kratio
    return kn + ks, ks * ri * ri, ks * rj * rj


# ---- the plugin ----------------------------------------------------------------------------
_NUM = {"allow_inf_nan": False}


def _unbonded_fraction(symbol: str, how: str):
    """The Field of a fraction ``symbol`` of interfaces installed unbonded ``how``: 0 by
    default, in [0, 1)."""
    return Field(0.0, ge=0.0, lt=1.0, **_NUM, description=f"fraction {symbol} of interfaces "
                 f"installed unbonded {how}, 0 <= {symbol} < 1 [-]")


class FlatJointParams(MaterialParams):
    """Micro-parameters of a flat-jointed material, in the paper's units.

    Each field's physical range is its Field constraints (an open end, e.g. ``phi < 90``, is
    noted in the field's description); the calibration searches inside them
    (:func:`rocklab.analysis.calibration.parameter_bounds`).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    emod_gpa: float = Field(ge=0.01, le=1000.0, **_NUM,
                            description="flat-joint effective modulus E* [GPa]; "
                                        "k_n = E*/(R1+R2) [Pa/m]")
    kratio: float = Field(ge=1.0, le=10.0, **_NUM,
                          description="flat-joint stiffness ratio kappa* = k_n/k_s [-]")
    fj_tensile_mpa: float = Field(ge=0.0, le=1000.0, **_NUM,
                                  description="element tensile strength sigma_c (mean) [MPa]")
    fj_cohesion_mpa: float = Field(ge=0.0, le=5000.0, **_NUM,
                                   description="element cohesion c (mean) [MPa]")
    fj_friction_angle_deg: float = Field(0.0, ge=0.0, lt=90.0, **_NUM,
                                         description="element friction angle phi [deg], "
                                                     "0 <= phi < 90 (open at 90)")
    friction: float = Field(ge=0.0, le=5.0, **_NUM,
                            description="friction coefficient mu of unbonded/broken elements "
                                        "(and of linear contacts unless linear_friction) [-]")
    fj_radius_multiplier: float = Field(1.0, gt=0.0, le=1.0, **_NUM,
                                        description="radius multiplier lambda, "
                                                    "R_bar = lambda min(R1,R2), 0 < lambda <= 1 "
                                                    "(open at 0) [-]")
    fj_elements: int = Field(2, ge=1, le=MAX_ELEMENTS,
                             description="number of elements N_r across the interface [-]")
    slit_fraction: float = _unbonded_fraction("phi_S", "with zero gap (slit)")
    gap_fraction: float = _unbonded_fraction("phi_G", "with gap g_0 (gapped)")
    gap_mm: float = Field(0.0, ge=0.0, le=1.0, **_NUM,
                          description="mean installation gap g_0 of gapped interfaces [mm]")
    gap_sd_mm: float = Field(0.0, ge=0.0, le=1.0, **_NUM,
                             description="standard deviation of g_0 (normal, truncated at 0) "
                                         "[mm]")
    strength_cov: float = Field(0.0, ge=0.0, lt=1.0, **_NUM,
                                description="coefficient of variation of the per-interface "
                                            "strengths sigma_c, c (normal, truncated at 0) [-]")
    linear_emod_gpa: Optional[float] = Field(None, ge=0.01, le=1000.0, **_NUM,
                                             description="E* of linear (non-flat-joint) "
                                                         "contacts [GPa]; default emod_gpa")
    linear_kratio: Optional[float] = Field(None, ge=1.0, le=10.0, **_NUM,
                                           description="kappa* of linear contacts [-]; "
                                                       "default kratio")
    linear_friction: Optional[float] = Field(None, ge=0.0, le=5.0, **_NUM,
                                             description="friction of linear contacts [-]; "
                                                         "default friction")

    @model_validator(mode="after")
    def _fractions(self):
        if self.slit_fraction + self.gap_fraction > 1.0:
            raise ValueError("slit_fraction + gap_fraction must not exceed 1 (the rest is bonded)")
        if self.gap_fraction > 0 and self.gap_mm <= 0:
            raise ValueError("gap_fraction > 0 needs gap_mm > 0 (a zero-gap unbonded interface "
                             "is a slit: use slit_fraction)")
        return self

    def law(self) -> FlatJointLaw:
        e = self.emod_gpa * 1e9
        k = self.kratio
        return FlatJointLaw(
            emod_pa=e, inv_kratio=1.0 / k,
            tan_friction_angle=math.tan(math.radians(self.fj_friction_angle_deg)),
            friction=self.friction, n_elements=float(self.fj_elements),
            radius_multiplier=self.fj_radius_multiplier,
            linear_emod_pa=(self.linear_emod_gpa if self.linear_emod_gpa is not None
                            else self.emod_gpa) * 1e9,
            linear_inv_kratio=1.0 / (self.linear_kratio if self.linear_kratio is not None else k),
            linear_friction=(self.linear_friction if self.linear_friction is not None
                             else self.friction))


class FlatJointModel:
    """Contact-model plugin object for ``flat_joint`` (PFC ``flatjoint``, 2D)."""

    name = "flat_joint"
    Params = FlatJointParams
    bonded = True
    description = ("PFC flatjoint: a 2R_bar interface of N_r elements, each bonded (linear in "
                   "tension and compression, tensile / Mohr-Coulomb failure) or unbonded "
                   "(compression and Coulomb friction only); broken interfaces keep resisting "
                   "rotation. Contacts formed later are PFC linear contacts.")
    #: values for the conformance kit (SMOKE_MATERIAL supplies emod_gpa, kratio, friction)
    conformance_params = {"emod_gpa": 17.5, "kratio": 2.1, "friction": 0.5,
                          "fj_tensile_mpa": 20.0, "fj_cohesion_mpa": 60.0,
                          "fj_friction_angle_deg": 30.0, "fj_radius_multiplier": 1.0,
                          "fj_elements": 2}

    # -- material ---------------------------------------------------------------------------
    def material(self, params: FlatJointParams) -> ContactMaterial:
        """The engine's view of ``params``.

        ``floor_stiffness_n_m`` is ``2 E (1 + 1/kappa)`` for thickness ``t = 1`` (the engine
        multiplies by ``t``), with the stiffer of the flat-joint and the linear group.
        """
        law = params.law()
        floats, states = layout(params.fj_elements)
        floor = 2.0 * max(law.emod_pa * (1.0 + law.inv_kratio),
                          law.linear_emod_pa * (1.0 + law.linear_inv_kratio))
        return ContactMaterial(model=self.name, law_module="rocklab.contact.flat_joint", law=law,
                               float_fields=floats, state_fields=states,
                               wall_emod_pa=law.emod_pa, floor_stiffness_n_m=floor, bonded=True,
                               params=params, plugin=self)

    # -- genesis ----------------------------------------------------------------------------
    def install(self, model, pairs, rng: np.random.Generator, packing_emod_pa: float) -> int:
        """Make the contacts of ``pairs`` flat-joint interfaces; returns how many.

        ``pairs`` is int64 ``(B, 2)`` with ``i < j``; each must be a live contact (rows sorted by
        key ``i N + j``). Per interface (§6 genesis recipe, [S1, S6, S8]): the type is drawn
        with ``rng`` (gapped with probability ``gap_fraction``, slit with ``slit_fraction``,
        else bonded); ``R_bar = lambda min(R_i, R_j)``; ``g_s = g_0`` (0, or for a gapped one
        ``N(gap_mm, gap_sd_mm)`` truncated at 0); elements bonded (3) for a bonded interface,
        else unbonded (0); strengths ``sigma_c``, ``c`` the means times ``max(N(1, cov), 0)``
        when ``strength_cov > 0``; forces zero (the interface starts stress-free: faces
        touching even when the disks are a little apart).

        Touching contacts left linear get the reference gap that keeps their genesis force
        (packed with ``packing_emod_pa``) under the linear group's modulus:
        ``g_r = -(1 - E_pack / E_lin) overlap`` (as ``genesis.specimen.build_model``).
        """
        mat = model.material
        p: FlatJointParams = mat.params
        law = mat.law
        model.prepare()  # the contact list must exist before its rows are bonded
        c = model.contacts
        cnt = int(c.count)
        n = len(model.particles.radius)
        cf, cs = c.cf, c.cs
        ii = np.asarray(c.i[:cnt], dtype=np.int64)
        jj = np.asarray(c.j[:cnt], dtype=np.int64)
        keys = ii * n + jj
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        idx = np.zeros(0, dtype=np.int64)
        if len(pairs):
            want = pairs[:, 0] * n + pairs[:, 1]
            idx = np.searchsorted(keys, want)
            ok = idx < cnt
            ok[ok] = keys[idx[ok]] == want[ok]
            if not ok.all():
                raise ValueError(f"{int((~ok).sum())} of {len(pairs)} flat-joint pairs are not "
                                 f"live contacts (pairs must be (i, j), i < j, in contact range)")
        b = len(idx)
        nr = p.fj_elements
        if b:
            u = rng.random(b)
            gapped = u < p.gap_fraction
            slit = ~gapped & (u < p.gap_fraction + p.slit_fraction)
            bonded = ~gapped & ~slit
            g0 = np.zeros(b)
            if gapped.any():
                g0[gapped] = np.maximum(
                    rng.normal(p.gap_mm, p.gap_sd_mm, int(gapped.sum())), 0.0) * 1e-3
            ten = np.full(b, p.fj_tensile_mpa * 1e6)
            coh = np.full(b, p.fj_cohesion_mpa * 1e6)
            if p.strength_cov > 0:
                ten *= np.maximum(rng.normal(1.0, p.strength_cov, b), 0.0)
                coh *= np.maximum(rng.normal(1.0, p.strength_cov, b), 0.0)
            r = model.particles.radius
            cf[idx, :] = 0.0
            cs[idx, :] = 0
            cf[idx, F_RADIUS] = law.radius_multiplier * np.minimum(r[pairs[:, 0]], r[pairs[:, 1]])
            cf[idx, F_GAP] = g0
            cf[idx, F_TENSILE] = ten
            cf[idx, F_COHESION] = coh
            cs[idx, S_KIND] = KIND_FLAT_JOINT
            cs[idx[bonded], S_ELEMENTS:S_ELEMENTS + nr] = ELEMENT_BONDED
        if packing_emod_pa and packing_emod_pa > 0 and cnt:
            overlap = _overlaps(model, ii, jj)
            rest = np.ones(cnt, dtype=bool)
            rest[idx] = False
            rest &= (overlap > 0) & (cs[:cnt, S_KIND] != KIND_FLAT_JOINT)
            cf[:cnt, F_REFERENCE_GAP][rest] = -(1.0 - packing_emod_pa / law.linear_emod_pa) \
                * overlap[rest]
        # the interfaces add stiffness and breakable elements: timestep and crack-log buffers
        model.bonds_changed()
        return int(b)

    # -- observables ------------------------------------------------------------------------
    @staticmethod
    def _n_elements(cs) -> int:
        return cs.shape[1] - S_ELEMENTS

    def bond_summary(self, cf, cs):
        """Per row: ``(state int8, normal_force_n)``.

        ``state`` is 3 if any element is bonded, else the majority break mode of its broken
        elements (1 tension, 2 shear; a tie counts as tension), else 0. ``normal_force_n`` is
        the interface's bond normal force, the sum of the element ``F_n``, **tension-positive**
        [N] (0 for linear rows).
        """
        nr = self._n_elements(cs)
        st = cs[:, S_ELEMENTS:S_ELEMENTS + nr]
        fj = cs[:, S_KIND] == KIND_FLAT_JOINT
        any_bonded = fj & (st == ELEMENT_BONDED).any(axis=1)
        nt = (st == ELEMENT_BROKEN_TENSION).sum(axis=1)
        nsh = (st == ELEMENT_BROKEN_SHEAR).sum(axis=1)
        state = np.where(any_bonded, ELEMENT_BONDED,
                         np.where(nt + nsh > 0, np.where(nt >= nsh, 1, 2), 0)).astype(np.int8)
        fn = cf[:, F_ELEMENTS + 1:F_ELEMENTS + 3 * nr:3].sum(axis=1)
        return state, np.where(fj, fn, 0.0)

    def intact(self, cf, cs) -> np.ndarray:
        """Per row: whether the interface has a bonded element (bool)."""
        nr = self._n_elements(cs)
        return (cs[:, S_KIND] == KIND_FLAT_JOINT) & (
            cs[:, S_ELEMENTS:S_ELEMENTS + nr] == ELEMENT_BONDED).any(axis=1)

    def normal_forces(self, model) -> np.ndarray:
        """Compression-positive normal force per live contact [N]: ``-sum F_n`` of an interface,
        ``k_n max(overlap + g_r, 0)`` of a linear contact (from the current geometry)."""
        c = model.contacts
        cnt = int(c.count)
        law = model.material.law
        cf, cs = c.cf[:cnt], c.cs[:cnt]
        ii, jj = c.i[:cnt], c.j[:cnt]
        r = model.particles.radius
        _, fn_bond = self.bond_summary(cf, cs)
        kn = (2.0 * model.thickness_m * law.linear_emod_pa * np.minimum(r[ii], r[jj])
              / (r[ii] + r[jj]))
        lin = kn * np.maximum(_overlaps(model, ii, jj) + cf[:, F_REFERENCE_GAP], 0.0)
        return np.where(cs[:, S_KIND] == KIND_FLAT_JOINT, -fn_bond, lin)

    def strain_energy_j(self, model) -> float:
        """Strain energy of the ball-ball contacts [J]: the elements' ``E_k`` [S1 eqs.25-28] of
        the interfaces plus ``(F_n^2/k_n + F_s^2/k_s)/2`` of the linear contacts."""
        c = model.contacts
        cnt = int(c.count)
        law = model.material.law
        t = model.thickness_m
        cf, cs = c.cf[:cnt], c.cs[:cnt]
        ii, jj = c.i[:cnt], c.j[:cnt]
        r = model.particles.radius
        nr = self._n_elements(cs)
        fj = cs[:, S_KIND] == KIND_FLAT_JOINT
        energy = 0.0
        if fj.any():
            rs = (r[ii] + r[jj])[fj]
            kn = law.emod_pa / rs
            ks = kn * law.inv_kratio
            rh = cf[fj, F_RADIUS] / nr
            area = 2.0 * rh * t
            inert = (2.0 / 3.0) * t * rh ** 3
            blk = cf[fj, F_ELEMENTS:F_ELEMENTS + 3 * nr]
            fs, fn, mb = blk[:, 0::3], blk[:, 1::3], blk[:, 2::3]
            energy += 0.5 * float(np.sum(fn ** 2 / (kn * area)[:, None]
                                         + fs ** 2 / (ks * area)[:, None]
                                         + mb ** 2 / (kn * inert)[:, None]))
        lin = ~fj
        if lin.any():
            ri, rj = r[ii][lin], r[jj][lin]
            kn = 2.0 * t * law.linear_emod_pa * np.minimum(ri, rj) / (ri + rj)
            ks = kn * law.linear_inv_kratio
            ov = np.maximum(_overlaps(model, ii, jj)[lin] + cf[lin, F_REFERENCE_GAP], 0.0)
            energy += 0.5 * float(np.sum(kn * ov ** 2 + cf[lin, F_LINEAR_SHEAR] ** 2 / ks))
        return energy

    def max_breaks(self, cf, cs) -> int:
        """Number of bonded elements (each can break once): the crack-log capacity needed."""
        nr = self._n_elements(cs)
        fj = cs[:, S_KIND] == KIND_FLAT_JOINT
        return int(np.count_nonzero(cs[fj, S_ELEMENTS:S_ELEMENTS + nr] == ELEMENT_BONDED))


def _overlaps(model, ii, jj) -> np.ndarray:
    """``R_i + R_j - d`` of the given pairs from the current positions [m]."""
    p = model.particles
    d = np.hypot(p.x[jj] - p.x[ii], p.y[jj] - p.y[ii])
    return p.radius[ii] + p.radius[jj] - d


MODEL = FlatJointModel()
