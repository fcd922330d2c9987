"""The law-bound half of the time loop: neighbour rebuild, timestep, contact forces, walls,
integration (see :mod:`rocklab.engine.kernel` for the formulation).

This file is a template. :func:`rocklab.engine.kernel.for_law` writes one copy per contact-law
module, with ``__LAW_MODULE__`` replaced by the law's module name, into the kernel cache and
imports it; numba then inlines the law's pure functions into these loops and caches the result
(PySPH's generated kernels). Never import this file directly.

Two force phases share :func:`advance`: the serial contact loop :func:`ball_contacts` (the
default) and, when the model asks for threads, :func:`ball_contact_forces`,
:func:`gather_forces`, :func:`append_block_events` and :func:`integrate_threaded` (see
:class:`rocklab.engine.state.KernelThreads` for why the threaded one needs no atomics and gives
the same numbers for any thread count).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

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
    merge_contacts,
    pair_kinematics,
    pair_separation,
    velocity_ok,
)
from rocklab.contact.law import EventLog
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
    persistent = np.zeros(max(nold, 1), dtype=np.bool_)
    nkeep_old = 0
    for c in range(nold):
        if law_persistent(cf, cs, c):
            persistent[c] = True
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
    # the old rows (sorted) and the new candidates (sorted), merged in place
    out = merge_contacts(c_i, c_j, cf, cs, np.empty((1, 0)), nold, keys, nnew, n, persistent)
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

    One call per step loops over all contacts. The kinematics are the engine's
    (:func:`rocklab.engine.kernel.pair_kinematics`); the force, its history and its failure are
    the law's (``interact``), inlined here.
    """
    t = eprm.thickness_m
    fx = P.fx
    fy = P.fy
    mz = P.mz
    cf = C.cf
    cs = C.cs
    for c in range(nc):
        i = C.i[c]
        j = C.j[c]
        dx, dy, d2, rsum = pair_separation(P, i, j)
        # the state test first: it is the same for most contacts of a specimen (bonded or
        # not), the touching test is not, and a branch mispredicted per contact cost 3-6 % of
        # the loop (measured in one process, 10k packing, parallel bond; benchmarks/history.md,
        # 2026-12-24). Both tests are pure, so the result is the same either way
        if not law_persistent(cf, cs, c) and d2 >= rsum * rsum:
            law_release(cf, cs, c)
            continue
        pair = pair_kinematics(P, i, j, dx, dy, d2, rsum, dt, t)
        fn_tot, fs_tot, mom, nev = law_interact(cf, cs, c, pair, lprm,
                                                EventLog(EV, nev, step, time))
        fcx = fn_tot * pair.nx - fs_tot * pair.ny
        fcy = fn_tot * pair.ny + fs_tot * pair.nx
        fx[j] += fcx
        fy[j] += fcy
        fx[i] -= fcx
        fy[i] -= fcy
        mz[j] += mom - pair.lj * fs_tot
        mz[i] += -mom - pair.li * fs_tot
    return nev


@njit(cache=True)
def build_adjacency(C, nc, n, TH):
    """The per-particle contact lists of the first ``nc`` contacts over ``n`` particles (see
    :class:`rocklab.engine.state.KernelThreads`): ``TH.i_start``, where each particle's run of
    contacts as ``i`` begins (the list is sorted by ``i N + j`` with ``i < j``, so that run is
    contiguous), and the CSR ``TH.j_start``/``TH.j_contacts`` of its contacts as ``j``, in
    ascending contact order. O(N + contacts), serial: it runs at rebuilds, which are serial
    anyway, and costs less than one step's force pass."""
    i_start = TH.i_start
    j_start = TH.j_start
    j_contacts = TH.j_contacts
    for p in range(n + 1):
        i_start[p] = 0
        j_start[p] = 0
    for c in range(nc):
        i_start[C.i[c] + 1] += 1
        j_start[C.j[c] + 1] += 1
    for p in range(n):
        i_start[p + 1] += i_start[p]
        j_start[p + 1] += j_start[p]
    fill = j_start[:n].copy()
    for c in range(nc):
        j = C.j[c]
        j_contacts[fill[j]] = c
        fill[j] += 1


