"""Material genesis, the specimen cache, and rejection of bad input (issue 2, item 4).

Specimens are small (10 x 20 mm, R_min 0.3 mm, ~330 disks; a 12 mm disk) to keep the run short.
"""
from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

import rocklab.genesis.specimen as specimen_mod
from rocklab.engine.model import EngineInstability, Model, ParameterError, validate_material
from rocklab.contact.law import ContactMaterial
from rocklab.contact.parallel_bond import material_si
from rocklab.engine.state import Particles, RunControl, Walls
from rocklab.genesis.packing import Genesis, pack_box, pack_disk, pack_rectangle
from rocklab.genesis.specimen import SpecimenSpec, generate_specimen, get_specimen

RECT = dict(length_mm=20.0, width_mm=10.0, r_min_mm=0.3)

STRESS_RTOL = 0.05  # issue 2: installation stress within 5 % (genesis servoes to 3 %)
# issue 2: target porosity within 0.5 %, read as half a percentage point (16 % +- 0.5 %); the
# same tolerance genesis warns at (specimen.POROSITY_TOLERANCE)
POROSITY_ABS_TOL = 0.005
# overlaps of a frictionless packing at 0.1 MPa with E_pack 20 GPa are about 5e-5 R (measured);
# re-seating adds only zero-overlap contacts, so nothing may exceed a few times that
MAX_PACKING_OVERLAP = 2e-4


