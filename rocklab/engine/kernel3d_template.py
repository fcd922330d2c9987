"""The law-bound half of the 3D time loop: neighbour rebuild, timestep, contact forces, planar
walls, integration of six degrees of freedom (see :mod:`rocklab.engine.kernel3d` for the
formulation).

This file is a template, like :mod:`rocklab.engine.kernel_template` (which it leaves
untouched): :func:`rocklab.engine.kernel.for_law` writes one copy per 3D law module (one that
declares ``DIMENSION = 3``), with ``__LAW_MODULE__`` replaced by the law's module name, into the
kernel cache and imports it, so numba inlines the law's pure functions into these loops. Never
import this file directly. The loop is serial (the 2D engine's threaded force phase has no 3D
counterpart yet).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rocklab.engine.kernel import (
    BLOWUP_NAN,
    BLOWUP_VELOCITY,
    C_BAD_PARTICLE,
    C_NCONTACTS,
    C_NEED_REBUILD,
    C_NEVENTS,
    C_NREBUILDS,
    C_NWALLCONTACTS,
    C_REQUIRED_CAPACITY,
    C_REQUIRED_WALL_CAPACITY,
    C_STEP,
    FASTMATH_3D,
    NEED_GROW,
    OK,
    T_DT,
    T_DT_CRIT,
    T_TIME,
    candidate_keys3,
    merge_contacts,
)
from rocklab.engine.kernel3d import (
    damped,
    pair_kinematics3,
    pair_separation3,
    spin_quaternion,
    velocity_ok3,
)
from rocklab.contact.law import EventLog
from __LAW_MODULE__ import interact as law_interact
from __LAW_MODULE__ import persistent as law_persistent
from __LAW_MODULE__ import release as law_release
from __LAW_MODULE__ import stiffness as law_stiffness


@njit(cache=True)
def wall_candidates(P, W, WC, skin):
    """The sphere-plane candidates (centre within ``R + skin`` of an active plane, on its side
    or less than ``R`` behind it) into ``WC``; returns their count (beyond ``WC``'s capacity
    only the count is meaningful)."""
    wcap = len(WC.p)
    nwc = 0
    for w in range(len(W.px)):
        if W.active[w] == 0:
            continue
        for p in range(len(P.x)):
            sd = ((P.x[p] - W.px[w]) * W.nx[w] + (P.y[p] - W.py[w]) * W.ny[w]
                  + (P.z[p] - W.pz[w]) * W.nz[w])
            if sd < P.r[p] + skin and sd > -P.r[p]:
                if nwc < wcap:
                    WC.p[nwc] = p
                    WC.w[nwc] = w
                nwc += 1
    return nwc


@njit(cache=True)
def rebuild(P, W, C, WC, REF, counters, clock, eprm, lprm):
    """Rebuild the candidate lists, carry the contacts' rows over, re-estimate dt (the 2D
    loop's :func:`rebuild`, in 3D: persistent rows are kept, the rows of pairs that stay
    candidates are carried over with their previous normals, new candidates start from zeros).
    """
    n = len(P.x)
    c_i = C.i
    c_j = C.j
    cf = C.cf
    cs = C.cs
    capacity = len(c_i)
    keys, nnew = candidate_keys3(P.x, P.y, P.z, P.r, eprm.skin_m, capacity)
    nold = counters[C_NCONTACTS]
    persistent = np.zeros(max(nold, 1), dtype=np.bool_)
    nkeep_old = 0
    for c in range(nold):
        if law_persistent(cf, cs, c):
            persistent[c] = True
            nkeep_old += 1
    if nnew > capacity or nnew + nkeep_old > capacity:
        counters[C_REQUIRED_CAPACITY] = nnew + nkeep_old
        return NEED_GROW
    nwc = wall_candidates(P, W, WC, eprm.skin_m)
    if nwc > len(WC.p):
        counters[C_REQUIRED_WALL_CAPACITY] = nwc
        return NEED_GROW
    # the old rows and the new candidates merged in place, each row with its previous normal
    out = merge_contacts(c_i, c_j, cf, cs, C.nrm, nold, keys, nnew, n, persistent)
    counters[C_NCONTACTS] = out
    counters[C_NWALLCONTACTS] = nwc
    counters[C_NEED_REBUILD] = 0
    counters[C_NREBUILDS] += 1
    for p in range(n):
        REF.x[p] = P.x[p]
        REF.y[p] = P.y[p]
        REF.z[p] = P.z[p]
    for k in range(len(W.px)):
        REF.wx[k] = W.px[k]
        REF.wy[k] = W.py[k]
        REF.wz[k] = W.pz[k]
    dt_crit = critical_timestep(P, C, out, WC, nwc, eprm, lprm)
    clock[T_DT_CRIT] = dt_crit
    if eprm.fixed_timestep_s > 0.0:
        clock[T_DT] = eprm.fixed_timestep_s
    else:
        clock[T_DT] = eprm.timestep_safety * dt_crit
    return OK


@njit(cache=True)
def critical_timestep(P, C, nc, WC, nwc, eprm, lprm):
    """Critical timestep ``min_p min(sqrt(m/k_t), sqrt(I/k_r))`` over stiffness sums [s] (PFC
    manual, "Mechanical timestep determination"): each contact adds what its law states, each
    wall contact ``pi R E_w``; a sphere without contacts gets the floor stiffness times its
    radius (and that times ``R^2`` in rotation)."""
    r = P.r
    n = len(r)
    kt = np.zeros(n)
    kr = np.zeros(n)
    for c in range(nc):
        i = C.i[c]
        j = C.j[c]
        ktr, kri, krj = law_stiffness(C.cf, C.cs, c, r[i], r[j], lprm)
        kt[i] += ktr
        kt[j] += ktr
        kr[i] += kri
        kr[j] += krj
    for k in range(nwc):
        p = WC.p[k]
        kt[p] += math.pi * r[p] * eprm.wall_emod_pa
    dt = np.inf
    for p in range(n):
        kfloor = eprm.floor_stiffness_n_m2 * r[p]
        k1 = kt[p] if kt[p] > 0.0 else kfloor
        k2 = kr[p] if kr[p] > 0.0 else kfloor * r[p] * r[p]
        dt = min(dt, math.sqrt(P.mass[p] / k1), math.sqrt(P.inertia[p] / k2))
    return dt


# _nrt=False: no reference counting in the contact loop (see the 2D template's note)
@njit(cache=True, fastmath=FASTMATH_3D, error_model="numpy", _nrt=False)
def ball_contacts(nc, nev, step, time, dt, P, C, EV, lprm):
    """Add the ball-ball contact forces and moments of one step to ``P.f*, P.m*``; the law logs
    its breaks into ``EV``; returns the event count. The kinematics are the engine's
    (:func:`rocklab.engine.kernel3d.pair_kinematics3`), the force, its history and its failure
    the law's (``interact``), inlined here; each computed contact's normal is kept for the
    next step's frame rotation."""
    cf = C.cf
    cs = C.cs
    nrm = C.nrm
    for c in range(nc):
        i = C.i[c]
        j = C.j[c]
        sep = pair_separation3(P, i, j)
        if not law_persistent(cf, cs, c) and sep[3] >= sep[4] * sep[4]:
            law_release(cf, cs, c)
            nrm[c, 0] = 0.0
            nrm[c, 1] = 0.0
            nrm[c, 2] = 0.0
            continue
        pair = pair_kinematics3(P, C, c, i, j, sep, dt)
        nrm[c, 0] = pair.nx
        nrm[c, 1] = pair.ny
        nrm[c, 2] = pair.nz
        fn, fsx, fsy, fsz, mcx, mcy, mcz, nev = law_interact(cf, cs, c, pair, lprm,
                                                             EventLog(EV, nev, step, time))
        fcx = fn * pair.nx + fsx
        fcy = fn * pair.ny + fsy
        fcz = fn * pair.nz + fsz
        P.fx[j] += fcx
        P.fy[j] += fcy
        P.fz[j] += fcz
        P.fx[i] -= fcx
        P.fy[i] -= fcy
        P.fz[i] -= fcz
        # n x F_s: the lever-arm moments -l n x F_s on each sphere
        tx = pair.ny * fsz - pair.nz * fsy
        ty = pair.nz * fsx - pair.nx * fsz
        tz = pair.nx * fsy - pair.ny * fsx
        P.mx[j] += mcx - pair.lj * tx
        P.my[j] += mcy - pair.lj * ty
        P.mz[j] += mcz - pair.lj * tz
        P.mx[i] += -mcx - pair.li * tx
        P.my[i] += -mcy - pair.li * ty
        P.mz[i] += -mcz - pair.li * tz
    return nev


