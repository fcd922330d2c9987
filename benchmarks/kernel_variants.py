"""Experimental variants of ``rocklab.engine.kernel.advance``, used only to *measure* proposed
changes: the engine's files are never modified.

A variant is made from the *current* source of ``kernel.advance`` (``inspect.getsource``),
compiled by ``exec`` in a copy of the kernel module's namespace, with either a hot-loop helper
swapped for an alternative of the same signature or a small textual patch applied. A patch
whose anchor text is no longer in the kernel makes :func:`make_advance` raise
:class:`PatchFailed` (the kernel changed: the variant must be re-derived), so a variant never
silently measures something else.

Changes (keyword arguments of :func:`make_advance`):

* ``branchless_linear``: ``linear_force`` replaced by a select/min/max form with identical
  results (``fn = kn*u if u > 0 else 0``; ``fs`` clamped to ``[-mu fn, mu fn]``, which is
  ``0`` out of contact) instead of an early ``return`` when not touching. In a bonded specimen
  about half the bonds are in tension at any time, so that branch is unpredictable.
* ``branchless_damp``: local damping in the integration loop written as one conditional
  expression ``f = (f - fd) if v > 0 else ((f + fd) if v < 0 else f)`` (compiled to selects)
  instead of ``if v > 0: f -= fd / elif v < 0: f += fd`` on the (random) velocity sign, 3 per
  particle per step. Bitwise identical results.
* ``bond_recip`` (adopted in the engine by 47e978b; then raises PatchFailed): ``bond_failure`` with one division ``q = 1/(R_bar A_bar)`` instead of three
  (``N/A``, ``M R/I``, ``|F|/A``; ``1/A = q R_bar``, ``R_bar/I = 3 q``). Equal to round-off.
* ``inv_mass``: ``dt / mass`` and ``dt / inertia`` kept in two arrays, recomputed only when dt
  changes (at rebuilds), so the integration has no division (3, or since 47e978b 2, fewer per
  particle per step). Equal to round-off.
* ``precomp_recips``: the per-contact constants ``1/(R_i+R_j)`` and ``1/R_bar`` kept in two
  arrays recomputed after each neighbour rebuild, removing 2 of the 3 divisions left per bonded
  contact per step (the ``1/d`` after the sqrt stays). In the engine this would be two more
  ``Contacts`` fields (or a scratch array owned by the kernel). Equal to round-off.
* ``fast_all``: ``fastmath=True`` (adds 'nnan', 'ninf', which may remove the NaN blow-up check:
  for measurement only).
* ``no_contacts`` / ``no_integration``: skip the contact loop / the particle integration (a
  breakdown of the step, not physics).

:func:`using` routes ``Model.advance`` through a variant by rebinding ``kernel.advance`` in
memory for the duration of a ``with`` block (``Model._call`` looks it up at call time), so the
variant gets exactly the engine's current argument list.
"""
from __future__ import annotations

import contextlib
import inspect
import math
import re
import textwrap

from numba import njit

from rocklab.engine import kernel as K


class PatchFailed(RuntimeError):
    """The kernel source no longer contains a patch's anchor."""


@njit(inline="always", cache=True)
def linear_force_branchless(overlap_m, shear_increment_m, shear_force_n, kn_n_m, ks_n_m, friction):
    fn = kn_n_m * overlap_m if overlap_m > 0.0 else 0.0
    fs = shear_force_n - ks_n_m * shear_increment_m
    cap = friction * fn
    slip = math.fabs(fs) > cap
    fs = min(max(fs, -cap), cap)
    return fn, fs, slip


@njit(inline="always", cache=True)
def bond_failure_recip(normal_force_n, shear_force_n, moment_nm, rbar_m, area_m2, inertia_m4,
                       tensile_strength_pa, cohesion_pa, tan_friction, moment_factor):
    # 2D: A = 2 R t, I = (2/3) R^3 t  =>  1/A = q R, R/I = 3 q with q = 1/(R A)
    q = 1.0 / (rbar_m * area_m2)
    inv_area = q * rbar_m
    sigma_axial = normal_force_n * inv_area
    sigma = sigma_axial + moment_factor * math.fabs(moment_nm) * 3.0 * q
    if sigma >= tensile_strength_pa:
        return 1
    if sigma_axial > tensile_strength_pa:
        sigma_axial = tensile_strength_pa
    if math.fabs(shear_force_n) * inv_area >= cohesion_pa - sigma_axial * tan_friction:
        return 2
    return 0


def _damp_patch(src: str) -> str:
    pat = re.compile(r"(?P<ind>[ \t]+)if (?P<v>\w+) > 0\.0:\n(?P=ind)    f -= fd\n"
                     r"(?P=ind)elif (?P=v) < 0\.0:\n(?P=ind)    f \+= fd\n")
    new, n = pat.subn(lambda m: f"{m['ind']}f = (f - fd) if {m['v']} > 0.0 else "
                                f"((f + fd) if {m['v']} < 0.0 else f)\n", src)
    if n != 3:
        raise PatchFailed(f"branchless_damp: expected 3 damping blocks, found {n}")
    return new