def max_overlap(s) -> float:
    from scipy.spatial import cKDTree

    pairs = cKDTree(np.column_stack([s.x, s.y])).query_pairs(2 * s.radius.max(),
                                                             output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    return float(np.max(s.radius[i] + s.radius[j] - np.hypot(s.x[j] - s.x[i], s.y[j] - s.y[i])))


@pytest.fixture(scope="module")
def spec1() -> SpecimenSpec:
    return SpecimenSpec(**RECT, seed=1)


@pytest.fixture(scope="module")
def specimen1(spec1):
    return generate_specimen(spec1)


def test_same_seed_gives_bit_identical_specimens(spec1, specimen1):
    again = generate_specimen(spec1)
    for name in ("x", "y", "radius", "bond_pairs"):
        assert np.array_equal(getattr(specimen1, name), getattr(again, name)), name
    assert again.width_m == specimen1.width_m and again.height_m == specimen1.height_m
    assert again.info == specimen1.info


def test_different_seeds_give_different_specimens(specimen1):
    other = generate_specimen(SpecimenSpec(**RECT, seed=2))
    assert other.spec.key() != specimen1.spec.key()
    same_shape = other.x.shape == specimen1.x.shape
    assert not (same_shape and np.array_equal(other.x, specimen1.x))
    assert not np.array_equal(np.sort(other.radius)[:300], np.sort(specimen1.radius)[:300])


def test_installation_stress(spec1, specimen1):
    target = spec1.installation_stress_mpa * 1e6
    stresses = np.asarray(specimen1.info["wall_stresses_pa"])
    assert stresses.shape == (4,)
    # the installation stress is the mean wall stress (PFC's material pressure): within 5 %
    # (issue 2); each wall within 12 %, the stress anisotropy a frictionless packing keeps at
    # 0.1 MPa (measured 5–9 % on this specimen, while the walls creep by micrometres)
    assert abs(np.mean(stresses) - target) <= STRESS_RTOL * target, stresses
    assert np.all(np.abs(stresses - target) <= 0.12 * target), stresses


@pytest.fixture(scope="module")
def specimens_40x20():
    # 40 x 20 mm (about 1,300 disks): a bulk window big enough that its sampling scatter
    # (seed to seed about 0.001 here, 0.003 on 20 x 10 mm) is well inside the tolerance
    return [generate_specimen(SpecimenSpec(length_mm=40.0, width_mm=20.0, r_min_mm=0.3,
                                           seed=seed)) for seed in (1, 2, 3)]


@pytest.mark.slow
def test_bulk_porosity_reaches_the_target(specimens_40x20):
    for s in specimens_40x20:
        info = s.info
        assert abs(info["porosity"] - s.spec.porosity) <= POROSITY_ABS_TOL, info["porosity"]
        assert info["porosity_target_met"] is True
        # the whole-vessel porosity includes the looser layer against the flat walls
        solid = float(np.sum(math.pi * s.radius**2))
        assert info["vessel_porosity"] == pytest.approx(1 - solid / (s.width_m * s.height_m),
                                                        rel=1e-12)
        assert info["vessel_porosity"] > info["porosity"] + 0.003


def test_no_floaters_and_installation_stress_kept(specimens_40x20):
    for s in specimens_40x20:
        info = s.info
        n = s.n_particles
        coord = np.bincount(s.bond_pairs[:, 0], minlength=n) + np.bincount(s.bond_pairs[:, 1],
                                                                           minlength=n)
        # PFC's criterion (N_f = 3 contacts, vessel walls included): none is left, although the
        # packing had some (the 6-8 % rattlers of a frictionless packing at sigma_0)
        gap = info["installation_gap_m"]
        walls = ((s.x - s.radius <= gap).astype(int) + (s.x + s.radius >= s.width_m - gap)
                 + (s.y - s.radius <= gap) + (s.y + s.radius >= s.height_m - gap))
        assert info["n_floaters_packed"] > 0.04 * n
        assert info["n_floaters"] == 0 and np.all(coord + walls >= 3)
        # particles with two bonds all sit on the vessel walls (free surface after removal)
        assert np.all(walls[coord < 3] >= 1)
        assert info["n_surface_below_three_bonds"] == int(np.count_nonzero(coord < 3))
        # re-seated floaters keep the radius range of the spec
        assert np.all(s.radius >= s.spec.r_min_mm * 1e-3 * (1 - 1e-9))
        assert np.all(s.radius <= s.spec.r_min_mm * s.spec.r_ratio * 1e-3 * (1 + 1e-9))
        target = s.spec.installation_stress_mpa * 1e6
        assert abs(np.mean(info["wall_stresses_pa"]) - target) <= STRESS_RTOL * target
        assert max_overlap(s) <= MAX_PACKING_OVERLAP * np.mean(s.radius)


def test_an_unreachable_porosity_warns_and_says_what_was_reached():
    from rocklab.genesis.specimen import GenesisWarning

    with pytest.warns(GenesisWarning, match="'porosity' = 0.24"):
        s = generate_specimen(SpecimenSpec(**RECT, porosity=0.24, seed=1))
    assert s.info["porosity_target_met"] is False
    assert s.info["porosity"] < 0.2


def test_particles_inside_the_vessel(specimen1):
    s = specimen1
    assert np.all(s.radius >= s.spec.r_min_mm * 1e-3 * (1 - 1e-12))
    assert np.all(s.radius <= s.spec.r_min_mm * s.spec.r_ratio * 1e-3 * (1 + 1e-12))
    # walls are soft (overlap ~ 1e-4 R at 0.1 MPa): allow 1 % of R_min
    tol = 0.01 * s.spec.r_min_mm * 1e-3
    assert np.all(s.x - s.radius >= -tol) and np.all(s.x + s.radius <= s.width_m + tol)
    assert np.all(s.y - s.radius >= -tol) and np.all(s.y + s.radius <= s.height_m + tol)


def test_bond_pairs_are_the_close_pairs(specimen1):
    s = specimen1
    i, j = s.bond_pairs[:, 0], s.bond_pairs[:, 1]
    assert np.all(i < j)
    gap = np.hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]) - s.radius[i] - s.radius[j]
    assert np.all(gap <= s.info["installation_gap_m"])
    assert s.info["n_bond_pairs"] == len(s.bond_pairs)


