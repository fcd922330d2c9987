"""Floater elimination by exact re-seating (material genesis, P&C 2004 §3.1 step 3).

A floater is a particle with fewer than three neighbours within the installation gap, so it
would get fewer than three bonds. Potyondy & Cundall (2004) eliminate floaters by enlarging
them and cycling until they touch three neighbours. In a frictionless packing at a small
installation stress that loop does not converge here: every dynamic step at sigma_0 frees other
particles (measured on 20 x 10 mm, seed 1: 36 floaters -> 7 at best -> 25-43 over 12-30 passes,
see :mod:`rocklab.genesis.packing`).

This module does the same thing geometrically and without dynamics. Each floater is replaced by
a disk in its own cage that is tangent to three neighbouring disks and overlaps nothing: a
vertex of the additively weighted Voronoi diagram (the circle of Apollonius of the three). For
three disks ``(x_k, y_k, R_k)`` the centre ``(x, y)`` and radius ``rho`` solve

    (x - x_k)^2 + (y - y_k)^2 = (rho + R_k)^2,    k = 1, 2, 3;

subtracting the first equation from the other two leaves a linear system for ``(x, y)`` in terms
of ``rho``, and the first equation then gives a quadratic in ``rho`` (Coxeter, *Amer. Math.
Monthly* 75 (1968) 5-15, "The problem of Apollonius").

The new contacts have zero overlap, so they carry no force: the stress the servo installed and
the forces of every other contact are unchanged, and nothing needs to be cycled afterwards.
Admissible disks overlap no particle, stay inside the boundary, have a radius within
``[r_low, r_high]`` and overlap the floater's old disk (so it stays in its cage). Among them
one that does not shrink the floater is preferred (P&C enlarge floaters; the solid fraction
does not drop), then one that keeps most of the floater's current contacts, then the one that
moves its centre least, which keeps the cascade (a neighbour losing its contact with the moved
floater) small. Passes repeat until no floater is left or none can be re-seated.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class WallBoundary:
    """The inside of a vessel of straight walls: the intersection of the half-planes
    ``n . c >= d`` of its ``lines`` ``(n_x, n_y, d)`` (unit normals pointing inside, m)."""

    lines: tuple[tuple[float, float, float], ...]

    @classmethod
    def box(cls, x0: float, y0: float, x1: float, y1: float) -> "WallBoundary":
        """The rectangle ``[x0, x1] x [y0, y1]`` (m)."""
        return cls(((0.0, 1.0, y0), (0.0, -1.0, -y1), (1.0, 0.0, x0), (-1.0, 0.0, -x1)))

    @classmethod
    def from_walls(cls, walls, shift_x: float = 0.0, shift_y: float = 0.0) -> "WallBoundary":
        """The lines of ``walls`` (a :class:`rocklab.engine.state.Walls`), in coordinates
        shifted by ``(-shift_x, -shift_y)``."""
        return cls(tuple((float(nx), float(ny), float(nx * (x - shift_x) + ny * (y - shift_y)))
                         for nx, ny, x, y in zip(walls.nx, walls.ny, walls.x0, walls.y0)))

    def clearance(self, cx: np.ndarray, cy: np.ndarray) -> np.ndarray:
        """Distance from points to the nearest wall, negative outside [m]."""
        cx, cy = np.asarray(cx, float), np.asarray(cy, float)
        with np.errstate(invalid="ignore"):  # NaN candidates stay NaN (and are dropped)
            return np.min([nx * cx + ny * cy - d for nx, ny, d in self.lines], axis=0)

    def wall_contacts(self, x, y, r, gap_m: float) -> np.ndarray:
        """Number of walls within ``gap_m`` of each disk (the vessel's contacts)."""
        x, y, r = (np.asarray(v, float) for v in (x, y, r))
        cnt = np.zeros(len(x), dtype=np.int64)
        for nx, ny, d in self.lines:
            cnt += (nx * x + ny * y - d - r <= gap_m)
        return cnt


def bondable_pairs(x, y, r, gap_m: float) -> np.ndarray:
    """Pairs (i < j) whose gap ``d - R_i - R_j`` is at most ``gap_m``, sorted."""
    tree = cKDTree(np.column_stack([x, y]))
    cand = tree.query_pairs(2 * float(r.max()) + gap_m, output_type="ndarray")
    if len(cand) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    i, j = cand[:, 0], cand[:, 1]
    d = np.hypot(x[j] - x[i], y[j] - y[i])
    sel = d - r[i] - r[j] <= gap_m
    pairs = np.sort(cand[sel], axis=1).astype(np.int64)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    return pairs[order]


def neighbour_counts(x, y, r, gap_m: float) -> np.ndarray:
    """Number of particles within ``gap_m`` (surface to surface) of each particle."""
    return np.bincount(bondable_pairs(x, y, r, gap_m).ravel(), minlength=len(x))


def vessel_contacts(x, y, r, gap_m: float, boundary: WallBoundary) -> np.ndarray:
    """Contacts of each particle within ``gap_m`` in the vessel: disks and walls."""
    return neighbour_counts(x, y, r, gap_m) + boundary.wall_contacts(x, y, r, gap_m)


def _points_at_roots(qa, qb, qc, px, tx, py, ty):
    """Both roots ``s`` of ``qa s^2 + qb s + qc = 0`` (the numerically stable pair; NaN where
    complex) and the points ``(px + tx s, py + ty s)``, each of shape (2 m,)."""
    disc = np.sqrt(qb**2 - 4 * qa * qc)
    qq = -0.5 * (qb + np.copysign(disc, qb))
    s = np.concatenate([qq / qa, qc / qq])
    return (s, np.concatenate([px, px]) + np.concatenate([tx, tx]) * s,
            np.concatenate([py, py]) + np.concatenate([ty, ty]) * s)


def apollonius_circles(xs: np.ndarray, ys: np.ndarray, rs: np.ndarray) -> tuple[np.ndarray, ...]:
    """Circles externally tangent to each triple of circles (both roots of the quadratic).

    Parameters
    ----------
    xs, ys, rs : ndarray, shape (m, 3)
        Centres and radii of ``m`` triples [m].

    Returns
    -------
    cx, cy, rho : ndarray, shape (2 m,)
        Centre and radius of the candidate circles; NaN where a root is complex or the centres
        are collinear. Negative ``rho`` are internally tangent solutions (callers drop them).
    """
    x1, y1, r1 = xs[:, 0], ys[:, 0], rs[:, 0]
    a11, a12, c1 = 2 * (xs[:, 1] - x1), 2 * (ys[:, 1] - y1), 2 * (rs[:, 1] - r1)
    a21, a22, c2 = 2 * (xs[:, 2] - x1), 2 * (ys[:, 2] - y1), 2 * (rs[:, 2] - r1)
    s1 = x1**2 + y1**2 - r1**2
    b1 = xs[:, 1]**2 + ys[:, 1]**2 - rs[:, 1]**2 - s1
    b2 = xs[:, 2]**2 + ys[:, 2]**2 - rs[:, 2]**2 - s1
    det = a11 * a22 - a12 * a21
    with np.errstate(divide="ignore", invalid="ignore"):
        # x = p0 + p1 rho, y = q0 + q1 rho from the two linear equations
        p0 = (b1 * a22 - b2 * a12) / det
        p1 = (-c1 * a22 + c2 * a12) / det
        q0 = (a11 * b2 - a21 * b1) / det
        q1 = (-a11 * c2 + a21 * c1) / det
        u0, v0 = p0 - x1, q0 - y1
        qa = p1**2 + q1**2 - 1.0
        qb = 2 * (p1 * u0 + q1 * v0 - r1)
        qc = u0**2 + v0**2 - r1**2
        rho, cx, cy = _points_at_roots(qa, qb, qc, p0, p1, q0, q1)
    return cx, cy, rho


def wall_tangent_circles(xs: np.ndarray, ys: np.ndarray, rs: np.ndarray,
                         line: tuple[float, float, float]) -> tuple[np.ndarray, ...]:
    """Circles externally tangent to each pair of circles and inside-tangent to a wall.

    The wall ``n . c = d`` (unit normal ``n`` pointing inside) fixes ``rho = n . c - d``; the
    difference of the two circle equations is then a line ``alpha x + beta y = gamma`` for the
    centre, and the first circle equation a quadratic in the distance ``s`` along it.

    Parameters
    ----------
    xs, ys, rs : ndarray, shape (m, 2)
        Centres and radii of ``m`` pairs [m].
    line : (n_x, n_y, d)
        The wall.

    Returns
    -------
    cx, cy, rho : ndarray, shape (2 m,)
        As :func:`apollonius_circles`.
    """
    nx, ny, d = line
    xa, ya, ra = xs[:, 0], ys[:, 0], rs[:, 0]
    xb, yb, rb = xs[:, 1], ys[:, 1], rs[:, 1]
    alpha = 2 * (xb - xa) + 2 * (rb - ra) * nx
    beta = 2 * (yb - ya) + 2 * (rb - ra) * ny
    gamma = (xb**2 + yb**2 - rb**2) - (xa**2 + ya**2 - ra**2) + 2 * (rb - ra) * d
    with np.errstate(divide="ignore", invalid="ignore"):
        norm2 = alpha**2 + beta**2
        px, py = gamma * alpha / norm2, gamma * beta / norm2
        tx, ty = -beta / np.sqrt(norm2), alpha / np.sqrt(norm2)
        k0 = nx * px + ny * py - d + ra
        k1 = nx * tx + ny * ty
        ux, uy = px - xa, py - ya
        qa = 1.0 - k1**2
        qb = 2 * (tx * ux + ty * uy - k0 * k1)
        qc = ux**2 + uy**2 - k0**2
        _, cx, cy = _points_at_roots(qa, qb, qc, px, tx, py, ty)
    return cx, cy, nx * cx + ny * cy - d


def eliminate_floaters(x, y, r, gap_m: float, boundary, r_low: float, r_high: float,
                       max_passes: int = 20) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """Re-seat every floater on a disk tangent to three neighbours (module docstring).

    Contacts with the boundary's walls count, as they do in PFC's vessel (P&C 2004 §3.1: the
    floaters are eliminated before the vessel is removed); a floater next to a wall may be
    re-seated tangent to it and two disks.

    Parameters
    ----------
    x, y, r : ndarray, shape (n,)
        Centres and radii [m]; not modified.
    gap_m : float
        Installation gap: neighbours closer than this (surface to surface) count [m].
    boundary : WallBoundary
        Region the re-seated disks must stay inside, and its walls.
    r_low, r_high : float
        Admissible radius range of a re-seated disk [m].

    Returns
    -------
    x, y, r : ndarray
        The new centres and radii (copies).
    report : dict
        ``n_initial``, ``n_reseated`` (re-seatings over all passes), ``n_left``, ``passes``,
        ``radius_change_max`` (largest relative radius change), ``solid_area_change``
        (relative change of the total disk area).
    """
    x, y, r = np.array(x, float), np.array(y, float), np.array(r, float)
    area0 = float(np.sum(r**2))
    reach = 4.0 * max(float(r.max()), r_high) + gap_m
    tol = 1e-9 * float(r.mean())

    count = vessel_contacts(x, y, r, gap_m, boundary)
    n_initial = int(np.count_nonzero(count < 3))
    n_reseated, passes, change_max = 0, 0, 0.0
    for passes in range(1, max_passes + 1):
        # the tree holds the centres at the start of the pass; disks re-seated during the pass
        # are checked directly, wherever they went
        tree = cKDTree(np.column_stack([x, y]))
        reseated: list[int] = []
        moved = 0
        for p in np.flatnonzero(count < 3):
            found = set(tree.query_ball_point((x[p], y[p]), reach)) | set(reseated)
            found.discard(p)
            near = np.array(sorted(found), dtype=np.int64)
            if len(near):
                near = near[np.hypot(x[near] - x[p], y[near] - y[p]) <= reach]
            if len(near) < 2:
                continue
            gaps = np.hypot(x[near] - x[p], y[near] - y[p]) - r[near] - r[p]
            cage = near[np.argsort(gaps)[:8]]
            touching = near[gaps <= gap_m]
            cands = []
            if len(cage) >= 3:
                idx = cage[np.array(list(combinations(range(len(cage)), 3)))]
                cx, cy, rho = apollonius_circles(x[idx], y[idx], r[idx])
                cands.append((cx, cy, rho, np.concatenate([idx, idx])))
            pairs = cage[np.array(list(combinations(range(len(cage)), 2)))]
            for line in boundary.lines:
                if line[0] * x[p] + line[1] * y[p] - line[2] - r[p] > 2 * r_high:
                    continue
                cx, cy, rho = wall_tangent_circles(x[pairs], y[pairs], r[pairs], line)
                cands.append((cx, cy, rho, np.concatenate([pairs, pairs])))
            if not cands:
                continue
            cx, cy, rho = (np.concatenate([c[k] for c in cands]) for k in range(3))
            kept = np.concatenate([np.isin(c[3], touching).sum(axis=1) for c in cands])
            ok = np.isfinite(rho) & (rho >= r_low) & (rho <= r_high)
            ok &= boundary.clearance(cx, cy) >= rho - tol
            # the new disk must overlap the old one (it stays in the floater's cage), which
            # also keeps every disk it could overlap within ``reach`` of the old centre
            ok &= np.hypot(cx - x[p], cy - y[p]) < r[p] + rho
            if ok.any():
                surface = (np.hypot(cx[ok, None] - x[near][None, :],
                                    cy[ok, None] - y[near][None, :])
                           - r[near][None, :] - rho[ok, None])
                ok[ok] = np.all(surface >= -tol, axis=1)
            if not ok.any():
                continue
            cx, cy, rho, kept = cx[ok], cy[ok], rho[ok], kept[ok]
            shift = np.hypot(cx - x[p], cy - y[p])
            # grow rather than shrink (the floater had room in its cage, and P&C enlarge
            # floaters), then keep its contacts, then move it least
            shrinks = rho < r[p] * (1.0 - 1e-9)
            best = np.lexsort((shift, -kept, shrinks))[0]
            change_max = max(change_max, abs(rho[best] / r[p] - 1.0))
            x[p], y[p], r[p] = cx[best], cy[best], rho[best]
            reseated.append(int(p))
            moved += 1
        n_reseated += moved
        count = vessel_contacts(x, y, r, gap_m, boundary)
        if moved == 0 or not np.any(count < 3):
            break
    report = {
        "n_initial": n_initial, "n_reseated": n_reseated,
        "n_left": int(np.count_nonzero(count < 3)), "passes": passes,
        "radius_change_max": float(change_max),
        "solid_area_change": float(np.sum(r**2)) / area0 - 1.0,
    }
    return x, y, r, report


def remove_or_reseat_floaters(x, y, r, gap_m: float, boundary: WallBoundary, r_low: float,
                              r_high: float, max_rounds: int = 5):
    """:func:`eliminate_floaters`, then remove the floaters no admissible disk fits (their
    cage is narrower than ``r_low`` or wider than ``r_high`` allows) and re-seat again, for
    the neighbours such a removal leaves short. A floater carries no force, so removing one
    leaves the installed stress as it was.

    Returns
    -------
    x, y, r : ndarray
        The kept particles, in their original order.
    report : dict
        That of the first :func:`eliminate_floaters` call, with ``n_reseated`` summed over the
        rounds, ``n_removed`` and ``n_left`` (after the last round).
    """
    x, y, r, report = eliminate_floaters(x, y, r, gap_m, boundary, r_low, r_high)
    report["n_removed"] = 0
    for _ in range(max_rounds):
        if report["n_left"] == 0:
            break
        short = vessel_contacts(x, y, r, gap_m, boundary) < 3
        report["n_removed"] += int(short.sum())
        x, y, r = x[~short], y[~short], r[~short]
        x, y, r, again = eliminate_floaters(x, y, r, gap_m, boundary, r_low, r_high)
        report["n_reseated"] += again["n_reseated"]
        report["n_left"] = again["n_left"]
    return x, y, r, report