# the contact half of the threaded force phase: one prange iteration per block of contiguous
# contacts (a block per thread), each a call of block_contact_forces; each contact writes only
# its own state row and its own slots of TH, each block only its own crack-log scratch row, so
# the iterations are independent. The block's loop is a function of its own, not the prange
# body: numba's parfor lowering miscompiles the inlined law and kinematics helpers (their
# NamedTuple arguments) inside a prange body (the step, time and place of the logged breaks
# came out wrong, numba 0.68; issue 30). _nrt=False as ball_contacts (the row views of the
# scratch are views, not allocations).
@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True, _nrt=False)
def ball_contact_forces(nc, step, time, dt, P, C, TH, eprm, lprm):
    """Each contact's force and moments of one step into its row of ``TH.force`` (zeros for
    a released contact); breaks go to the blocks' scratch logs (``TH.ev``, counts in
    ``TH.block_nev``)."""
    block_nev = TH.block_nev
    force = TH.force
    # a prange body cannot capture a tuple of arrays (the gufunc takes it for a scalar): the
    # scratch columns go in one by one, and each block makes its tuple of row views
    e0, e1, e2, e3, e4, e5, e6, e7, e8, e9 = TH.ev
    nblocks = len(block_nev)
    for b in prange(nblocks):
        ev = (e0[b], e1[b], e2[b], e3[b], e4[b], e5[b], e6[b], e7[b], e8[b], e9[b])
        block_nev[b] = block_contact_forces((nc * b) // nblocks, (nc * (b + 1)) // nblocks,
                                            step, time, dt, P, C, force, ev, eprm, lprm)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", _nrt=False)
def block_contact_forces(lo, hi, step, time, dt, P, C, force, ev, eprm, lprm):
    """Contacts ``lo <= c < hi`` of :func:`ball_contact_forces`: the kinematics and law call of
    :func:`ball_contacts`, the force and moments stored per contact; returns the block's event
    count (its breaks logged from row 0 of its scratch log ``ev``)."""
    t = eprm.thickness_m
    cf = C.cf
    cs = C.cs
    nev = 0
    for c in range(lo, hi):
        i = C.i[c]
        j = C.j[c]
        dx, dy, d2, rsum = pair_separation(P, i, j)
        if not law_persistent(cf, cs, c) and d2 >= rsum * rsum:  # ball_contacts says why
            law_release(cf, cs, c)
            force[c, 0] = 0.0
            force[c, 1] = 0.0
            force[c, 2] = 0.0
            force[c, 3] = 0.0
            continue
        pair = pair_kinematics(P, i, j, dx, dy, d2, rsum, dt, t)
        fn_tot, fs_tot, mom, nev = law_interact(cf, cs, c, pair, lprm,
                                                EventLog(ev, nev, step, time))
        force[c, 0] = fn_tot * pair.nx - fs_tot * pair.ny
        force[c, 1] = fn_tot * pair.ny + fs_tot * pair.nx
        force[c, 2] = -mom - pair.li * fs_tot
        force[c, 3] = mom - pair.lj * fs_tot
    return nev


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def gather_forces(P, TH, gravity_x, gravity_y):
    """Set ``P.fx, P.fy, P.mz`` to the body force plus the contact forces of this step, one
    prange iteration per particle, in the order the serial loop adds them: the particle's
    contacts as ``j`` (keys ``i' N + p`` with ``i' < p``) all come before its contacts as
    ``i`` (keys ``p N + j``) in the sorted list, so the sum runs over the scattered ``j``
    entries of the CSR first, then over the contiguous run of ``i`` rows. The same sums as
    the serial loop, in its order, for any thread count."""
    mass = P.mass
    fx = P.fx
    fy = P.fy
    mz = P.mz
    i_start = TH.i_start
    j_start = TH.j_start
    j_contacts = TH.j_contacts
    force = TH.force
    for p in prange(len(mass)):
        ax = mass[p] * gravity_x
        ay = mass[p] * gravity_y
        am = 0.0
        for k in range(j_start[p], j_start[p + 1]):
            c = j_contacts[k]
            ax += force[c, 0]
            ay += force[c, 1]
            am += force[c, 3]
        for c in range(i_start[p], i_start[p + 1]):
            ax -= force[c, 0]
            ay -= force[c, 1]
            am += force[c, 2]
        fx[p] = ax
        fy[p] = ay
        mz[p] = am


@njit(cache=True)
def append_block_events(EV, TH, nev):
    """Append the blocks' scratch events to the crack log in block order, that is in ascending
    contact order (the serial loop's order); as :func:`rocklab.contact.law.log_break`, an
    event beyond the log's capacity is counted, not written. Returns the new count."""
    cap = len(EV[0])
    E = TH.ev
    scap = E[0].shape[1]
    for b in range(len(TH.block_nev)):
        for k in range(TH.block_nev[b]):
            if nev < cap and k < scap:
                EV[0][nev] = E[0][b, k]
                EV[1][nev] = E[1][b, k]
                EV[2][nev] = E[2][b, k]
                EV[3][nev] = E[3][b, k]
                EV[4][nev] = E[4][b, k]
                EV[5][nev] = E[5][b, k]
                EV[6][nev] = E[6][b, k]
                EV[7][nev] = E[7][b, k]
                EV[8][nev] = E[8][b, k]
                EV[9][nev] = E[9][b, k]
            nev += 1
    return nev