def test_cache_returns_the_same_specimen_without_regenerating(monkeypatch, tmp_path):
    monkeypatch.setenv("ROCKLAB_CACHE_DIR", str(tmp_path))
    spec = SpecimenSpec(**RECT, seed=3)
    first = get_specimen(spec)
    path = tmp_path / "specimens" / f"{spec.key()}.h5"
    assert path.exists()

    def must_not_run(_spec):
        raise AssertionError("generate_specimen called although the specimen is cached")

    monkeypatch.setattr(specimen_mod, "generate_specimen", must_not_run)
    second = get_specimen(spec)
    for name in ("x", "y", "radius", "bond_pairs"):
        assert np.array_equal(getattr(first, name), getattr(second, name)), name
    assert second.spec == spec
    assert (second.width_m, second.height_m) == (first.width_m, first.height_m)
    assert second.info == first.info


def _generate_once_counted(spec, log_path, out_path):
    # a forked process: count this process's geneses in log_path, keep the specimen's x
    original = specimen_mod.generate_specimen

    def counted(s):
        with open(log_path, "a") as f:
            f.write(f"{os.getpid()}\n")
        time.sleep(0.5)  # widen the race: the other process asks while this one generates
        return original(s)

    specimen_mod.generate_specimen = counted
    np.save(out_path, get_specimen(spec).x)