@njit(cache=True, fastmath=FASTMATH_3D, error_model="numpy")
def wall_forces(P, W, WC, nwc, wall_emod_pa, wall_k):
    """Frictionless sphere-plane forces ``pi R E_w u`` along the wall normal; each wall's force
    (on it), contact count and stiffness sum ``wall_k`` (for its servo) are summed."""
    for k in range(nwc):
        p = WC.p[k]
        q = WC.w[k]
        ov = P.r[p] - ((P.x[p] - W.px[q]) * W.nx[q] + (P.y[p] - W.py[q]) * W.ny[q]
                       + (P.z[p] - W.pz[q]) * W.nz[q])
        if ov <= 0.0:
            continue
        kw = math.pi * P.r[p] * wall_emod_pa
        f = kw * ov
        P.fx[p] += f * W.nx[q]
        P.fy[p] += f * W.ny[q]
        P.fz[p] += f * W.nz[q]
        W.fx[q] -= f * W.nx[q]
        W.fy[q] -= f * W.ny[q]
        W.fz[q] -= f * W.nz[q]
        W.nc[q] += 1
        wall_k[q] += kw


@njit(cache=True, fastmath=FASTMATH_3D, error_model="numpy")
def integrate(P, REF, dt, dt_mass, dt_inertia, alpha, vlim2, half_skin2):
    """Leap-frog with local damping on the six degrees of freedom (:mod:`rocklab.engine.kernel3d`,
    Motion), the fixed ones kept (``P.fixed`` bits 1, 2, 4: velocity x, y, z; 8, 16, 32: spin),
    and the orientation turned by the new spin. Returns ``(nbad, nfar)`` as the 2D loop."""
    nbad = 0
    nfar = 0
    for p in range(len(P.x)):
        fl = P.fixed[p]
        dt_m = dt_mass[p]
        dt_i = dt_inertia[p]
        vx = P.vx[p]
        vy = P.vy[p]
        vz = P.vz[p]
        wx = P.wx[p]
        wy = P.wy[p]
        wz = P.wz[p]
        vx = (vx + damped(P.fx[p], vx, alpha) * dt_m) if (fl & 1) == 0 else vx
        vy = (vy + damped(P.fy[p], vy, alpha) * dt_m) if (fl & 2) == 0 else vy
        vz = (vz + damped(P.fz[p], vz, alpha) * dt_m) if (fl & 4) == 0 else vz
        wx = (wx + damped(P.mx[p], wx, alpha) * dt_i) if (fl & 8) == 0 else wx
        wy = (wy + damped(P.my[p], wy, alpha) * dt_i) if (fl & 16) == 0 else wy
        wz = (wz + damped(P.mz[p], wz, alpha) * dt_i) if (fl & 32) == 0 else wz
        P.vx[p] = vx
        P.vy[p] = vy
        P.vz[p] = vz
        P.wx[p] = wx
        P.wy[p] = wy
        P.wz[p] = wz
        xp = P.x[p] + vx * dt
        yp = P.y[p] + vy * dt
        zp = P.z[p] + vz * dt
        P.x[p] = xp
        P.y[p] = yp
        P.z[p] = zp
        q0, q1, q2, q3 = spin_quaternion((P.q[p, 0], P.q[p, 1], P.q[p, 2], P.q[p, 3]),
                                         wx, wy, wz, dt)
        P.q[p, 0] = q0
        P.q[p, 1] = q1
        P.q[p, 2] = q2
        P.q[p, 3] = q3
        nbad += 0 if velocity_ok3(vx, vy, vz, wx, wy, wz, vlim2) else 1
        ddx = xp - REF.x[p]
        ddy = yp - REF.y[p]
        ddz = zp - REF.z[p]
        nfar += 1 if ddx * ddx + ddy * ddy + ddz * ddz > half_skin2 else 0
    return nbad, nfar