# no branch and no early exit in this loop, so LLVM vectorises it: fixed degrees of freedom, the
# damping sign, the blow-up test and the rebuild test are all selects or integer counts; a
# blown-up particle is looked for only after the loop (in advance)
@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def integrate(P, REF, lo, hi, dt, dt_mass, dt_inertia, alpha, vlim2, half_skin2):
    """Leap-frog with local damping (:mod:`rocklab.engine.kernel`, Motion; P&C 2004 eq. 11) of
    particles ``lo <= p < hi``, their fixed degrees of freedom kept; ``dt_mass``,
    ``dt_inertia`` are ``dt/m``, ``dt/I`` per particle. Returns ``(nbad, nfar)``: how many
    went beyond the velocity limit (or NaN), how many moved more than half the skin from
    their reference positions."""
    x = P.x
    y = P.y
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
    nbad = 0
    nfar = 0
    for p in range(lo, hi):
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
    return nbad, nfar


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", parallel=True)
def integrate_threaded(P, REF, nblocks, dt, dt_mass, dt_inertia, alpha, vlim2, half_skin2):
    """:func:`integrate` in ``nblocks`` blocks of contiguous particles, one prange iteration
    each; the same expressions per particle, and the integer counts (blow-ups, particles beyond
    half the skin) as reductions, so the same numbers for any thread count. Returns
    ``(nbad, nfar)``."""
    n = len(P.x)
    nbad = 0
    nfar = 0
    for b in prange(nblocks):
        bad, far = integrate(P, REF, (n * b) // nblocks, (n * (b + 1)) // nblocks, dt, dt_mass,
                             dt_inertia, alpha, vlim2, half_skin2)
        nbad += bad
        nfar += far
    return nbad, nfar


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance(nsteps, P, W, C, WC, REF, EV, BOOK, eprm, lprm, TH):
    """Advance the model ``nsteps`` steps (see :mod:`rocklab.engine.kernel` for the formulation).

    Parameters are the structured state of :mod:`rocklab.engine.state` (``KernelParticles``,
    ``KernelWalls``, ``KernelContacts``, ``KernelWallContacts``, ``KernelReference``, the
    crack-log buffers), the per-step wall history, the shared counters and clock
    (``KernelBook``), the engine's and the law's parameters, and the threaded phase's work
    arrays (``KernelThreads``; ``None``: the serial loop, exactly as before the phase existed).

    Returns
    -------
    status, steps_done : int, int
        ``status`` is OK, NEED_GROW (call again after growing the contact arrays),
        BLOWUP_NAN or BLOWUP_VELOCITY (``counters[C_BAD_PARTICLE]`` names the particle).
    """
    wall_hist = BOOK.wall_hist
    counters = BOOK.counters
    clock = BOOK.clock
    n = len(P.x)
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
    # ``TH is None`` is decided when numba compiles (it prunes the branches on a None-typed
    # argument), so the serial loop is compiled without the threaded phase in it, as before
    # the phase existed, and a serial run never compiles the threaded functions
    if TH is not None:
        # the contact list may have been changed from Python since the last call
        build_adjacency(C, counters[C_NCONTACTS], n, TH)
    for s in range(max(nsteps, 1)):
        if counters[C_NEED_REBUILD] != 0:
            st = rebuild(P, W, C, WC, REF, counters, clock, eprm, lprm)
            if st != OK:
                return st, s
            if TH is not None:
                build_adjacency(C, counters[C_NCONTACTS], n, TH)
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
            W.nc[k] = 0
        # ---- ball-ball contacts (the law's forces)
        if TH is not None:
            ball_contact_forces(counters[C_NCONTACTS], step, time, dt, P, C, TH, eprm, lprm)
            gather_forces(P, TH, eprm.gravity_x, eprm.gravity_y)
            counters[C_NEVENTS] = append_block_events(EV, TH, counters[C_NEVENTS])
        else:
            for p in range(n):
                P.fx[p] = P.mass[p] * eprm.gravity_x
                P.fy[p] = P.mass[p] * eprm.gravity_y
                P.mz[p] = 0.0
            nev = ball_contacts(counters[C_NCONTACTS], counters[C_NEVENTS], step, time, dt,
                                P, C, EV, eprm, lprm)
            counters[C_NEVENTS] = nev
        # ---- ball-wall contacts (frictionless, one-sided)
        x, y, r = P.x, P.y, P.r
        fx, fy = P.fx, P.fy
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
        if TH is not None:
            nbad, nfar = integrate_threaded(P, REF, len(TH.block_nev), dt, dt_mass, dt_inertia,
                                            alpha, vlim2, half_skin2)
        else:
            nbad, nfar = integrate(P, REF, 0, n, dt, dt_mass, dt_inertia, alpha, vlim2,
                                   half_skin2)
        if nbad > 0:
            for p in range(n):
                vxp = P.vx[p]
                vyp = P.vy[p]
                if not velocity_ok(vxp, vyp, P.w[p], vlim2):
                    counters[C_BAD_PARTICLE] = p
                    counters[C_STEP] = step
                    if math.isnan(vxp * vxp + vyp * vyp) or math.isnan(P.w[p]):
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