def test_two_processes_asking_for_one_uncached_specimen_generate_it_once(monkeypatch, tmp_path):
    import multiprocessing as mp

    monkeypatch.setenv("ROCKLAB_CACHE_DIR", str(tmp_path))
    spec = SpecimenSpec(**RECT, seed=11)
    log = tmp_path / "geneses.log"
    ctx = mp.get_context("fork")
    procs = [ctx.Process(target=_generate_once_counted, args=(spec, log, tmp_path / f"x{k}.npy"))
             for k in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
        assert p.exitcode == 0
    assert len(log.read_text().split()) == 1  # one genesis; the other process read the file
    assert np.array_equal(np.load(tmp_path / "x0.npy"), np.load(tmp_path / "x1.npy"))
    assert not list((tmp_path / "specimens").glob("*.tmp"))


def test_cache_key_covers_the_code_that_generates_the_specimen(monkeypatch):
    # a cache filled by other genesis/engine code (or on another CPU) must not be read back
    spec = SpecimenSpec(**RECT, seed=3)
    key = spec.key()
    assert key == SpecimenSpec(**RECT, seed=3).key()
    monkeypatch.setattr(specimen_mod, "genesis_fingerprint", lambda: "other-code")
    assert spec.key() != key
    # comments, docstrings and layout do not count; a changed operation does
    code = specimen_mod._code_only
    base = "def f(m, f_, dt):\n    return f_ * dt / m\n"
    assert code(base) == code('"""doc"""\n# note\ndef f(m, f_, dt):\n    """doc"""\n'
                              "    return (f_ * dt / m)  # the same\n")
    assert code(base) != code("def f(m, f_, dt):\n    return f_ * (dt / m)\n")
    assert set(specimen_mod.GENESIS_MODULES) >= {"rocklab.genesis.packing", "rocklab.engine.kernel"}


def test_disk_specimen_is_packed_in_its_vessel():
    spec = SpecimenSpec(shape="disk", diameter_mm=12.0, r_min_mm=0.3, seed=1)
    s = generate_specimen(spec)
    # the vessel (a 32-gon circumscribed about the disk) opened by ~1-2 % while the servo
    # installed sigma_0, like the rectangle's; the specimen's diameter is the vessel's
    assert s.width_m == s.height_m == pytest.approx(spec.diameter_mm * 1e-3, rel=0.03)
    rad = 0.5 * s.width_m
    assert s.n_particles > 150
    # inside the polygon: no facet farther than its farthest one, whose corners stand
    # 1/cos(pi/32) - 1 = 0.48 % farther out; walls are soft (overlap ~1e-4 R at 0.1 MPa): allow
    # 1 % of R_min. The facets servo one by one, so the polygon is not regular: their spread
    # was 1-2 % of the radius on 12 mm disks (bound 4 %)
    nearest, farthest = s.info["vessel_apothem_range_m"]
    assert (farthest - nearest) / rad < 0.04
    corner = farthest / math.cos(math.pi / 32)
    assert np.all(np.hypot(s.x - rad, s.y - rad) + s.radius <= corner + 0.01 * 0.3e-3)
    assert s.bond_pairs.max() < s.n_particles
    # no floaters; the particles with fewer than 3 bonds all sit on the rim (vessel facets)
    coord = np.bincount(s.bond_pairs.ravel(), minlength=s.n_particles)
    assert s.info["n_floaters"] == 0
    rim_distance = nearest - np.hypot(s.x - rad, s.y - rad) - s.radius
    assert np.all(rim_distance[coord < 3] <= 0.5 * s.radius.max())
    assert s.info["installation_stress_converged"] is True
    mean_stress = s.info["wall_stresses_pa"][0]
    assert abs(mean_stress - 1e5) <= STRESS_RTOL * 1e5
    assert max_overlap(s) <= MAX_PACKING_OVERLAP * np.mean(s.radius)


def test_a_carved_disk_is_the_block_s_interior_and_keys_apart_from_the_vessel_disk():
    spec = SpecimenSpec(shape="disk", diameter_mm=12.0, r_min_mm=0.3, seed=1,
                        disk_genesis="carved")
    s = generate_specimen(spec)
    rad = 0.5e-3 * spec.diameter_mm
    assert s.width_m == s.height_m == pytest.approx(2 * rad)
    # every centre inside the circle, and the kept disks are exactly the block's ones inside it
    assert np.all(np.hypot(s.x - rad, s.y - rad) <= rad * (1 + 1e-12))
    block = pack_box(s.info["carved_from_side_m"], s.info["carved_from_side_m"],
                     Genesis.of(spec))
    # the block's centre after its servo (the vessel moves while it installs sigma_0)
    inside = np.hypot(block["x"] - 0.5 * block["vessel_width_m"],
                      block["y"] - 0.5 * block["vessel_height_m"]) <= rad
    assert s.info["block_particles"] == block["x"].size and inside.sum() == s.n_particles
    assert np.array_equal(block["radius"][inside], s.radius)
    # a cut rim: disks there lose the neighbours outside, unlike the vessel disk's packed rim
    coord = np.bincount(s.bond_pairs.ravel(), minlength=s.n_particles)
    assert s.info["n_surface_below_three_bonds"] == int(np.count_nonzero(coord < 3)) > 0
    assert abs(s.info["porosity"] - spec.porosity) <= POROSITY_ABS_TOL
    vessel = spec.model_copy(update={"disk_genesis": "vessel"})
    assert spec.key() != vessel.key()
    # a rectangle ignores the field, and so does its cache key
    rect = SpecimenSpec(shape="rectangle", length_mm=8.0, width_mm=4.0)
    assert rect.key() == rect.model_copy(update={"disk_genesis": "carved"}).key()


def test_genesis_takes_the_spec_in_si_and_refuses_a_spec_of_the_other_shape():
    spec = SpecimenSpec(shape="disk", diameter_mm=12.0, r_min_mm=0.3, r_ratio=1.5, seed=4,
                        installation_stress_mpa=0.2, packing_emod_gpa=30.0, thickness_m=0.5)
    g = Genesis.of(spec)
    assert (g.r_min_m, g.r_max_m, g.seed, g.thickness_m) == (0.3e-3, 0.3e-3 * 1.5, 4, 0.5)
    assert (g.installation_stress_pa, g.packing_emod_pa) == (0.2e6, 30e9)
    assert (g.procedure, g.max_servo_steps) == ("servo", 60000)
    rect = SpecimenSpec(**RECT)
    with pytest.raises(ValueError, match="a disk specimen spec given to pack a rectangle"):
        pack_rectangle(spec)
    with pytest.raises(ValueError, match="a rectangle specimen spec given to pack a disk"):
        pack_disk(rect)


@pytest.mark.slow
def test_brazilian_size_disk_reaches_the_target_porosity():
    # D = 40 mm (the paper's Brazilian disk, about 2,000 particles)
    for seed in (1, 2):
        s = generate_specimen(SpecimenSpec(shape="disk", diameter_mm=40.0, r_min_mm=0.3,
                                           seed=seed))
        assert abs(s.info["porosity"] - s.spec.porosity) <= POROSITY_ABS_TOL, s.info["porosity"]
        assert s.info["vessel_porosity"] > s.info["porosity"]
        assert s.info["n_floaters"] == 0


@pytest.mark.parametrize("seed", [101, 102, 105])
def test_reseating_never_stacks_disks(seed):
    # regression: a re-seated floater once landed on a disk outside the search reach (overlap
    # 2 R; the Brazilian relaxation of a 10 mm disk then blew up at step 0)
    s = generate_specimen(SpecimenSpec(shape="disk", diameter_mm=10.0, seed=seed))
    assert max_overlap(s) <= MAX_PACKING_OVERLAP * np.mean(s.radius)


# ----------------------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("field, kwargs", [
    ("r_ratio", dict(**RECT, r_ratio=0.9)),
    ("porosity", dict(**RECT, porosity=0.0)),
    ("porosity", dict(**RECT, porosity=1.0)),
    ("porosity", dict(**RECT, porosity=-0.1)),
    ("porosity", dict(**RECT, porosity=1.3)),
    ("length_mm", dict(length_mm=-20.0, width_mm=10.0)),
    ("width_mm", dict(length_mm=20.0, width_mm=-10.0)),
    ("diameter_mm", dict(shape="disk", diameter_mm=-12.0)),
    ("r_min_mm", dict(length_mm=20.0, width_mm=10.0, r_min_mm=-0.3)),
    ("installation_stress_mpa", dict(**RECT, installation_stress_mpa=-0.1)),
    ("density_kg_m3", dict(**RECT, density_kg_m3=0.0)),
])
def test_specimen_spec_rejects_bad_values(field, kwargs):
    with pytest.raises(ValidationError) as exc:
        SpecimenSpec(**kwargs)
    locs = [e["loc"] for e in exc.value.errors()]
    assert (field,) in locs, locs
    assert field in str(exc.value)