@njit(cache=True)
def blown_up(P, vlim2, counters, step):
    """After a step with a blow-up: the first sphere beyond the velocity limit (or NaN) into
    ``counters[C_BAD_PARTICLE]``; returns BLOWUP_NAN or BLOWUP_VELOCITY."""
    for p in range(len(P.x)):
        if not velocity_ok3(P.vx[p], P.vy[p], P.vz[p], P.wx[p], P.wy[p], P.wz[p], vlim2):
            counters[C_BAD_PARTICLE] = p
            counters[C_STEP] = step
            s = P.vx[p] + P.vy[p] + P.vz[p] + P.wx[p] + P.wy[p] + P.wz[p]
            return BLOWUP_NAN if math.isnan(s) else BLOWUP_VELOCITY
    return BLOWUP_VELOCITY


@njit(cache=True)
def move_walls(W, wall_k, REF, dt, half_skin2):
    """Servo (PFC's ``v = G (sigma_target - sigma)``, ``G = a A_w / (sum k_n,w dt)`` over the
    wall's contacts, capped at ``vmax``; a wall touching nothing moves at ``vmax`` towards its
    target) and motion of the walls; returns how many moved beyond half the skin."""
    nfar = 0
    for k in range(len(W.px)):
        if W.servo[k] != 0:
            sigma = -(W.fx[k] * W.nx[k] + W.fy[k] * W.ny[k] + W.fz[k] * W.nz[k]) / W.area[k]
            if wall_k[k] > 0.0:
                vn_w = W.gain[k] * W.area[k] / (wall_k[k] * dt) * (W.target[k] - sigma)
                vn_w = min(max(vn_w, -W.vmax[k]), W.vmax[k])
            else:
                # touching nothing: at full speed towards the target
                vn_w = math.copysign(W.vmax[k], W.target[k] - sigma)
            W.vx[k] = vn_w * W.nx[k]
            W.vy[k] = vn_w * W.ny[k]
            W.vz[k] = vn_w * W.nz[k]
        W.px[k] += W.vx[k] * dt
        W.py[k] += W.vy[k] * dt
        W.pz[k] += W.vz[k] * dt
        ddx = W.px[k] - REF.wx[k]
        ddy = W.py[k] - REF.wy[k]
        ddz = W.pz[k] - REF.wz[k]
        nfar += 1 if ddx * ddx + ddy * ddy + ddz * ddz > half_skin2 else 0
    return nfar


