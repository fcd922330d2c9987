"""Floater re-seating and the bulk porosity (rocklab.genesis.floaters, packing.bulk_porosity)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rocklab.genesis.floaters import (WallBoundary, apollonius_circles, eliminate_floaters,
                                      neighbour_counts, wall_tangent_circles)
from rocklab.genesis.packing import bulk_porosity, bulk_porosity_circle, clipped_disk_area

R = 0.4e-3


def test_apollonius_circle_of_three_touching_equal_disks():
    # closed form: the inscribed disk of three mutually touching disks of radius R has its
    # centre at their centroid, 2R/sqrt(3) from each centre, so rho = (2/sqrt(3) - 1) R
    angles = np.deg2rad([90.0, 210.0, 330.0])
    xs = (2 * R / math.sqrt(3)) * np.cos(angles)[None, :]
    ys = (2 * R / math.sqrt(3)) * np.sin(angles)[None, :]
    cx, cy, rho = apollonius_circles(xs + 1e-3, ys + 2e-3, np.full((1, 3), R))
    inner = np.nanargmin(np.where(rho > 0, rho, np.inf))
    assert rho[inner] == pytest.approx((2 / math.sqrt(3) - 1) * R, rel=1e-12)
    assert (cx[inner], cy[inner]) == pytest.approx((1e-3, 2e-3), abs=1e-15)


def test_circle_tangent_to_two_disks_and_a_wall():
    # closed form: two disks of radius R at (+-R, R) on the wall y = 0 hold a disk of centre
    # (0, rho) with R^2 + (R - rho)^2 = (R + rho)^2, i.e. rho = R / 4
    xs, ys, rs = np.array([[-R, R]]), np.array([[R, R]]), np.array([[R, R]])
    cx, cy, rho = wall_tangent_circles(xs, ys, rs, (0.0, 1.0, 0.0))
    small = np.nanargmin(np.where(rho > 0, rho, np.inf))
    assert rho[small] == pytest.approx(R / 4, rel=1e-12)
    assert (cx[small], cy[small]) == pytest.approx((0.0, R / 4), abs=1e-15)


def lattice_with_rattler(rattler_radius=0.5 * R):
    """A triangular lattice of touching disks of radius R, one interior disk replaced by a
    smaller loose one (index 0), off the centre of its hole."""
    xs, ys = [], []
    for row in range(7):
        for col in range(7):
            xs.append(2 * R * col + (R if row % 2 else 0.0))
            ys.append(math.sqrt(3) * R * row)
    x, y = np.array(xs) + 2e-3, np.array(ys) + 2e-3
    hole = 3 * 7 + 3
    centre = (x[hole], y[hole])
    keep = np.arange(len(x)) != hole
    x = np.concatenate([[centre[0] + 0.2 * R], x[keep]])
    y = np.concatenate([[centre[1] - 0.1 * R], y[keep]])
    r = np.concatenate([[rattler_radius], np.full(keep.sum(), R)])
    return x, y, r, centre


def test_a_rattler_is_reseated_in_its_hole_touching_all_and_overlapping_none():
    x, y, r, centre = lattice_with_rattler()
    gap = 1e-3 * R
    box = WallBoundary.box(0.0, 0.0, 2e-2, 2e-2)
    assert neighbour_counts(x, y, r, gap)[0] == 0
    x2, y2, r2, rep = eliminate_floaters(x, y, r, gap, box, 0.3 * R, 2 * R)
    # closed form: the hole of a touching triangular lattice holds exactly one disk of radius
    # R at the lattice site, tangent to its six neighbours
    assert r2[0] == pytest.approx(R, rel=1e-9)
    assert (x2[0], y2[0]) == pytest.approx(centre, abs=1e-9 * R)
    surface = np.hypot(x2[1:] - x2[0], y2[1:] - y2[0]) - r2[1:] - r2[0]
    assert surface.min() >= -1e-9 * R
    assert np.count_nonzero(surface <= gap) == 6
    assert rep["n_initial"] >= 1 and rep["n_reseated"] >= 1
    # re-seating only adds zero-gap contacts: no pair overlaps more than before
    assert neighbour_counts(x2, y2, r2, -1e-9 * R).sum() == neighbour_counts(x, y, r, -1e-9 * R).sum()


def test_radius_bounds_and_boundary_are_respected():
    x, y, r, _ = lattice_with_rattler()
    gap = 1e-3 * R
    # the hole needs radius R: with growth capped at 0.8 R the rattler cannot be re-seated
    # and is reported as left
    x2, y2, r2, rep = eliminate_floaters(x, y, r, gap, WallBoundary.box(0.0, 0.0, 2e-2, 2e-2),
                                         0.3 * R, 0.8 * R)
    assert r2[0] == r[0] and x2[0] == x[0]
    assert rep["n_left"] >= 1
    # a box that cuts through the lattice: every re-seated disk stays inside it
    box = WallBoundary.box(x[0] - 5.5 * R, y[0] - 5.5 * R, x[0] + 5.5 * R, y[0] + 5.5 * R)
    x3, y3, r3, _ = eliminate_floaters(x, y, r, gap, box, 0.3 * R, 2 * R)
    moved = (x3 != x) | (y3 != y) | (r3 != r)
    assert moved[0]
    assert np.all(box.clearance(x3[moved], y3[moved]) >= r3[moved] - 1e-9 * R)


def test_clipped_disk_areas_match_closed_forms():
    # half disk, quarter disk, and the circular segment beyond x = 1/2 of a unit disk,
    # acos(1/2) - (1/2) sqrt(3/4); quadrature error below 1e-5 (clipped_disk_area docstring)
    half = clipped_disk_area([0.0], [0.0], [1.0], 0.0, -5.0, 5.0, 5.0)[0]
    quarter = clipped_disk_area([0.0], [0.0], [1.0], 0.0, 0.0, 5.0, 5.0)[0]
    segment = clipped_disk_area([0.0], [0.0], [1.0], 0.5, -5.0, 5.0, 5.0)[0]
    assert half == pytest.approx(math.pi / 2, rel=1e-5)
    assert quarter == pytest.approx(math.pi / 4, rel=1e-5)
    assert segment == pytest.approx(math.acos(0.5) - 0.5 * math.sqrt(0.75), rel=1e-5)
    inside, outside = clipped_disk_area([2.0, 9.0], [2.0, 9.0], [1.0, 1.0], 0.0, 0.0, 5.0, 5.0)
    assert inside == math.pi and outside == 0.0


@pytest.mark.parametrize("margin_radii", [0.0, 3.0, 4.0])
def test_bulk_porosity_of_a_square_lattice(margin_radii):
    # touching equal disks on a square lattice: porosity 1 - pi/4, also in a window that cuts
    # every edge disk through its centre (margin 3 R)
    n = 20
    ix, iy = np.meshgrid(np.arange(n), np.arange(n))
    x = (2 * ix.ravel() + 1) * R
    y = (2 * iy.ravel() + 1) * R
    r = np.full(n * n, R)
    side = 2 * n * R
    assert bulk_porosity(x, y, r, side, side, margin_radii * R) == pytest.approx(
        1 - math.pi / 4, rel=1e-6)


def test_bulk_porosity_circle_of_a_lens():
    # one disk of radius R at sqrt(2) R from the centre of a window of radius R: their lens has
    # the area (pi/2 - 1) R^2 (two quarter circles minus the square between the centres)
    por = bulk_porosity_circle([math.sqrt(2) * R], [0.0], [R], 0.0, 0.0, R)
    assert por == pytest.approx(1 - (math.pi / 2 - 1) / math.pi, rel=1e-12)
    inside = bulk_porosity_circle([0.1 * R], [0.0], [0.5 * R], 0.0, 0.0, R)
    assert inside == pytest.approx(0.75, rel=1e-12)


def test_a_floater_no_disk_fits_is_removed_and_nothing_else():
    from rocklab.genesis.floaters import remove_or_reseat_floaters

    x, y, r, _ = lattice_with_rattler()
    gap = 1e-3 * R
    box = WallBoundary.box(0.0, 0.0, 2e-2, 2e-2)
    # the hole needs radius R; with 0.8 R allowed the rattler is removed (it carries no force);
    # the lattice's own floaters (corner disks with two neighbours, far from walls) too
    before = neighbour_counts(x, y, r, gap) + box.wall_contacts(x, y, r, gap) < 3
    x2, y2, r2, rep = remove_or_reseat_floaters(x, y, r, gap, box, 0.3 * R, 0.8 * R)
    assert rep["n_left"] == 0 and rep["n_removed"] >= 1
    kept = {(a, b) for a, b in zip(x2, y2)}
    assert (x[0], y[0]) not in kept
    # every disk that was no floater is still there, unmoved
    for a, b in zip(x[~before], y[~before]):
        assert (a, b) in kept
    assert np.all(neighbour_counts(x2, y2, r2, gap) + box.wall_contacts(x2, y2, r2, gap) >= 3)