def valid_material(**changes) -> ContactMaterial:
    values = dict(emod_pa=17.5e9, kratio=2.5, friction=0.5, pb_emod_pa=10.5e9,
                  pb_kratio=2.5, pb_tensile_pa=85e6, pb_cohesion_pa=68e6,
                  pb_friction_angle_deg=30.0, pb_radius_multiplier=1.0, pb_moment_factor=1.0)
    return material_si(**{**values, **changes})  # the SI boundary validates


def test_validate_material_accepts_valid():
    validate_material(valid_material())
    validate_material(valid_material(pb_emod_pa=0.0))  # unbonded linear material


@pytest.mark.parametrize("field, value", [
    ("emod_pa", 0.0), ("emod_pa", -1e9), ("emod_pa", float("nan")), ("emod_pa", float("inf")),
    ("kratio", 0.0), ("friction", -0.1),
    ("pb_kratio", 0.0), ("pb_tensile_pa", 0.0), ("pb_cohesion_pa", -1.0),
    ("pb_radius_multiplier", 0.0), ("pb_radius_multiplier", -0.5),
    ("pb_friction_angle_deg", 90.0), ("pb_friction_angle_deg", -5.0),
])
def test_validate_material_rejects(field, value):
    with pytest.raises(ParameterError, match=field):
        validate_material(valid_material(**{field: value}))


def test_validate_material_rejects_negative_bond_modulus():
    with pytest.raises(ParameterError, match="pb_emod_pa"):
        validate_material(valid_material(pb_emod_pa=-1.0))


