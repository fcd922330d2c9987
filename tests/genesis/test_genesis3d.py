"""3D genesis (issue 31 item 2): sphere specimens packed in a box or a faceted cylindrical vessel,
servoed to the installation stress, with their bondable pairs and bulk porosity."""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from rocklab.genesis import packing3d as P3
from rocklab.genesis.specimen3d import Specimen3, Specimen3Spec, generate_specimen3


# ---- the spec --------------------------------------------------------------------------------
def test_the_spec_takes_each_shapes_sizes_with_the_isrm_defaults():
    assert Specimen3Spec(shape="cylinder", diameter_mm=20).sizes_mm() == (20, 40)  # L/D 2
    assert Specimen3Spec(shape="disk3d", diameter_mm=20).sizes_mm() == (20, 10)  # t = D/2
    assert Specimen3Spec(shape="prism", width_mm=5, depth_mm=6, length_mm=9).sizes_mm() == \
        (5, 6, 9)


@pytest.mark.parametrize("fields, message", [
    ({"shape": "cylinder"}, "a cylinder needs diameter_mm"),
    ({"shape": "prism", "width_mm": 5, "length_mm": 9}, "a prism needs depth_mm"),
    ({"shape": "cylinder", "diameter_mm": 10, "width_mm": 5}, "a cylinder has no width_mm"),
    ({"shape": "disk3d", "diameter_mm": 10, "length_mm": 5}, "a disk3d has no length_mm"),
    ({"shape": "cylinder", "diameter_mm": 2.0}, "specimen too small"),
    ({"shape": "sphere", "diameter_mm": 10}, "shape"),
    ({"shape": "cylinder", "diameter_mm": 10, "porosity": 1.2}, "porosity"),
])
def test_a_bad_spec_names_its_field(fields, message):
    with pytest.raises(ValidationError, match=message):
        Specimen3Spec(**fields)


def test_the_cache_key_follows_every_field():
    a = Specimen3Spec(shape="cylinder", diameter_mm=10)
    assert a.key() == Specimen3Spec(shape="cylinder", diameter_mm=10).key()
    assert a.key() != Specimen3Spec(shape="cylinder", diameter_mm=10, seed=2).key()
    assert a.key() != Specimen3Spec(shape="cylinder", diameter_mm=10, length_mm=25).key()


# ---- the pieces ------------------------------------------------------------------------------
def test_radii_fill_the_solid_volume_within_one_sphere():
    rng = np.random.default_rng(3)
    target = 1e-7  # m^3
    r = P3.draw_radii3(rng, target, 3e-4, 5e-4)
    vol = 4.0 / 3.0 * math.pi * r**3
    assert r.min() >= 3e-4 and r.max() <= 5e-4
    assert target <= vol.sum() < target + vol.max()


def test_the_porosity_of_a_simple_cubic_lattice_is_one_minus_pi_over_six():
    # closed form: equal spheres touching on a cubic lattice fill pi/6 of space
    r = 0.5e-3
    g = (np.arange(12) + 0.5) * 2 * r
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, g, indexing="ij"))
    radius = np.full(x.shape, r)
    box = 1.0 - P3.bulk_porosity3(x, y, z, radius, "box", (24 * r, 24 * r, 24 * r), 4 * r)
    assert box == pytest.approx(math.pi / 6, abs=0.004)  # sampling sd ~0.001
    # the prism window of the same lattice (axis through (a, a))
    cyl = 1.0 - P3.bulk_porosity3(x, y, z, radius, "prism", (12 * r, 24 * r), 4 * r)
    assert cyl == pytest.approx(math.pi / 6, abs=0.01)


def test_morton_order_is_a_permutation_that_keeps_neighbours_close():
    rng = np.random.default_rng(0)
    pts = rng.random((4000, 3))
    order = P3.morton_order3(pts[:, 0], pts[:, 1], pts[:, 2], 0.05)
    assert sorted(order) == list(range(4000))
    step = np.linalg.norm(np.diff(pts[order], axis=0), axis=1)
    shuffled = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.median(step) < 0.25 * np.median(shuffled)


def test_bondable_pairs_are_exactly_the_pairs_within_the_gap():
    rng = np.random.default_rng(5)
    x, y, z = rng.random((3, 300)) * 5e-3
    r = rng.uniform(2e-4, 4e-4, 300)
    gap = 1e-4
    pairs = P3.bondable_pairs3(x, y, z, r, gap)
    c = np.column_stack([x, y, z])
    d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2) - r[:, None] - r[None, :]
    i, j = np.nonzero(np.triu(d < gap, k=1))
    assert [tuple(p) for p in pairs] == sorted(zip(i.tolist(), j.tolist()))


