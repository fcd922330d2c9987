"""PFC's Hertz contact model for unbonded 2D disks, as a rocklab contact law.

This module is the law half of the ``hertz`` plugin (the contract of
:mod:`rocklab.contact.law`): pure ``@njit`` functions of one pair's kinematics and state row,
which rocklab's generated contact loop inlines. The Python-side plugin object is in
:mod:`rocklab_hertz.plugin`. Keep every jitted function the loop calls in this one file: the
engine keys its compiled-kernel cache on this file's source (``rocklab.engine.kernel.for_law``
hashes the law module and ``rocklab.contact``), so a helper imported from another module of this
package could change without the cached kernel noticing.

Formulation (Itasca, PFC 6.0/7.0 manual, "Hertz Model", contact model ``hertz``,
https://docs.itascacg.com/pfc600/common/contactmodel/hertz/doc/manual/cmhertz.html; after
Mindlin & Deresiewicz 1953 as simplified by Cundall 1988)
------------------------------------------------------------------------------------------
For a pair of radii ``R1, R2`` with overlap ``u = R1 + R2 - d > 0`` (PFC's ``-g_s``, reference
gap 0), shear modulus ``G`` and Poisson's ratio ``nu`` of the grains:

* effective radius ``R~ = 2 R1 R2 / (R1 + R2)``;
* normal force (compression positive, never tensile) ``F_n = h_n u^{3/2}`` with
  ``h_n = 2 G sqrt(2 R~) / (3 (1 - nu))`` (this is the classical ``(4/3) E* sqrt(R_eff)
  u^{3/2}`` with ``E* = G/(1 - nu)`` for identical grains and ``R_eff = R1 R2/(R1 + R2)``);
* shear stiffness (the initial Mindlin stiffness at the current normal force, PFC's
  simplification: no continuous non-linearity in shear)
  ``k_s = (2 (3 G^2 (1 - nu) R~)^{1/3} / (2 - nu)) F_n^{1/3}``, which equals
  ``2 G sqrt(2 R~ u) / (2 - nu)`` and is computed in that form (no cube root);
* shear force updated incrementally, ``F_s <- F_s - k_s d(delta_s)``, then capped by Coulomb
  friction ``|F_s| <= mu F_n``; no contact moment (``M_c = 0``); the history is cleared when the
  disks separate;
* PFC's optional normal and shear dashpots (``dp_nratio``, ``dp_sratio``) are off: rocklab's
  ``interact`` receives no particle masses, which PFC's critical damping ``2 beta sqrt(m_c k)``
  needs (energy is dissipated by the engine's local damping instead).

2D adaptation
-------------
PFC2D applies these sphere formulas unchanged to its disks, which have unit thickness. rocklab's
disks have a thickness ``t`` and every rocklab force is *per that thickness* (masses are
``rho pi R^2 t``, the linear law's ``k_n = 2 t E min(R)/(R1 + R2)``, walls ``2 t E_w``). This law
keeps PFC2D's forces at PFC2D's thickness and scales them with ``t`` like every other rocklab
force::

    F_n = (t / t_0) h_n u^{3/2},   k_s = (t / t_0) 2 G sqrt(2 R~ u) / (2 - nu),   t_0 = 1 m

So at ``t = 1 m`` (rocklab's default, PFC2D's convention) the law *is* PFC2D's Hertz model, a
PFC2D calibration carries over as it stands, and for any ``t`` a model's motion (force over
mass) and critical timestep do not depend on ``t``. Why not the alternatives: a true 2D line
contact (two parallel cylinders) has ``u`` implicit in ``F`` with a logarithm (no closed form
``F(u)``, and not what PFC or a PFC calibration means by ``hertz``); a "row of spheres" rule
``F = (t / 2R~) h_n u^{3/2}`` would make an assembly's stiffness independent of the grain size
(as the linear law's is) but is not PFC's. The price of PFC's rule, stated for users: the sphere
formula's contact stiffness grows with ``sqrt(R~)`` and is per ``t_0 = 1 m`` of disk, so 2D
Hertz assemblies of millimetre grains are soft: 1 mm glass disks (G = 29 GPa, nu = 0.25) overlap
by ~1e-3 R under ten layers of their own weight, but by ~0.14 R at a contact stress
``F/(2 R t)`` of 1 MPa. Use it for granular packings and flows, not for rock stiffness.

Per-contact state (float columns)
---------------------------------
``shear_force`` [N], the history; ``overlap_m`` [m], the overlap of the last step, kept only so
that :func:`stiffness` (which receives no geometry) can give the timestep the tangent stiffness
at the current overlap. A row of zeros is a fresh contact, as the contract asks.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

#: per-contact floats: shear force [N] (history), overlap of the last step [m] (for the timestep)
FLOAT_FIELDS = ("shear_force", "overlap_m")
STATE_FIELDS: tuple[str, ...] = ()
F_FS = 0
F_U = 1

#: PFC2D's disk thickness: forces are PFC2D's at t = T0_M and proportional to t (2D adaptation)
T0_M = 1.0

#: the overlap, as a fraction of R~, at which the timestep takes the stiffness of a contact that
#: does not touch yet or touches less (see :func:`stiffness`)
TIMESTEP_OVERLAP_RATIO = 1e-2


class HertzLaw(NamedTuple):
    """The law's parameters, SI floats (what the jitted functions receive as ``prm``).

    ``hn_coef = 2 G sqrt(2) / (3 (1 - nu)) / t_0`` so that ``F_n = t hn_coef sqrt(R~) u^{3/2}``;
    ``ks_coef = 2 G sqrt(2) / (2 - nu) / t_0`` so that ``k_s = t ks_coef sqrt(R~ u)``.
    """

    shear_modulus_pa: float
    poisson: float
    friction: float
    hn_coef: float
    ks_coef: float
    timestep_overlap_ratio: float


def law_params(shear_modulus_pa: float, poisson: float, friction: float,
               timestep_overlap_ratio: float = TIMESTEP_OVERLAP_RATIO) -> HertzLaw:
    """The :class:`HertzLaw` of a grain material (SI), with its derived coefficients."""
    g = float(shear_modulus_pa)
    nu = float(poisson)
    return HertzLaw(g, nu, float(friction),
                    2.0 * g * math.sqrt(2.0) / (3.0 * (1.0 - nu)) / T0_M,
                    2.0 * g * math.sqrt(2.0) / (2.0 - nu) / T0_M,
                    float(timestep_overlap_ratio))


@njit(inline="always", cache=True)
def effective_radius(ri, rj):
    """PFC's ``R~ = 2 R1 R2 / (R1 + R2)`` [m]."""
    return 2.0 * ri * rj / (ri + rj)