# ----------------------------------------------------------------------------------------------
# timestep checks and instabilities
# ----------------------------------------------------------------------------------------------
R = 0.4e-3
DENSITY = 2950.0


def touching_pair(mat, fixed_dt=0.0, overlap=0.0, **control):
    p = Particles.create([0.0, 2 * R - overlap], [0.0, 0.0], [R, R], DENSITY)
    return Model(p, Walls.empty(), mat,
                 RunControl(damping=0.0, fixed_timestep_s=fixed_dt, **control))


def pair_critical_timestep(mat, bonded: bool) -> float:
    """min(sqrt(m / k_t), sqrt(I / k_r)) of one disk of an equal pair (kernel docstring)."""
    mat = mat.params  # the SI parallel-bond material
    m = DENSITY * math.pi * R**2
    inertia = 0.5 * m * R**2
    kn = 2 * mat.emod_pa * R / (2 * R)
    ks = kn / mat.kratio
    kt, kr = kn + ks, ks * R**2
    if bonded:
        rbar = mat.pb_radius_multiplier * R
        area, ibar = 2 * rbar, (2 / 3) * rbar**3
        knb = mat.pb_emod_pa / (2 * R)
        ksb = knb / mat.pb_kratio
        kt += (knb + ksb) * area
        kr += ksb * area * R**2 + knb * ibar
    return min(math.sqrt(m / kt), math.sqrt(inertia / kr))


def test_check_timestep_rejects_fixed_timestep_above_stable():
    mat = valid_material(pb_emod_pa=0.0)
    crit = pair_critical_timestep(mat, bonded=False)
    probe = touching_pair(mat)
    probe.prepare()
    assert probe.critical_timestep_s == pytest.approx(crit, rel=1e-12)
    touching_pair(mat, fixed_dt=0.5 * crit).check_timestep()  # stable: accepted
    with pytest.raises(ParameterError, match="fixed_timestep_s"):
        touching_pair(mat, fixed_dt=2.0 * crit).check_timestep()


def test_check_timestep_accounts_for_installed_bonds():
    """After install_bonds the stable timestep includes the bond stiffnesses (kernel docstring:
    "intact bonds add kn_bar A_bar + ks_bar A_bar and kn_bar I_bar"), so a fixed timestep stable
    for the unbonded pair but not for the bonded one must be rejected."""
    mat = valid_material()
    crit_bonded = pair_critical_timestep(mat, bonded=True)
    crit_unbonded = pair_critical_timestep(mat, bonded=False)
    assert crit_bonded < 0.8 * crit_unbonded
    fixed = 1.1 * crit_bonded
    m = touching_pair(mat, fixed_dt=fixed)
    assert m.install_bonds(1e-12, np.random.default_rng(0)) == 1
    with pytest.raises(ParameterError, match="fixed_timestep_s"):
        m.check_timestep()


def test_critical_timestep_includes_installed_bonds():
    """The automatic timestep the run uses right after install_bonds includes the bonds."""
    mat = valid_material()
    m = touching_pair(mat)
    assert m.install_bonds(1e-12, np.random.default_rng(0)) == 1
    m.advance(1)
    assert m.critical_timestep_s == pytest.approx(pair_critical_timestep(mat, bonded=True),
                                                  rel=1e-12)


def test_instability_from_oversized_timestep_names_the_step():
    # an unbreakable bond keeps the pair together, so the overshoot grows every step
    mat = valid_material(pb_tensile_pa=1e20, pb_cohesion_pa=1e20)
    crit = pair_critical_timestep(mat, bonded=True)
    m = touching_pair(mat, fixed_dt=20 * crit, overlap=1e-3 * R)  # check_timestep bypassed
    assert m.install_bonds(0.0, np.random.default_rng(0)) == 1
    with pytest.raises(EngineInstability) as exc:
        m.advance(2000)
    msg = str(exc.value)
    assert f"at step {m.step}" in msg
    assert 0 < m.step < 2000
    assert "timestep" in msg


