"""The law-bound half of the time loop: neighbour rebuild, timestep, contact forces, walls,
integration (see :mod:`rocklab.engine.kernel` for the formulation).

This file is a template. :func:`rocklab.engine.kernel.for_law` writes one copy per contact-law
module, with ``__LAW_MODULE__`` replaced by the law's module name, into the kernel cache and
imports it; numba then inlines the law's pure functions into these loops and caches the result
(PySPH's generated kernels). Never import this file directly.

Frozen copy: the serial loop of commit b53dc3e, the reference of
``tests/engine/test_threads.py``. One edit since (issue 30, the law seam's new form): the law
call passes the pair's kinematics as a ``rocklab.contact.law.Pair`` and the crack log as an
``EventLog`` instead of 23 positional arguments; the kinematics themselves, the force
assembly and the integration are b53dc3e's, written out here, not the engine's helpers.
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
    FASTMATH,
    NEED_GROW,
    OK,
    T_DT,
    T_DT_CRIT,
    T_TIME,
    candidate_keys,
    velocity_ok,
)
from rocklab.contact.law import EventLog, Pair
from __LAW_MODULE__ import interact as law_interact
from __LAW_MODULE__ import persistent as law_persistent
from __LAW_MODULE__ import release as law_release
from __LAW_MODULE__ import stiffness as law_stiffness


@njit(cache=True)
def rebuild(P, W, C, WC, REF, counters, clock, eprm, lprm):
    """Rebuild the candidate lists, carry the contacts' state rows over, re-estimate dt.

    A contact the law calls persistent (an intact bond) is kept even when it is no longer a
    candidate; every other row of a pair that stays a candidate is carried over; new candidates
    start from a row of zeros (a fresh contact, by the law contract).
    """
    x = P.x
    y = P.y
    r = P.r
    n = len(x)
    c_i = C.i
    c_j = C.j
    cf = C.cf
    cs = C.cs
    skin = eprm.skin_m
    capacity = len(c_i)
    keys, nnew = candidate_keys(x, y, r, skin, capacity)
    nold = counters[C_NCONTACTS]
    nkeep_old = 0
    for c in range(nold):
        if law_persistent(cf, cs, c):
            nkeep_old += 1
    if nnew > capacity or nnew + nkeep_old > capacity:
        counters[C_REQUIRED_CAPACITY] = nnew + nkeep_old
        return NEED_GROW
    # wall candidates
    nw = len(W.x0)
    wc_p = WC.p
    wc_w = WC.w
    wcap = len(wc_p)
    nwc = 0
    for w in range(nw):
        if W.active[w] == 0:
            continue
        ex = W.x1[w] - W.x0[w]
        ey = W.y1[w] - W.y0[w]
        l2 = ex * ex + ey * ey
        ln = math.sqrt(l2)
        for p in range(n):
            rx = x[p] - W.x0[w]
            ry = y[p] - W.y0[w]
            s = (rx * ex + ry * ey) / l2
            margin = (r[p] + skin) / ln
            if s < -margin or s > 1.0 + margin:
                continue
            sd = rx * W.nx[w] + ry * W.ny[w]
            if sd < r[p] + skin and sd > -r[p]:
                if nwc < wcap:
                    wc_p[nwc] = p
                    wc_w[nwc] = w
                nwc += 1
    if nwc > wcap:
        counters[C_REQUIRED_WALL_CAPACITY] = nwc
        return NEED_GROW
    # merge-join old (sorted) and new (sorted) contact lists
    m = nnew + nkeep_old
    nf = cf.shape[1]
    ns = cs.shape[1]
    o_i = np.empty(m, dtype=np.int64)
    o_j = np.empty(m, dtype=np.int64)
    o_f = np.zeros((m, nf))
    o_s = np.zeros((m, ns), dtype=np.int8)
    big = np.iinfo(np.int64).max
    a = 0
    b = 0
    out = 0
    while a < nold or b < nnew:
        ko = c_i[a] * n + c_j[a] if a < nold else big
        kn = keys[b] if b < nnew else big
        if ko <= kn:
            if ko == kn or law_persistent(cf, cs, a):
                o_i[out] = c_i[a]
                o_j[out] = c_j[a]
                for k in range(nf):
                    o_f[out, k] = cf[a, k]
                for k in range(ns):
                    o_s[out, k] = cs[a, k]
                out += 1
            if ko == kn:
                b += 1
            a += 1
        else:
            o_i[out] = kn // n
            o_j[out] = kn % n
            out += 1
            b += 1
    c_i[:out] = o_i[:out]
    c_j[:out] = o_j[:out]
    cf[:out] = o_f[:out]
    cs[:out] = o_s[:out]
    counters[C_NCONTACTS] = out
    counters[C_NWALLCONTACTS] = nwc
    counters[C_NEED_REBUILD] = 0
    counters[C_NREBUILDS] += 1
    for p in range(n):
        REF.x[p] = x[p]
        REF.y[p] = y[p]
    for w in range(nw):
        REF.wx[w] = W.x0[w]
        REF.wy[w] = W.y0[w]
    dt_crit = critical_timestep(P, C, out, wc_p, nwc, eprm, lprm)
    clock[T_DT_CRIT] = dt_crit
    if eprm.fixed_timestep_s > 0.0:
        clock[T_DT] = eprm.fixed_timestep_s
    else:
        clock[T_DT] = eprm.timestep_safety * dt_crit
    return OK


@njit(cache=True)
def critical_timestep(P, C, nc, wc_p, nwc, eprm, lprm):
    """Critical timestep ``min_p min(sqrt(m/k_t), sqrt(I/k_r))`` over stiffness sums [s].

    Each contact adds the stiffness its law states (``stiffness`` of the law contract); every
    wall contact adds ``2 t E_w``.
    """
    r = P.r
    n = len(r)
    kt = np.zeros(n)
    kr = np.zeros(n)
    t = eprm.thickness_m
    for c in range(nc):
        i = C.i[c]
        j = C.j[c]
        ktr, kri, krj = law_stiffness(C.cf, C.cs, c, r[i], r[j], lprm, t)
        kt[i] += ktr
        kt[j] += ktr
        kr[i] += kri
        kr[j] += krj
    kw = 2.0 * t * eprm.wall_emod_pa
    for k in range(nwc):
        kt[wc_p[k]] += kw
    # a particle with no neighbour gets the stiffest single contact it could meet
    kfloor = eprm.floor_stiffness_n_m
    dt = np.inf
    for p in range(n):
        k1 = kt[p] if kt[p] > 0.0 else kfloor
        k2 = kr[p] if kr[p] > 0.0 else kfloor * r[p] * r[p]
        dt = min(dt, math.sqrt(P.mass[p] / k1), math.sqrt(P.inertia[p] / k2))
    return dt


# _nrt=False: the law's functions take the state arrays and the crack-log tuple, and with the
# runtime's reference counting on, every inlined call increfs and decrefs each of them (atomic
# operations): measured 5-15x slower per contact (/tmp microbenchmark, 2026-12-17; the "array
# helper" trap: a helper taking arrays in the hot loop was 10-12x slower). This loop allocates
# nothing, so it needs no runtime.
@njit(cache=True, fastmath=FASTMATH, error_model="numpy", _nrt=False)
def ball_contacts(nc, nev, step, time, dt, P, C, EV, eprm, lprm):
    """Add the ball-ball contact forces of one step to ``P.fx, P.fy, P.mz``; the law logs its
    breaks into ``EV``; returns the event count.

    One call per step loops over all contacts. The kinematics are the engine's; the force, its
    history and its failure are the law's (``interact``), inlined here.
    """
    t = eprm.thickness_m
    x = P.x
    y = P.y
    r = P.r
    vx = P.vx
    vy = P.vy
    w = P.w
    fx = P.fx
    fy = P.fy
    mz = P.mz
    cf = C.cf
    cs = C.cs
    for c in range(nc):
        i = C.i[c]
        j = C.j[c]
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        d2 = dx * dx + dy * dy
        ri = r[i]
        rj = r[j]
        rsum = ri + rj
        if d2 >= rsum * rsum and not law_persistent(cf, cs, c):
            law_release(cf, cs, c)
            continue
        d = math.sqrt(d2)
        invd = 1.0 / d
        nx = dx * invd
        ny = dy * invd
        overlap = rsum - d
        li = ri - 0.5 * overlap
        lj = rj - 0.5 * overlap
        dvx = vx[j] - vx[i]
        dvy = vy[j] - vy[i]
        vn = dvx * nx + dvy * ny
        vs = -dvx * ny + dvy * nx - (li * w[i] + lj * w[j])
        fn_tot, fs_tot, mom, nev = law_interact(
            cf, cs, c, Pair(i, j, ri, rj, nx, ny, overlap, li, lj, vn * dt, vs * dt,
                            (w[j] - w[i]) * dt, x[i] + li * nx, y[i] + li * ny, t),
            lprm, EventLog(EV, nev, step, time))
        fcx = fn_tot * nx - fs_tot * ny
        fcy = fn_tot * ny + fs_tot * nx
        fx[j] += fcx
        fy[j] += fcy
        fx[i] -= fcx
        fy[i] -= fcy
        mz[j] += mom - lj * fs_tot
        mz[i] += -mom - li * fs_tot
    return nev


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance(nsteps, P, W, C, WC, REF, EV, wall_hist, counters, clock, eprm, lprm):
    """Advance the model ``nsteps`` steps (see :mod:`rocklab.engine.kernel` for the formulation).

    Parameters are the structured state of :mod:`rocklab.engine.state` (``KernelParticles``,
    ``KernelWalls``, ``KernelContacts``, ``KernelWallContacts``, ``KernelReference``, the
    crack-log buffers), the per-step wall history, the shared counters and clock, and the
    engine's and the law's parameters.

    Returns
    -------
    status, steps_done : int, int
        ``status`` is OK, NEED_GROW (call again after growing the contact arrays),
        BLOWUP_NAN or BLOWUP_VELOCITY (``counters[C_BAD_PARTICLE]`` names the particle).
    """
    x = P.x
    y = P.y
    r = P.r
    mass = P.mass
    inertia = P.inertia
    vx = P.vx
    vy = P.vy
    w = P.w
    rot = P.rot
    fx = P.fx
    fy = P.fy
    mz = P.mz
    fixed = P.fixed
    ref_x = REF.x
    ref_y = REF.y
    n = len(x)
    nw = len(W.x0)
    t = eprm.thickness_m
    alpha = eprm.damping
    half_skin2 = 0.25 * eprm.skin_m * eprm.skin_m
    vlim2 = eprm.velocity_limit_m_s * eprm.velocity_limit_m_s
    kw = 2.0 * t * eprm.wall_emod_pa
    hist_cap = wall_hist.shape[0]
    w_inv_l2 = np.empty(nw)
    # dt/m and dt/I, refreshed whenever dt changes (at rebuilds): no division per particle step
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
                dt_mass[p] = dt / mass[p]
                dt_inertia[p] = dt / inertia[p]
            dt_scaled = dt
        for p in range(n):
            fx[p] = mass[p] * eprm.gravity_x
            fy[p] = mass[p] * eprm.gravity_y
            mz[p] = 0.0
        for k in range(nw):
            W.fx[k] = 0.0
            W.fy[k] = 0.0
            W.nc[k] = 0
        # ---- ball-ball contacts (the law's forces)
        nev = ball_contacts(counters[C_NCONTACTS], counters[C_NEVENTS], step, time, dt,
                            P, C, EV, eprm, lprm)
        counters[C_NEVENTS] = nev
        # ---- ball-wall contacts (frictionless, one-sided)
        for k in range(nw):
            ex = W.x1[k] - W.x0[k]
            ey = W.y1[k] - W.y0[k]
            w_inv_l2[k] = 1.0 / (ex * ex + ey * ey)
        nwc = counters[C_NWALLCONTACTS]
        wc_p = WC.p
        wc_w = WC.w
        for k in range(nwc):
            p = wc_p[k]
            q = wc_w[k]
            ex = W.x1[q] - W.x0[q]
            ey = W.y1[q] - W.y0[q]
            rx = x[p] - W.x0[q]
            ry = y[p] - W.y0[q]
            sproj = (rx * ex + ry * ey) * w_inv_l2[q]
            if sproj < 0.0 or sproj > 1.0:
                continue
            ov = r[p] - (rx * W.nx[q] + ry * W.ny[q])
            if ov <= 0.0:
                continue
            f = kw * ov
            fx[p] += f * W.nx[q]
            fy[p] += f * W.ny[q]
            W.fx[q] -= f * W.nx[q]
            W.fy[q] -= f * W.ny[q]
            W.nc[q] += 1
        # ---- integrate particles (leap-frog, local damping)
        # no branch and no early exit in this loop, so LLVM vectorises it: fixed degrees of
        # freedom, the damping sign, the blow-up test and the rebuild test are all selects or
        # integer counts; a blown-up particle is looked for only after the loop
        nbad = 0
        nfar = 0
        for p in range(n):
            fl = fixed[p]
            vxp = vx[p]
            vyp = vy[p]
            wp = w[p]
            dt_m = dt_mass[p]
            f = fx[p]
            fd = alpha * math.fabs(f)
            f = (f - fd) if vxp > 0.0 else ((f + fd) if vxp < 0.0 else f)
            vxp = (vxp + f * dt_m) if (fl & 1) == 0 else vxp
            f = fy[p]
            fd = alpha * math.fabs(f)
            f = (f - fd) if vyp > 0.0 else ((f + fd) if vyp < 0.0 else f)
            vyp = (vyp + f * dt_m) if (fl & 2) == 0 else vyp
            f = mz[p]
            fd = alpha * math.fabs(f)
            f = (f - fd) if wp > 0.0 else ((f + fd) if wp < 0.0 else f)
            wp = (wp + f * dt_inertia[p]) if (fl & 4) == 0 else wp
            vx[p] = vxp
            vy[p] = vyp
            w[p] = wp
            xp = x[p] + vxp * dt
            yp = y[p] + vyp * dt
            x[p] = xp
            y[p] = yp
            rot[p] += wp * dt
            nbad += 0 if velocity_ok(vxp, vyp, wp, vlim2) else 1
            ddx = xp - ref_x[p]
            ddy = yp - ref_y[p]
            nfar += 1 if ddx * ddx + ddy * ddy > half_skin2 else 0
        if nbad > 0:
            for p in range(n):
                if not velocity_ok(vx[p], vy[p], w[p], vlim2):
                    counters[C_BAD_PARTICLE] = p
                    counters[C_STEP] = step
                    if math.isnan(vx[p] * vx[p] + vy[p] * vy[p]) or math.isnan(w[p]):
                        return BLOWUP_NAN, s
                    return BLOWUP_VELOCITY, s
        # ---- walls: servo, motion, history
        for k in range(nw):
            if W.servo[k] != 0:
                sigma = -(W.fx[k] * W.nx[k] + W.fy[k] * W.ny[k]) / W.area[k]
                ncw = W.nc[k] if W.nc[k] > 0 else 1
                gain = W.gain[k] * W.area[k] / (kw * ncw * dt)
                vn_w = gain * (W.target[k] - sigma)
                if vn_w > W.vmax[k]:
                    vn_w = W.vmax[k]
                elif vn_w < -W.vmax[k]:
                    vn_w = -W.vmax[k]
                W.vx[k] = vn_w * W.nx[k]
                W.vy[k] = vn_w * W.ny[k]
            W.x0[k] += W.vx[k] * dt
            W.y0[k] += W.vy[k] * dt
            W.x1[k] += W.vx[k] * dt
            W.y1[k] += W.vy[k] * dt
            ddx = W.x0[k] - REF.wx[k]
            ddy = W.y0[k] - REF.wy[k]
            nfar += 1 if ddx * ddx + ddy * ddy > half_skin2 else 0
            if s < hist_cap:
                wall_hist[s, k, 0] = W.fx[k]
                wall_hist[s, k, 1] = W.fy[k]
                wall_hist[s, k, 2] = W.x0[k]
                wall_hist[s, k, 3] = W.y0[k]
        clock[T_TIME] = time + dt
        counters[C_STEP] = step + 1
        if nfar > 0:
            counters[C_NEED_REBUILD] = 1
    return OK, nsteps