# ---------------------------------------------------------------------------------------------
# the law (rocklab.contact.law contract)
# ---------------------------------------------------------------------------------------------
@njit(inline="always", cache=True)
def persistent(cf, cs, c):
    """Unbonded grains: a contact lives only while its disks touch."""
    return False


@njit(inline="always", cache=True)
def release(cf, cs, c):
    """The disks are apart: forget the shear force and the overlap."""
    cf[c, F_FS] = 0.0
    cf[c, F_U] = 0.0


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm, t):
    """The contact's share of the timestep stiffness sums: ``(k_n + k_s, k_s R_i^2, k_s R_j^2)``.

    ``k_n`` is the tangent normal stiffness ``dF_n/du = 1.5 (t/t_0) h_n u^{1/2}`` and ``k_s`` the
    shear stiffness, both at ``u = max(u_last, 0.01 R~)``: ``u_last`` is the overlap of the last
    step (state column ``overlap_m``), and the floor ``0.01 R~`` stands for contacts that do not
    touch yet (candidates) or only graze. The floor is conservative on purpose: the stiffness
    grows as ``u^{1/2}`` between rebuilds, and a collision that starts at a candidate's
    estimate stays stable up to an overlap of at least ten times the floor (PFC's
    ``sqrt(m/k)`` estimate with the 0.8 safety factor is >= 1.8x below the leap-frog limit
    ``2/omega`` of a pair, i.e. >= 3x in stiffness, >= 10x in overlap), while costing
    only ``(0.01/u)^{1/4}`` in
    timestep for quasi-static packings (1.8x at ``u = 1e-3 R~``). The engine re-estimates at
    every neighbour rebuild.
    """
    rt = effective_radius(ri, rj)
    u = cf[c, F_U]
    ufloor = prm.timestep_overlap_ratio * rt
    u = u if u > ufloor else ufloor
    kn = 1.5 * t * prm.hn_coef * math.sqrt(rt * u)
    ks = t * prm.ks_coef * math.sqrt(rt * u)
    return kn + ks, ks * ri * ri, ks * rj * rj


@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of the Hertz contact; returns ``(F_n, F_s, 0, log.nev)`` on ``j`` (no moment, no
    breaks; contract of :mod:`rocklab.contact.law`: ``pair`` is the engine's
    :class:`rocklab.contact.law.Pair`, ``log`` its :class:`~rocklab.contact.law.EventLog`).

    ``F_n = t hn_coef sqrt(R~) u^{3/2}``, ``k_s = t ks_coef sqrt(R~ u)`` (:class:`HertzLaw`),
    ``F_s <- clip(F_s - k_s dus, -mu F_n, mu F_n)``; the overlap is kept for :func:`stiffness`.
    """
    t = pair.thickness_m
    rt = effective_radius(pair.ri, pair.rj)
    u = pair.overlap if pair.overlap > 0.0 else 0.0
    srt = math.sqrt(rt)
    su = math.sqrt(u)
    fn = t * prm.hn_coef * srt * u * su
    ks = t * prm.ks_coef * srt * su
    fs = cf[c, F_FS] - ks * pair.dus
    cap = prm.friction * fn
    fs = min(max(fs, -cap), cap)
    cf[c, F_FS] = fs
    cf[c, F_U] = u
    return fn, fs, 0.0, log.nev