def test_instability_from_huge_overlap_names_the_step():
    mat = valid_material(pb_emod_pa=0.0)
    m = touching_pair(mat, overlap=0.5 * R)  # automatic timestep; ~1e3 m/s on release
    with pytest.raises(EngineInstability) as exc:
        m.advance(1000)
    msg = str(exc.value)
    assert f"at step {m.step}" in msg
    assert "velocity above" in msg


def test_nan_from_coincident_disks_is_reported_as_nan():
    """Two disks at one point give d = 0, so the contact normal is 0/0. The contact loop is
    compiled with full fastmath (no NaN semantics), so this checks that the blow-up test in the
    integration still sees the NaN it produces."""
    mat = valid_material(pb_emod_pa=0.0)
    p = Particles.create([0.0, 0.0, 5 * R], [0.0, 0.0, 0.0], [R, R, R], DENSITY)
    m = Model(p, Walls.empty(), mat, RunControl(damping=0.0))
    with pytest.raises(EngineInstability) as exc:
        m.advance(10)
    msg = str(exc.value)
    assert "NaN velocity" in msg
    assert f"at step {m.step}" in msg
    assert m.step == 0


def test_installation_gap_beyond_the_default_skin_bonds_every_bondable_pair():
    # 0.3 R_mean = 0.12 mm is twice the default skin (0.2 R_min = 0.06 mm): build_model widens
    # the skin so every pair genesis recorded as bondable gets its bond
    from rocklab.genesis.specimen import build_model

    spec = SpecimenSpec(shape="rectangle", installation_gap_ratio=0.3, seed=2, **RECT)
    sp = get_specimen(spec)
    model = build_model(sp, valid_material(), relax_steps=0)
    assert model.n_bonds_intact() == len(sp.bond_pairs)
    assert len(sp.bond_pairs) > 2.0 * len(sp.x)  # mean coordination above 4 at this gap


@pytest.mark.parametrize("shape", ["rectangle", "disk"])
def test_distribute_genesis_fills_the_vessel_at_the_porosity_without_a_servo(shape):
    """genesis: distribute (PFC 5 ball distribute, then relaxation in the fixed vessel): the
    vessel keeps its size, so the whole-vessel porosity is the target less the overlaps; the
    vessel's stress follows from it (measured: 240 MPa in the 8 x 16 mm box, 0.26 MPa in the
    10 mm disk's vessel, against sigma_0 = 0.1 MPa), no floater is left, and the same seed gives
    the same packing."""
    size = dict(width_mm=8, length_mm=16) if shape == "rectangle" else dict(diameter_mm=10)
    spec = SpecimenSpec(shape=shape, seed=2, genesis="distribute", **size)
    sp = generate_specimen(spec)
    servo = generate_specimen(SpecimenSpec(shape=shape, seed=2, **size))
    # overlaps count against the solid area: a little below the 0.16 asked
    assert 0.14 < sp.info["vessel_porosity"] <= 0.16 + 1e-9
    assert sp.info["vessel_porosity"] < servo.info["vessel_porosity"]
    stress = float(np.mean(sp.info["wall_stresses_pa"]))
    # loaded, but not servoed to sigma_0 (the servo stops within 3 %)
    assert stress > 0 and abs(stress / (spec.installation_stress_mpa * 1e6) - 1) > 0.5
    assert sp.info["installation_stress_converged"] is False
    assert sp.info["n_floaters"] == 0
    assert sp.info["mean_coordination"] > servo.info["mean_coordination"]
    again = generate_specimen(spec)
    np.testing.assert_array_equal(sp.x, again.x)
    assert spec.key() != servo.spec.key()