@njit(cache=True, fastmath=FASTMATH_3D, error_model="numpy")
def advance(nsteps, P, W, C, WC, REF, EV, BOOK, eprm, lprm):
    """Advance the 3D model ``nsteps`` steps (:mod:`rocklab.engine.kernel3d`, formulation).

    Parameters are the structured state of :mod:`rocklab.engine.state3d`
    (``KernelParticles3``, ``KernelWalls3``, ``KernelContacts3``, the wall contacts,
    ``KernelReference3``, the crack-log buffers in the columns of
    :data:`rocklab.contact.law3d.EVENT_COLUMNS_3D`), the :class:`~rocklab.engine.state.KernelBook`
    (its wall history has six columns per wall: the force on it x, y, z [N] and its point
    x, y, z [m]), and the engine's and the law's parameters.

    Returns
    -------
    status, steps_done : int, int
        As the 2D loop: OK, NEED_GROW, BLOWUP_NAN or BLOWUP_VELOCITY.
    """
    wall_hist = BOOK.wall_hist
    counters = BOOK.counters
    clock = BOOK.clock
    n = len(P.x)
    nw = len(W.px)
    alpha = eprm.damping
    half_skin2 = 0.25 * eprm.skin_m * eprm.skin_m
    vlim2 = eprm.velocity_limit_m_s * eprm.velocity_limit_m_s
    hist_cap = wall_hist.shape[0]
    wall_k = np.zeros(nw)
    dt_mass = np.empty(n)
    dt_inertia = np.empty(n)
    dt_scaled = -1.0
    for s in range(max(nsteps, 1)):
        if counters[C_NEED_REBUILD] != 0:
            st = rebuild(P, W, C, WC, REF, counters, clock, eprm, lprm)
            if st != OK:
                return st, s
        if nsteps == 0:
            return OK, 0
        dt = clock[T_DT]
        time = clock[T_TIME]
        step = counters[C_STEP]
        if dt != dt_scaled:
            for p in range(n):
                dt_mass[p] = dt / P.mass[p]
                dt_inertia[p] = dt / P.inertia[p]
            dt_scaled = dt
        for k in range(nw):
            W.fx[k] = 0.0
            W.fy[k] = 0.0
            W.fz[k] = 0.0
            W.nc[k] = 0
            wall_k[k] = 0.0
        for p in range(n):
            P.fx[p] = P.mass[p] * eprm.gravity_x
            P.fy[p] = P.mass[p] * eprm.gravity_y
            P.fz[p] = P.mass[p] * eprm.gravity_z
            P.mx[p] = 0.0
            P.my[p] = 0.0
            P.mz[p] = 0.0
        counters[C_NEVENTS] = ball_contacts(counters[C_NCONTACTS], counters[C_NEVENTS], step,
                                            time, dt, P, C, EV, lprm)
        wall_forces(P, W, WC, counters[C_NWALLCONTACTS], eprm.wall_emod_pa, wall_k)
        nbad, nfar = integrate(P, REF, dt, dt_mass, dt_inertia, alpha, vlim2, half_skin2)
        if nbad > 0:
            return blown_up(P, vlim2, counters, step), s
        nfar += move_walls(W, wall_k, REF, dt, half_skin2)
        if s < hist_cap:
            for k in range(nw):
                wall_hist[s, k, 0] = W.fx[k]
                wall_hist[s, k, 1] = W.fy[k]
                wall_hist[s, k, 2] = W.fz[k]
                wall_hist[s, k, 3] = W.px[k]
                wall_hist[s, k, 4] = W.py[k]
                wall_hist[s, k, 5] = W.pz[k]
        clock[T_TIME] = time + dt
        counters[C_STEP] = step + 1
        if nfar > 0:
            counters[C_NEED_REBUILD] = 1
    return OK, nsteps
