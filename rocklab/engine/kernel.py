"""The jitted time loop: contact forces, walls, servo, integration and neighbour search.

One call advances the model by many steps without returning to Python (notes-performance §3.7):
Python only orchestrates between chunks. Everything the loop calls is a scalar-in/scalar-out
``@njit`` helper that LLVM inlines; array-taking helpers appear only in the rarely run neighbour
rebuild.

Formulation
-----------
* Kinematics of a ball-ball pair ``(i, j)``: ``n = (x_j - x_i)/d``, ``t = (-n_y, n_x)``,
  overlap ``u = R_i + R_j - d``; contact point at the middle of the overlap, lever arms
  ``R_i - u/2`` and ``R_j - u/2``. Relative velocity of ``j`` with respect to ``i`` at the contact:
  ``v_n = (v_j - v_i).n`` (opening positive), ``v_s = (v_j - v_i).t - (l_i w_i + l_j w_j)``;
  increments ``d(delta) = v dt``, ``d(theta) = (w_j - w_i) dt`` (PFC manual, contact
  resolution).
* Forces: the linear law (``rocklab.contact.linear``) and, while bonded, the parallel bond
  (``rocklab.contact.parallel_bond``) act in parallel. The force on ``j`` is
  ``(F_n - N_bar) n + (F_s + F_s_bar) t``; ``i`` gets the opposite. Moments: ``-l_j F_s_tot + M_bar``
  on ``j`` and ``-l_i F_s_tot - M_bar`` on ``i``.
* Optional extensions (off by default): a per-contact reference gap ``rgap <= 0`` (an
  initially open microcrack that carries force only once closed) and PFC's ``rrlinear``
  rolling resistance on the linear part, ``M_r <- M_r - k_r d(theta)``, ``k_r = k_s R_eff^2``,
  ``|M_r| <= mu_r R_eff F_n`` with ``R_eff = R_i R_j / (R_i + R_j)`` (PFC manual, "Rolling
  Resistance Linear Model"; Iwashita & Oda 1998).
* Walls: one-sided segments, normal force ``k_n,w * overlap`` with ``k_n,w = 2 t E`` (frictionless).
* Motion: leap-frog (PFC's velocity-Verlet with half-step velocities) with Cundall's local
  non-viscous damping per degree of freedom, ``F_d = -alpha |F| sign(v)`` (P&C 2004 eq. 11).
* Timestep: ``dt = safety * min_p min(sqrt(m_p / k_t,p), sqrt(I_p / k_r,p))`` with the
  translational and rotational stiffness sums of each particle's contacts (PFC manual,
  "Mechanical timestep determination"), re-estimated at every neighbour rebuild.
* Neighbour search: cell list by counting sort, Verlet skin; pairs within ``R_i + R_j + skin``
  are candidates; rebuild when a particle or wall has moved more than ``skin/2``. Contacts are
  kept sorted by key ``i N + j``; history is carried over by a sorted merge-join, and an intact
  bond is never dropped.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rocklab.contact.linear import disk_disk_normal_stiffness, linear_force, rolling_moment
from rocklab.contact.parallel_bond import BOND_INTACT, bond_failure, bond_update

# no 'nnan'/'ninf': the blow-up check needs isnan to survive (numba issue #2919)
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

OK = 0
NEED_GROW = 1
BLOWUP_NAN = 3
BLOWUP_VELOCITY = 4

# indices into the int64 ``counters`` array shared with Python
C_NCONTACTS = 0
C_NWALLCONTACTS = 1
C_NEED_REBUILD = 2
C_NEVENTS = 3
C_REQUIRED_CAPACITY = 4
C_STEP = 5
C_NREBUILDS = 6
C_BAD_PARTICLE = 7
C_REQUIRED_WALL_CAPACITY = 8
N_COUNTERS = 10

# indices into the float64 ``clock`` array
T_TIME = 0
T_DT = 1
T_DT_CRIT = 2
N_CLOCK = 4


@njit(cache=True)
def _cell_list(x, y, xmin, ymin, cell, ncx, ncy):
    n = len(x)
    ncell = ncx * ncy
    cell_of = np.empty(n, dtype=np.int64)
    start = np.zeros(ncell + 1, dtype=np.int64)
    for p in range(n):
        cx = int((x[p] - xmin) / cell)
        cy = int((y[p] - ymin) / cell)
        cx = min(max(cx, 0), ncx - 1)
        cy = min(max(cy, 0), ncy - 1)
        c = cy * ncx + cx
        cell_of[p] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for p in range(n):
        c = cell_of[p]
        order[fill[c]] = p
        fill[c] += 1
    return cell_of, start, order


@njit(cache=True)
def candidate_keys(x, y, r, skin, capacity):
    """Sorted keys ``i*N + j`` (i < j) of pairs closer than ``R_i + R_j + skin``.

    Returns ``(keys, count)``; if ``count > capacity`` only the count is meaningful.
    """
    n = len(x)
    keys = np.empty(max(capacity, 1), dtype=np.int64)
    if n < 2:
        return keys, 0
    xmin, xmax, ymin, ymax = x[0], x[0], y[0], y[0]
    rmax = 0.0
    for p in range(n):
        xmin = min(xmin, x[p])
        xmax = max(xmax, x[p])
        ymin = min(ymin, y[p])
        ymax = max(ymax, y[p])
        rmax = max(rmax, r[p])
    cell = 2.0 * rmax + skin
    ncx = int((xmax - xmin) / cell) + 1
    ncy = int((ymax - ymin) / cell) + 1
    # particles flying apart must not make the grid explode in memory
    while ncx * ncy > 4 * n + 64:
        cell *= 2.0
        ncx = int((xmax - xmin) / cell) + 1
        ncy = int((ymax - ymin) / cell) + 1
    cell_of, start, order = _cell_list(x, y, xmin, ymin, cell, ncx, ncy)
    count = 0
    for p in range(n):
        c = cell_of[p]
        cx = c % ncx
        cy = c // ncx
        for oy in range(-1, 2):
            qy = cy + oy
            if qy < 0 or qy >= ncy:
                continue
            for ox in range(-1, 2):
                qx = cx + ox
                if qx < 0 or qx >= ncx:
                    continue
                qc = qy * ncx + qx
                for k in range(start[qc], start[qc + 1]):
                    q = order[k]
                    if q <= p:
                        continue
                    dx = x[q] - x[p]
                    dy = y[q] - y[p]
                    reach = r[p] + r[q] + skin
                    if dx * dx + dy * dy < reach * reach:
                        if count < capacity:
                            keys[count] = p * n + q
                        count += 1
    if count <= capacity:
        keys[:count] = np.sort(keys[:count])
    return keys, count


@njit(cache=True)
def rebuild(x, y, r, mass, inertia,
            c_i, c_j, c_fs, c_bs, c_bfn, c_bfs, c_bm, c_bsig, c_bcoh, c_brbar, c_rgap, c_mr,
            w_x0, w_y0, w_x1, w_y1, w_nx, w_ny, w_active, wc_p, wc_w,
            ref_x, ref_y, ref_wx, ref_wy, counters, clock, prm):
    """Rebuild the candidate lists, carry history over, re-estimate the timestep."""
    n = len(x)
    skin = prm.skin_m
    capacity = len(c_i)
    keys, nnew = candidate_keys(x, y, r, skin, capacity)
    nold = counters[C_NCONTACTS]
    nbonded_old = 0
    for c in range(nold):
        if c_bs[c] == BOND_INTACT:
            nbonded_old += 1
    if nnew > capacity or nnew + nbonded_old > capacity:
        counters[C_REQUIRED_CAPACITY] = nnew + nbonded_old
        return NEED_GROW
    # wall candidates
    nw = len(w_x0)
    wcap = len(wc_p)
    nwc = 0
    for w in range(nw):
        if w_active[w] == 0:
            continue
        ex = w_x1[w] - w_x0[w]
        ey = w_y1[w] - w_y0[w]
        l2 = ex * ex + ey * ey
        ln = math.sqrt(l2)
        for p in range(n):
            rx = x[p] - w_x0[w]
            ry = y[p] - w_y0[w]
            s = (rx * ex + ry * ey) / l2
            margin = (r[p] + skin) / ln
            if s < -margin or s > 1.0 + margin:
                continue
            sd = rx * w_nx[w] + ry * w_ny[w]
            if sd < r[p] + skin and sd > -r[p]:
                if nwc < wcap:
                    wc_p[nwc] = p
                    wc_w[nwc] = w
                nwc += 1
    if nwc > wcap:
        counters[C_REQUIRED_WALL_CAPACITY] = nwc
        return NEED_GROW
    # merge-join old (sorted) and new (sorted) contact lists
    m = nnew + nbonded_old
    o_i = np.empty(m, dtype=np.int64)
    o_j = np.empty(m, dtype=np.int64)
    o_fs = np.zeros(m)
    o_bs = np.zeros(m, dtype=np.int8)
    o_bfn = np.zeros(m)
    o_bfs = np.zeros(m)
    o_bm = np.zeros(m)
    o_bsig = np.zeros(m)
    o_bcoh = np.zeros(m)
    o_brbar = np.zeros(m)
    o_rgap = np.zeros(m)
    o_mr = np.zeros(m)
    big = np.iinfo(np.int64).max
    a = 0
    b = 0
    out = 0
    while a < nold or b < nnew:
        ko = c_i[a] * n + c_j[a] if a < nold else big
        kn = keys[b] if b < nnew else big
        if ko <= kn:
            if ko == kn or c_bs[a] == BOND_INTACT:
                o_i[out] = c_i[a]
                o_j[out] = c_j[a]
                o_fs[out] = c_fs[a]
                o_bs[out] = c_bs[a]
                o_bfn[out] = c_bfn[a]
                o_bfs[out] = c_bfs[a]
                o_bm[out] = c_bm[a]
                o_bsig[out] = c_bsig[a]
                o_bcoh[out] = c_bcoh[a]
                o_brbar[out] = c_brbar[a]
                o_rgap[out] = c_rgap[a]
                o_mr[out] = c_mr[a]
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
    c_fs[:out] = o_fs[:out]
    c_bs[:out] = o_bs[:out]
    c_bfn[:out] = o_bfn[:out]
    c_bfs[:out] = o_bfs[:out]
    c_bm[:out] = o_bm[:out]
    c_bsig[:out] = o_bsig[:out]
    c_bcoh[:out] = o_bcoh[:out]
    c_brbar[:out] = o_brbar[:out]
    c_rgap[:out] = o_rgap[:out]
    c_mr[:out] = o_mr[:out]
    counters[C_NCONTACTS] = out
    counters[C_NWALLCONTACTS] = nwc
    counters[C_NEED_REBUILD] = 0
    counters[C_NREBUILDS] += 1
    for p in range(n):
        ref_x[p] = x[p]
        ref_y[p] = y[p]
    for w in range(nw):
        ref_wx[w] = w_x0[w]
        ref_wy[w] = w_y0[w]
    dt_crit = critical_timestep(x, y, r, mass, inertia, c_i, c_j, c_bs, c_brbar, out,
                                wc_p, nwc, prm)
    clock[T_DT_CRIT] = dt_crit
    if prm.fixed_timestep_s > 0.0:
        clock[T_DT] = prm.fixed_timestep_s
    else:
        clock[T_DT] = prm.timestep_safety * dt_crit
    return OK


@njit(cache=True)
def critical_timestep(x, y, r, mass, inertia, c_i, c_j, c_bs, c_brbar, nc, wc_p, nwc, prm):
    """Critical timestep ``min_p min(sqrt(m/k_t), sqrt(I/k_r))`` over stiffness sums [s].

    Every candidate pair counts with its linear stiffness (it may touch before the next
    rebuild); intact bonds add ``kn_bar A_bar + ks_bar A_bar`` and ``kn_bar I_bar``.
    """
    n = len(x)
    kt = np.zeros(n)
    kr = np.zeros(n)
    t = prm.thickness_m
    for c in range(nc):
        i = c_i[c]
        j = c_j[c]
        kn = disk_disk_normal_stiffness(r[i], r[j], prm.emod_pa, t)
        ks = kn * prm.inv_kratio
        ktr = kn + ks
        kri = ks * r[i] * r[i]
        krj = ks * r[j] * r[j]
        if c_bs[c] == BOND_INTACT:
            rbar = c_brbar[c]
            area = 2.0 * rbar * t
            inert = (2.0 / 3.0) * rbar * rbar * rbar * t
            knb = prm.pb_emod_pa / (r[i] + r[j])
            ksb = knb * prm.pb_inv_kratio
            ktr += (knb + ksb) * area
            kri += ksb * area * r[i] * r[i] + knb * inert
            krj += ksb * area * r[j] * r[j] + knb * inert
        kt[i] += ktr
        kt[j] += ktr
        kr[i] += kri
        kr[j] += krj
    kw = 2.0 * t * prm.wall_emod_pa
    for k in range(nwc):
        kt[wc_p[k]] += kw
    # a particle with no neighbour gets the stiffest single contact it could meet
    kfloor = 2.0 * t * max(prm.emod_pa, prm.wall_emod_pa) * (1.0 + prm.inv_kratio)
    dt = np.inf
    for p in range(n):
        k1 = kt[p] if kt[p] > 0.0 else kfloor
        k2 = kr[p] if kr[p] > 0.0 else kfloor * r[p] * r[p]
        dt = min(dt, math.sqrt(mass[p] / k1), math.sqrt(inertia[p] / k2))
    return dt


@njit(inline="always", cache=True)
def velocity_ok(vx, vy, w, vlim2):
    """Speed within the limit and a finite spin (false for NaN, as ``<=`` and ``==`` are)."""
    return vx * vx + vy * vy <= vlim2 and w == w


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def ball_contacts(nc, nev, step, time, dt, x, y, r, vx, vy, w, fx, fy, mz,
                  c_i, c_j, c_fs, c_bs, c_bfn, c_bfs, c_bm, c_bsig, c_bcoh, c_brbar, c_rgap, c_mr,
                  ev_step, ev_time, ev_x, ev_y, ev_i, ev_j, ev_mode, ev_fn, ev_fs, ev_m, prm):
    """Add the ball-ball contact and bond forces of one step to ``fx, fy, mz`` and log the bond
    breaks; returns the event count.

    One call per step loops over all contacts (a scalar-helper-only loop, notes-performance
    §3.7). Full ``fastmath`` here (adding 'nnan'/'ninf') measured within noise of this flag set
    (paired A/B, 10k Morton packing, 2026-12-13), so the NaN semantics are kept.
    """
    t = prm.thickness_m
    inv_t = 1.0 / t
    mu = prm.friction
    emod = prm.emod_pa
    inv_kratio = prm.inv_kratio
    pb_emod = prm.pb_emod_pa
    pb_inv_kratio = prm.pb_inv_kratio
    tanphi = prm.pb_tan_friction
    beta = prm.pb_moment_factor
    mu_roll = prm.rolling_friction
    for c in range(nc):
        i = c_i[c]
        j = c_j[c]
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        d2 = dx * dx + dy * dy
        ri = r[i]
        rj = r[j]
        rsum = ri + rj
        bonded = c_bs[c] == BOND_INTACT
        if not bonded and d2 >= rsum * rsum:
            c_fs[c] = 0.0
            c_mr[c] = 0.0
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
        rmin = ri if ri < rj else rj
        inv_l = 1.0 / rsum
        kn = 2.0 * t * emod * rmin * inv_l
        # an open microcrack (reference gap rgap < 0) touches only once closed by -rgap
        fn, fs, _slip = linear_force(overlap + c_rgap[c], vs * dt, c_fs[c], kn,
                                     kn * inv_kratio, mu)
        c_fs[c] = fs
        fn_tot = fn
        fs_tot = fs
        mom = 0.0
        if mu_roll > 0.0:
            reff = ri * rj * inv_l
            c_mr[c] = rolling_moment(fn, (w[j] - w[i]) * dt, c_mr[c],
                                     kn * inv_kratio * reff * reff, mu_roll * reff)
            mom = c_mr[c]
        if bonded:
            rbar = c_brbar[c]
            inv_rbar = 1.0 / rbar
            area = 2.0 * rbar * t
            inert = (2.0 / 3.0) * rbar * rbar * rbar * t
            knb = pb_emod * inv_l
            bfn, bfs, bm = bond_update(vn * dt, vs * dt, (w[j] - w[i]) * dt,
                                       c_bfn[c], c_bfs[c], c_bm[c],
                                       knb * area, knb * pb_inv_kratio * area, knb * inert)
            # 1/A = 1/(2 R t) and R/I = 3/(2 R^2 t), from one division
            mode = bond_failure(bfn, bfs, bm, 0.5 * inv_rbar * inv_t,
                                1.5 * inv_rbar * inv_rbar * inv_t,
                                c_bsig[c], c_bcoh[c], tanphi, beta)
            if mode != 0:
                if nev < len(ev_step):
                    ev_step[nev] = step
                    ev_time[nev] = time
                    ev_x[nev] = x[i] + li * nx
                    ev_y[nev] = y[i] + li * ny
                    ev_i[nev] = i
                    ev_j[nev] = j
                    ev_mode[nev] = mode
                    ev_fn[nev] = bfn
                    ev_fs[nev] = bfs
                    ev_m[nev] = bm
                nev += 1
                c_bs[c] = mode
                c_bfn[c] = 0.0
                c_bfs[c] = 0.0
                c_bm[c] = 0.0
            else:
                c_bfn[c] = bfn
                c_bfs[c] = bfs
                c_bm[c] = bm
                fn_tot -= bfn
                fs_tot += bfs
                mom += bm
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
def advance(nsteps, x, y, r, mass, inertia, vx, vy, w, rot, fx, fy, mz, fixed,
            c_i, c_j, c_fs, c_bs, c_bfn, c_bfs, c_bm, c_bsig, c_bcoh, c_brbar, c_rgap, c_mr,
            w_x0, w_y0, w_x1, w_y1, w_nx, w_ny, w_vx, w_vy, w_fx, w_fy, w_nc,
            w_servo, w_target, w_area, w_gain, w_vmax, w_active,
            wc_p, wc_w, ref_x, ref_y, ref_wx, ref_wy,
            ev_step, ev_time, ev_x, ev_y, ev_i, ev_j, ev_mode, ev_fn, ev_fs, ev_m,
            wall_hist, counters, clock, prm):
    """Advance the model ``nsteps`` steps (see the module docstring for the formulation).

    Returns
    -------
    status, steps_done : int, int
        ``status`` is OK, NEED_GROW (call again after growing the contact arrays),
        BLOWUP_NAN or BLOWUP_VELOCITY (``counters[C_BAD_PARTICLE]`` names the particle).
    """
    n = len(x)
    nw = len(w_x0)
    t = prm.thickness_m
    alpha = prm.damping
    half_skin2 = 0.25 * prm.skin_m * prm.skin_m
    vlim2 = prm.velocity_limit_m_s * prm.velocity_limit_m_s
    kw = 2.0 * t * prm.wall_emod_pa
    hist_cap = wall_hist.shape[0]
    w_inv_l2 = np.empty(nw)
    # dt/m and dt/I, refreshed whenever dt changes (at rebuilds): no division per particle step
    dt_mass = np.empty(n)
    dt_inertia = np.empty(n)
    dt_scaled = -1.0
    for s in range(max(nsteps, 1)):
        if counters[C_NEED_REBUILD] != 0:
            st = rebuild(x, y, r, mass, inertia,
                         c_i, c_j, c_fs, c_bs, c_bfn, c_bfs, c_bm, c_bsig, c_bcoh, c_brbar, c_rgap, c_mr,
                         w_x0, w_y0, w_x1, w_y1, w_nx, w_ny, w_active, wc_p, wc_w,
                         ref_x, ref_y, ref_wx, ref_wy, counters, clock, prm)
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
            fx[p] = mass[p] * prm.gravity_x
            fy[p] = mass[p] * prm.gravity_y
            mz[p] = 0.0
        for k in range(nw):
            w_fx[k] = 0.0
            w_fy[k] = 0.0
            w_nc[k] = 0
        # ---- ball-ball contacts and bonds
        nev = ball_contacts(counters[C_NCONTACTS], counters[C_NEVENTS], step, time, dt,
                            x, y, r, vx, vy, w, fx, fy, mz,
                            c_i, c_j, c_fs, c_bs, c_bfn, c_bfs, c_bm, c_bsig, c_bcoh, c_brbar,
                            c_rgap, c_mr, ev_step, ev_time, ev_x, ev_y, ev_i, ev_j, ev_mode,
                            ev_fn, ev_fs, ev_m, prm)
        counters[C_NEVENTS] = nev
        # ---- ball-wall contacts (frictionless, one-sided)
        for k in range(nw):
            ex = w_x1[k] - w_x0[k]
            ey = w_y1[k] - w_y0[k]
            w_inv_l2[k] = 1.0 / (ex * ex + ey * ey)
        nwc = counters[C_NWALLCONTACTS]
        for k in range(nwc):
            p = wc_p[k]
            q = wc_w[k]
            ex = w_x1[q] - w_x0[q]
            ey = w_y1[q] - w_y0[q]
            rx = x[p] - w_x0[q]
            ry = y[p] - w_y0[q]
            sproj = (rx * ex + ry * ey) * w_inv_l2[q]
            if sproj < 0.0 or sproj > 1.0:
                continue
            ov = r[p] - (rx * w_nx[q] + ry * w_ny[q])
            if ov <= 0.0:
                continue
            f = kw * ov
            fx[p] += f * w_nx[q]
            fy[p] += f * w_ny[q]
            w_fx[q] -= f * w_nx[q]
            w_fy[q] -= f * w_ny[q]
            w_nc[q] += 1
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
            if w_servo[k] != 0:
                sigma = -(w_fx[k] * w_nx[k] + w_fy[k] * w_ny[k]) / w_area[k]
                ncw = w_nc[k] if w_nc[k] > 0 else 1
                gain = w_gain[k] * w_area[k] / (kw * ncw * dt)
                vn_w = gain * (w_target[k] - sigma)
                if vn_w > w_vmax[k]:
                    vn_w = w_vmax[k]
                elif vn_w < -w_vmax[k]:
                    vn_w = -w_vmax[k]
                w_vx[k] = vn_w * w_nx[k]
                w_vy[k] = vn_w * w_ny[k]
            w_x0[k] += w_vx[k] * dt
            w_y0[k] += w_vy[k] * dt
            w_x1[k] += w_vx[k] * dt
            w_y1[k] += w_vy[k] * dt
            ddx = w_x0[k] - ref_wx[k]
            ddy = w_y0[k] - ref_wy[k]
            nfar += 1 if ddx * ddx + ddy * ddy > half_skin2 else 0
            if s < hist_cap:
                wall_hist[s, k, 0] = w_fx[k]
                wall_hist[s, k, 1] = w_fy[k]
                wall_hist[s, k, 2] = w_x0[k]
                wall_hist[s, k, 3] = w_y0[k]
        clock[T_TIME] = time + dt
        counters[C_STEP] = step + 1
        if nfar > 0:
            counters[C_NEED_REBUILD] = 1
    return OK, nsteps