@pytest.mark.parametrize("shape", ["rectangle", "disk"])
def test_distribute_servo_genesis_servos_the_distributed_packing_to_the_installation_stress(shape):
    """genesis: distribute_servo (PFC 5 practice: ball distribute, cycling, then the walls
    servoed to the material pressure): the same distributed packing as ``distribute``, then the
    vessel servoed to sigma_0, which it reaches (within the servo's 3 %), where ``distribute``
    is left at whatever stress its porosity gives."""
    size = dict(width_mm=8, length_mm=16) if shape == "rectangle" else dict(diameter_mm=10)
    spec = SpecimenSpec(shape=shape, seed=2, genesis="distribute_servo", **size)
    sp = generate_specimen(spec)
    plain = generate_specimen(SpecimenSpec(shape=shape, seed=2, genesis="distribute", **size))
    target = spec.installation_stress_mpa * 1e6
    assert sp.info["installation_stress_converged"] is True
    assert abs(float(np.mean(sp.info["wall_stresses_pa"])) / target - 1) < 0.03
    assert abs(float(np.mean(plain.info["wall_stresses_pa"])) / target - 1) > 0.5
    assert sp.info["n_floaters"] == 0
    assert len(sp.x) == len(plain.x)            # the same particles; the vessel moved
    assert spec.key() != plain.spec.key()
    again = generate_specimen(spec)
    np.testing.assert_array_equal(sp.x, again.x)


def test_a_genesis_preset_resolves_to_its_procedure_and_fields_under_the_specs_own():
    from rocklab.genesis.specimen import GENESIS_PRESETS, genesis_options

    preset = GENESIS_PRESETS["pfc5"]
    spec = SpecimenSpec(shape="disk", diameter_mm=10, genesis="pfc5")
    assert spec.genesis == preset["genesis"] and spec.genesis in ("servo", "distribute")
    assert spec.genesis_preset == "pfc5"
    for field, value in preset.items():
        assert getattr(spec, field) == value
    # a field the spec writes wins over the preset's
    own = SpecimenSpec(shape="disk", diameter_mm=10, genesis="pfc5", installation_gap_ratio=0.05)
    assert own.installation_gap_ratio == 0.05 and own.genesis_preset == "pfc5"
    # the resolved spec round-trips, and packs (and caches) as the same spec written out
    assert SpecimenSpec(**spec.model_dump()) == spec
    explicit = SpecimenSpec(shape="disk", diameter_mm=10, **preset)
    assert explicit.genesis_preset is None and explicit.key() == spec.key()
    # what a calibration carries to other fidelities is the resolved genesis
    assert genesis_options(spec, defaults_dropped=False)["genesis"] == preset["genesis"]
    with pytest.raises(ValueError, match="pfc5"):
        SpecimenSpec(shape="disk", diameter_mm=10, genesis="pfc4")


def test_the_pfc5_preset_is_the_best_option_of_the_committed_reference_set():
    """The preset's gap is the best candidate of the comparison on all 38 published PFC2D runs
    (validation/paper/engine_vs_pfc.py ``best_candidate`` over the committed
    reference_set/report.json: TS from the paper's disk, the rest from the cheap fidelity), not
    a hand-typed guess; its procedure and installation stress are those of the candidates
    (servo, rocklab's default installation stress)."""
    import json

    from rocklab.genesis.specimen import GENESIS_PRESETS
    from validation.paper import engine_vs_pfc as evp

    root = Path(__file__).resolve().parents[2]
    doc = json.loads((root / "validation" / "paper" / "reference_set" / "report.json").read_text())
    rows = evp.preset_comparison(doc)
    assert len(rows) >= 2, "the committed reference set compares fewer than two gaps"
    preset = GENESIS_PRESETS["pfc5"]
    best = evp.best_candidate(rows)
    assert preset["installation_gap_ratio"] == best["gap"]
    assert preset.get("disk_genesis", "vessel") == best["disk_genesis"]
    assert preset["genesis"] == "servo"
    assert preset["installation_stress_mpa"] == SpecimenSpec.model_fields[
        "installation_stress_mpa"].default
