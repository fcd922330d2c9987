"""The law-free half of the 3D time loop: cell lists, candidate pairs, pair kinematics, motion.

The 3D counterpart of :mod:`rocklab.engine.kernel` for spheres with six degrees of freedom.
:func:`rocklab.engine.kernel.for_law` composes the loop of
:mod:`rocklab.engine.kernel3d_template` with a law module that declares ``DIMENSION = 3``
(:mod:`rocklab.contact.law3d`), exactly as it composes the 2D loop with a 2D law; the status
codes, counter and clock indices are the 2D engine's (:mod:`rocklab.engine.kernel`).

Formulation
-----------
* Kinematics of a ball-ball pair ``(i, j)`` (Itasca PFC 6 manual, "Contact Resolution" and the
  linear model's "Force-Displacement Law"): ``n = (x_j - x_i)/d``, overlap
  ``u = R_i + R_j - d``, contact point ``x_c = x_i + (R_i - u/2) n``, lever arms
  ``l_i = R_i - u/2``, ``l_j = R_j - u/2``. Relative velocity of ``j`` with respect to ``i`` at
  the contact point ``v_c = (v_j + w_j x (x_c - x_j)) - (v_i + w_i x (x_c - x_i))
  = (v_j - v_i) - (l_i w_i + l_j w_j) x n``; increments ``d(delta_n) = v_c.n dt`` (opening
  positive), ``d(delta_s) = (v_c - (v_c.n) n) dt``, ``d(theta) = (w_j - w_i) dt``. In the
  plane (``w = w e_z``, ``t = e_z x n``) these are the 2D engine's increments.
* Contact frame: the engine keeps each contact's previous normal and hands the law the frame
  rotation of the step (a unit quaternion; :mod:`rocklab.contact.law3d`, history vectors).
* Forces: the law's ``interact`` returns the force ``F = F_n n + F_s`` on ``j`` and a couple
  ``M``; ``i`` gets ``-F``, ``-M``. Moments about the centres: ``M - l_j n x F_s`` on ``j``,
  ``-M - l_i n x F_s`` on ``i`` (the force acts at the contact point; ``l_i + l_j = d``, so the
  pair's torques about any point cancel).
* Walls: infinite planes through a point with an inward unit normal, frictionless, normal force
  ``k_n,w u`` with ``k_n,w = A E_w / L = pi R E_w`` (PFC 6 linear model, deformability method,
  ball-facet: ``A = pi R^2``, ``L = R``).
* Motion: spheres (isotropic inertia ``I = 2 m R^2 / 5``, so Euler's equations reduce to
  ``I dw/dt = M``, no gyroscopic term; PFC 6 manual, "Law of Motion"), the 2D engine's
  leap-frog with Cundall's local non-viscous damping on each of the six degrees of freedom,
  ``F_d = -alpha |F_k| sign(v_k)`` (P&C 2004 eq. 11; PFC 6, "Local damping"). Orientation as
  a unit quaternion, advanced by the exact rotation of the half-step spin,
  ``q <- (cos(|w| dt/2), sin(|w| dt/2) w/|w|) q`` (spin in global axes), renormalised.
* Timestep, neighbour search and the sorted merge of the contacts' state rows: as in 2D, with
  a 3D cell list; the contact's previous normal is carried with its row.
"""
from __future__ import annotations

import math
from pathlib import Path

from numba import njit

from rocklab.contact.law3d import Pair3

# the ball-ball keys and cell lists are the 2D engine's (rocklab.engine.kernel.candidate_keys3)


@njit(inline="always", cache=True)
def velocity_ok3(vx, vy, vz, wx, wy, wz, vlim2):
    """Speed within the limit and a finite spin (false for NaN, as ``<=`` and ``==`` are)."""
    return vx * vx + vy * vy + vz * vz <= vlim2 and (wx + wy + wz) == (wx + wy + wz)


@njit(inline="always", cache=True)
def pair_separation3(P, i, j):
    """``(dx, dy, dz, d^2, R_i + R_j)`` of spheres ``i, j`` [m, m, m, m^2, m]."""
    dx = P.x[j] - P.x[i]
    dy = P.y[j] - P.y[i]
    dz = P.z[j] - P.z[i]
    return dx, dy, dz, dx * dx + dy * dy + dz * dz, P.r[i] + P.r[j]


@njit(inline="always", cache=True)
def cos_sinc(h2):
    """``(cos h, sin(h)/h)`` from ``h^2``: the Taylor series to ``h^4`` while ``h^2 < 1e-6`` (the
    first term left out, ``h^6/720``, is below 1.4e-21: exact in float64), else the library
    functions. Per-step rotations are tiny, so the trigonometric functions (and a square root)
    are almost never called: they cost a third of a contact's kinematics."""
    if h2 < 1e-6:
        return 1.0 - h2 * (0.5 - h2 * (1.0 / 24.0)), 1.0 - h2 * (1.0 / 6.0 - h2 * (1.0 / 120.0))
    h = math.sqrt(h2)
    return math.cos(h), math.sin(h) / h