def _inv_mass_patch(src: str) -> str:
    """Replace every per-particle ``dt / mass[p]`` and ``dt / inertia[p]`` by precomputed arrays.

    Handles both forms seen in the kernel: ``f * dt / mass[p]`` inline (b0913a1) and
    ``dt_m = dt / mass[p]`` (47e978b).
    """
    anchor = "    hist_cap = wall_hist.shape[0]\n"
    a2 = "        dt = clock[T_DT]\n"
    if anchor not in src or a2 not in src:
        raise PatchFailed("inv_mass: anchors not found")
    n_div = (src.count("dt / mass[p]") + src.count("dt / inertia[p]"))
    if n_div == 0:
        raise PatchFailed("inv_mass: the integration has no dt/mass division any more")
    src = src.replace(anchor, anchor + "    _dt_old = -1.0\n    _dtm = np.empty(n)\n"
                                       "    _dti = np.empty(n)\n")
    # dt changes only at rebuilds: recompute dt/m and dt/I when it changed
    src = src.replace(a2, a2 + "        if _dt_old != dt:\n"
                              "            for _p in range(n):\n"
                              "                _dtm[_p] = dt / mass[_p]\n"
                              "                _dti[_p] = dt / inertia[_p]\n"
                              "            _dt_old = dt\n")
    src = src.replace("dt / mass[p]", "_dtm[p]").replace("dt / inertia[p]", "_dti[p]")
    return src


def _replace_once(src, old, new, what):
    if src.count(old) != 1:
        raise PatchFailed(f"{what}: anchor found {src.count(old)} times")
    return src.replace(old, new)


_cache: dict = {}


def _precomp_patch(src: str) -> str:
    """Per-contact ``1/(R_i+R_j)`` and ``1/R_bar`` computed once per rebuild, not every step."""
    a_re = "            if st != OK:\n                return st, s\n"
    a_loop = "        nc = counters[C_NCONTACTS]\n"
    a_invl = "            inv_l = 1.0 / rsum\n"
    a_invr = "                inv_rbar = 1.0 / rbar\n"
    a_top = "    hist_cap = wall_hist.shape[0]\n"
    for a in (a_re, a_loop, a_invl, a_invr, a_top):
        if src.count(a) != 1:
            raise PatchFailed(f"precomp_recips: anchor {a.strip()!r} found {src.count(a)} times")
    src = src.replace(a_top, a_top + "    _cinvl = np.empty(len(c_i))\n    _cinvr = np.empty(len(c_i))\n"
                                     "    _dirty = True\n")
    src = src.replace(a_re, a_re + "            _dirty = True\n")
    src = src.replace(a_loop, a_loop + "        if _dirty:\n"
                                       "            for _c in range(nc):\n"
                                       "                _cinvl[_c] = 1.0 / (r[c_i[_c]] + r[c_j[_c]])\n"
                                       "                _cinvr[_c] = 1.0 / c_brbar[_c] if c_brbar[_c] > 0.0 else 0.0\n"
                                       "            _dirty = False\n")
    src = src.replace(a_invl, "            inv_l = _cinvl[c]\n")
    src = src.replace(a_invr, "                inv_rbar = _cinvr[c]\n")
    return src


def make_advance(branchless_linear=False, branchless_damp=False, bond_recip=False,
                 inv_mass=False, fast_all=False, no_contacts=False, no_integration=False,
                 precomp_recips=False):
    key = (branchless_linear, branchless_damp, bond_recip, inv_mass, fast_all, no_contacts,
           no_integration, precomp_recips)
    if key in _cache:
        return _cache[key]
    src = textwrap.dedent(inspect.getsource(K.advance.py_func))
    src = src[src.index("def advance("):]  # drop the decorator
    ns = dict(vars(K))
    if branchless_linear:
        if "linear_force(" not in src:
            raise PatchFailed("branchless_linear: linear_force is not called")
        ns["linear_force"] = linear_force_branchless
    if bond_recip:
        params = list(inspect.signature(K.bond_failure.py_func).parameters)
        if "rbar_m" not in params or "bond_failure(" not in src:
            raise PatchFailed("bond_recip: the engine's bond_failure already takes reciprocals "
                              f"({params[3:5]}): change adopted in the engine")
        ns["bond_failure"] = bond_failure_recip
    if branchless_damp:
        src = _damp_patch(src)
    if inv_mass:
        src = _inv_mass_patch(src)
    if precomp_recips:
        src = _precomp_patch(src)
    if no_contacts:
        src = _replace_once(src, "        for c in range(nc):\n", "        for c in range(0):\n",
                            "no_contacts")
    if no_integration:
        src = _replace_once(src, "        maxd2 = 0.0\n        for p in range(n):\n",
                            "        maxd2 = 0.0\n        for p in range(0):\n", "no_integration")
    exec(compile(src, f"<kernel_variant {key}>", "exec"), ns)
    fn = njit(fastmath=True if fast_all else K.FASTMATH, error_model="numpy")(ns["advance"])
    _cache[key] = fn
    return fn


@contextlib.contextmanager
def using(fn):
    """Within the block, ``Model.advance`` steps with ``fn`` instead of ``kernel.advance``."""
    if fn is None:
        yield
        return
    orig = K.advance
    K.advance = fn
    try:
        yield
    finally:
        K.advance = orig


def call(model, fn, nsteps: int) -> None:
    with using(fn):
        model.advance(nsteps)