# ---- generated specimens ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def packed():
    specs = {"prism": Specimen3Spec(shape="prism", width_mm=5, depth_mm=5, length_mm=8),
             "cylinder": Specimen3Spec(shape="cylinder", diameter_mm=6, length_mm=10)}
    return {k: generate_specimen3(s) for k, s in specs.items()}


@pytest.mark.slow
@pytest.mark.parametrize("shape", ["prism", "cylinder"])
def test_a_packed_specimen_is_servoed_dense_and_inside_its_vessel(packed, shape):
    s = packed[shape]
    info = s.info
    # the servo reached sigma_0 = 0.1 MPa within its 3 % on the mean of the walls
    assert info["servo_converged"]
    assert info["wall_stresses_pa"][0] == pytest.approx(1e5, rel=0.03)
    # random close packing of frictionless spheres: porosity ~0.36 (equal spheres 0.36-0.37,
    # Scott & Kilgour 1969); 0.358 and 0.356 measured here
    assert 0.33 < info["porosity"] < 0.40
    # overlaps at 0.1 MPa with E 20 GPa are micro-strains of the radius
    i, j = P3.bondable_pairs3(s.x, s.y, s.z, s.radius, 0.0).T
    c = s.spheres()[:, :3]
    overlap = s.radius[i] + s.radius[j] - np.linalg.norm(c[j] - c[i], axis=1)
    assert overlap.max() < 1e-3 * s.radius.min()
    tol = 1e-3 * s.radius.min()
    if shape == "prism":
        w, d, h = s.size_m
        for v, ext in ((s.x, w), (s.y, d), (s.z, h)):
            assert np.all(v - s.radius > -tol) and np.all(v + s.radius < ext + tol)
    else:
        diameter, length = s.size_m
        a = 0.5 * diameter  # the facets' mean apothem: the axis is at (a, a)
        near, far = info["vessel_apothem_range_m"]
        assert near < a < far < 1.05 * near  # each facet servoed on its own
        rho = np.hypot(s.x - a, s.y - a)
        # inside the farthest facet's circle through the polygon's corners
        assert np.all(rho + s.radius < far / math.cos(math.pi / P3.FACETS) + tol)
        # and filled out to the nearest facet's inscribed circle
        assert np.max(rho + s.radius) > near - 0.5 * s.radius.min()
        assert np.all(s.z - s.radius > -tol) and np.all(s.z + s.radius < length + tol)
        # the servoed vessel, not the nominal one: the radii fill (1 - 0.38) of the nominal
        # volume, and the walls' layering keeps the vessel's own porosity near 0.42, so the
        # vessel grows by ~(0.62 / 0.58)^(1/3) - 1 = 2 % on each axis (measured +2.1 % on D)
        assert diameter == pytest.approx(6e-3, rel=0.04) and length == pytest.approx(1e-2, rel=0.04)
    # every bondable pair is within the installation gap
    gap = info["installation_gap_m"]
    assert gap == pytest.approx(1e-3 * float(np.mean(s.radius)))
    assert len(s.bond_pairs) == info["n_bond_pairs"] > 2 * len(s.x)
    bi, bj = s.bond_pairs.T
    assert np.all(np.linalg.norm(c[bj] - c[bi], axis=1) - s.radius[bi] - s.radius[bj] < gap)


@pytest.mark.slow
def test_a_specimen_is_saved_and_read_back_whole_and_the_seed_decides_it(packed, tmp_path):
    s = packed["cylinder"]
    s.save(tmp_path / "c.h5")
    back = Specimen3.load(tmp_path / "c.h5")
    assert back.spec == s.spec and back.size_m == s.size_m and back.info == s.info
    for name in ("x", "y", "z", "radius", "bond_pairs"):
        assert np.array_equal(getattr(back, name), getattr(s, name))
    # the same spec and seed give the same packing to the last bit; another seed another one
    again = generate_specimen3(packed["prism"].spec)
    assert np.array_equal(again.spheres(), packed["prism"].spheres())
    assert np.array_equal(again.bond_pairs, packed["prism"].bond_pairs)
    other = generate_specimen3(s.spec.model_copy(update={"seed": 2}))
    assert other.n_particles != s.n_particles or not np.array_equal(other.x, s.x)