@njit(inline="always", cache=True)
def frame_rotation(ax, ay, az, nx, ny, nz, twist_rad):
    """The unit quaternion of a contact frame's rotation in one step: the smallest rotation
    taking the previous normal ``a`` to the current ``n`` (``q ~ (1 + a.n, a x n)``,
    normalised), then the rotation by ``twist_rad`` about ``n``. A fresh contact (``a = 0``)
    gets the twist alone (:mod:`rocklab.contact.law3d`, history vectors)."""
    w = 1.0 + ax * nx + ay * ny + az * nz
    ux = ay * nz - az * ny
    uy = az * nx - ax * nz
    uz = ax * ny - ay * nx
    # a = 0 gives (1, 0, 0, 0) already; a = -n (a half turn in one step) cannot occur
    inv = 1.0 / math.sqrt(w * w + ux * ux + uy * uy + uz * uz)
    w *= inv
    ux *= inv
    uy *= inv
    uz *= inv
    # twist about n: (c, s n) (x) (w, u) = (c w - s n.u, c u + w s n + s n x u)
    h = 0.5 * twist_rad
    c, sinc = cos_sinc(h * h)
    s = h * sinc
    sx = s * nx
    sy = s * ny
    sz = s * nz
    return (c * w - (sx * ux + sy * uy + sz * uz),
            c * ux + w * sx + (sy * uz - sz * uy),
            c * uy + w * sy + (sz * ux - sx * uz),
            c * uz + w * sz + (sx * uy - sy * ux))


@njit(inline="always", cache=True)
def pair_kinematics3(P, C, c, i, j, sep, dt):
    """The :class:`rocklab.contact.law3d.Pair3` of spheres ``i < j`` (contact row ``c``) in a
    step of ``dt`` [s], from their :func:`pair_separation3` ``sep``; the frame rotation uses the
    contact's previous normal ``C.nrm[c]`` (the caller stores the new one). The formulation is
    the module docstring's."""
    dx, dy, dz, d2, rsum = sep
    ri = P.r[i]
    rj = P.r[j]
    d = math.sqrt(d2)
    invd = 1.0 / d
    nx = dx * invd
    ny = dy * invd
    nz = dz * invd
    overlap = rsum - d
    li = ri - 0.5 * overlap
    lj = rj - 0.5 * overlap
    wxi, wyi, wzi = P.wx[i], P.wy[i], P.wz[i]
    wxj, wyj, wzj = P.wx[j], P.wy[j], P.wz[j]
    # v_c = dv - (l_i w_i + l_j w_j) x n
    ox = li * wxi + lj * wxj
    oy = li * wyi + lj * wyj
    oz = li * wzi + lj * wzj
    vcx = P.vx[j] - P.vx[i] - (oy * nz - oz * ny)
    vcy = P.vy[j] - P.vy[i] - (oz * nx - ox * nz)
    vcz = P.vz[j] - P.vz[i] - (ox * ny - oy * nx)
    vn = vcx * nx + vcy * ny + vcz * nz
    twist = 0.5 * ((wxi + wxj) * nx + (wyi + wyj) * ny + (wzi + wzj) * nz) * dt
    q0, q1, q2, q3 = frame_rotation(C.nrm[c, 0], C.nrm[c, 1], C.nrm[c, 2], nx, ny, nz, twist)
    return Pair3(i, j, ri, rj, nx, ny, nz, overlap, li, lj, vn * dt,
                 (vcx - vn * nx) * dt, (vcy - vn * ny) * dt, (vcz - vn * nz) * dt,
                 (wxj - wxi) * dt, (wyj - wyi) * dt, (wzj - wzi) * dt,
                 P.x[i] + li * nx, P.y[i] + li * ny, P.z[i] + li * nz, q0, q1, q2, q3)


@njit(inline="always", cache=True)
def damped(f, v, alpha):
    """Force ``f`` with Cundall's local damping ``-alpha |f| sign(v)`` added (P&C 2004 eq. 11);
    a select, not a branch."""
    fd = alpha * math.fabs(f)
    return (f - fd) if v > 0.0 else ((f + fd) if v < 0.0 else f)


@njit(inline="always", cache=True)
def spin_quaternion(q, wx, wy, wz, dt):
    """Orientation ``q = (q0, q1, q2, q3)`` turned by the spin ``w`` [rad/s] (global axes) for
    ``dt`` [s]: ``(cos h, sin h w/|w|) q`` with ``h = |w| dt / 2``, renormalised."""
    # sin(h)/|w| = (dt/2) sin(h)/h: no division by |w|, and w = 0 needs no case of its own
    c, sinc = cos_sinc(0.25 * dt * dt * (wx * wx + wy * wy + wz * wz))
    s = 0.5 * dt * sinc
    ax = s * wx
    ay = s * wy
    az = s * wz
    q0, q1, q2, q3 = q
    r0 = c * q0 - (ax * q1 + ay * q2 + az * q3)
    r1 = c * q1 + q0 * ax + (ay * q3 - az * q2)
    r2 = c * q2 + q0 * ay + (az * q1 - ax * q3)
    r3 = c * q3 + q0 * az + (ax * q2 - ay * q1)
    inv = 1.0 / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    return r0 * inv, r1 * inv, r2 * inv, r3 * inv


#: the 3D loop's template (composed per law by :func:`rocklab.engine.kernel.for_law`)
TEMPLATE3D = Path(__file__).with_name("kernel3d_template.py")
