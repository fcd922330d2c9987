"""Material genesis after PFC (Potyondy & Cundall 2004 §3.1; Potyondy 2017, fistPkg).

Steps, each reproducible from the specimen's seed:

1. radii drawn uniformly in ``[R_min, R_max]`` until the solid area reaches ``(1 - n) A`` of the
   vessel (``n`` the target porosity);
2. random placement at half the radii without overlap (random sequential addition);
3. radius expansion to full size in small stages, each relaxed frictionlessly inside rigid
   vessel walls;
4. servo of the vessel walls to the isotropic installation stress ``sigma_0`` (PFC's servo);
5. floaters (fewer than 3 contacts) are counted and kept: they get the bonds their few
   contacts qualify for, like every other particle (see the code comment for why neither
   growing nor removing them is done);
6. the pairs with a gap below the installation gap are recorded: bonds are installed on them
   when a material is applied (:func:`rocklab.genesis.specimen.build_model`), after which the
   vessel is gone and the specimen relaxes into its locked-in state.

Genesis needs a stiffness to pack with (``packing_emod_gpa``); the geometry it produces is
independent of the material later applied, so one specimen serves every run of a study.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rocklab.engine.model import Model
from rocklab.engine.state import MaterialParams, Particles, RunControl, Walls


@njit(cache=True)
def _place_random(width, height, radii, seed_values, max_tries):
    """Random sequential addition of disks (no overlap) in [0, W] x [0, H]."""
    n = len(radii)
    rmax = radii.max()
    cell = 2.0 * rmax
    ncx = int(width / cell) + 1
    ncy = int(height / cell) + 1
    cap = 16
    grid = -np.ones((ncy, ncx, cap), dtype=np.int64)
    fill = np.zeros((ncy, ncx), dtype=np.int64)
    x = np.zeros(n)
    y = np.zeros(n)
    placed = 0
    k = 0
    for p in range(n):
        r = radii[p]
        ok = False
        for _ in range(max_tries):
            px = r + (width - 2 * r) * seed_values[k % len(seed_values), 0]
            py = r + (height - 2 * r) * seed_values[k % len(seed_values), 1]
            k += 1
            cx = min(int(px / cell), ncx - 1)
            cy = min(int(py / cell), ncy - 1)
            clash = False
            for oy in range(-1, 2):
                for ox in range(-1, 2):
                    qx = cx + ox
                    qy = cy + oy
                    if qx < 0 or qy < 0 or qx >= ncx or qy >= ncy:
                        continue
                    for m in range(fill[qy, qx]):
                        q = grid[qy, qx, m]
                        dx = x[q] - px
                        dy = y[q] - py
                        rr = radii[q] + r
                        if dx * dx + dy * dy < rr * rr:
                            clash = True
                            break
                    if clash:
                        break
                if clash:
                    break
            if not clash and fill[cy, cx] < cap:
                x[p] = px
                y[p] = py
                grid[cy, cx, fill[cy, cx]] = p
                fill[cy, cx] += 1
                placed += 1
                ok = True
                break
        if not ok:
            return x, y, placed
    return x, y, placed


def morton_order(x: np.ndarray, y: np.ndarray, cell: float) -> np.ndarray:
    """Permutation sorting points along a Morton (Z-order) curve of cells of size ``cell``.

    Spatial sorting makes the contact loop cache friendly (notes-performance §3.4: -15 % to
    -24 % per contact-update).
    """
    ix = np.floor((x - x.min()) / cell).astype(np.uint64)
    iy = np.floor((y - y.min()) / cell).astype(np.uint64)

    def spread(v):
        v = v & np.uint64(0xFFFFFFFF)
        v = (v | (v << np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
        v = (v | (v << np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
        v = (v | (v << np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
        v = (v | (v << np.uint64(2))) & np.uint64(0x3333333333333333)
        v = (v | (v << np.uint64(1))) & np.uint64(0x5555555555555555)
        return v

    code = spread(ix) | (spread(iy) << np.uint64(1))
    return np.argsort(code, kind="stable")


def draw_radii(rng: np.random.Generator, solid_area_m2: float, r_min: float, r_max: float) -> np.ndarray:
    """Uniform radii in ``[r_min, r_max]`` until their disk area reaches ``solid_area_m2``."""
    mean_r2 = (r_min**2 + r_min * r_max + r_max**2) / 3.0
    n_guess = int(solid_area_m2 / (math.pi * mean_r2) * 1.1) + 10
    radii = rng.uniform(r_min, r_max, n_guess)
    area = np.cumsum(math.pi * radii**2)
    n = int(np.searchsorted(area, solid_area_m2)) + 1
    return radii[: min(n, n_guess)]


def vessel_walls(width: float, height: float) -> Walls:
    """Four walls of a rectangular vessel [0, W] x [0, H], long enough to slide inwards."""
    ext = 0.5 * max(width, height)
    p0 = [(-ext, 0.0), (width + ext, height), (width, -ext), (0.0, height + ext)]
    p1 = [(width + ext, 0.0), (-ext, height), (width, height + ext), (0.0, -ext)]
    normals = [(0, 1), (0, -1), (-1, 0), (1, 0)]  # bottom, top, right, left
    return Walls.create(p0, p1, normals)


def vessel_size(walls: Walls) -> tuple[float, float]:
    """Current inner width and height of a vessel made by :func:`vessel_walls`."""
    return float(walls.x0[2] - walls.x0[3]), float(walls.y0[1] - walls.y0[0])


def update_servo_areas(walls: Walls, thickness_m: float) -> None:
    width, height = vessel_size(walls)
    walls.servo_area_m2[0:2] = width * thickness_m
    walls.servo_area_m2[2:4] = height * thickness_m


def vessel_stresses_pa(model: Model, averaged: bool = True) -> np.ndarray:
    """Compressive stress on the four vessel walls [Pa] (bottom, top, right, left).

    With ``averaged`` the wall forces are averaged over the steps of the last ``advance`` call
    that recorded them: at 0.1 MPa on a stiff frictionless packing the instantaneous wall force
    fluctuates by several per cent from step to step.
    """
    walls = model.walls
    width, height = vessel_size(walls)
    t = model.thickness_m
    areas = np.array([width, width, height, height]) * t
    hist = model.last_wall_history
    if averaged and hist.shape[0] > 0:
        fx = hist[:, :4, 0].mean(axis=0)
        fy = hist[:, :4, 1].mean(axis=0)
        force = -(fx * walls.nx[:4] + fy * walls.ny[:4])
    else:
        force = np.array([walls.normal_force_n(k) for k in range(4)])
    return force / areas


def relax(model: Model, max_steps: int, ratio: float = 1e-3, chunk: int = 200) -> int:
    """Step until the unbalanced-force ratio is below ``ratio``; returns steps taken."""
    steps = 0
    while steps < max_steps:
        model.advance(chunk)
        steps += chunk
        if model.unbalanced_force_ratio() < ratio:
            break
    return steps


def pack_rectangle(width_m: float, height_m: float, r_min_m: float, r_max_m: float,
                   porosity: float, density_kg_m3: float, installation_stress_pa: float,
                   packing_emod_pa: float, seed: int, thickness_m: float = 1.0,
                   stress_tolerance: float = 0.03, installation_gap_ratio: float = 1e-3,
                   max_servo_steps: int = 60000) -> dict:
    """Pack a rectangular vessel to an isotropic stress (steps 1–5 of the module docstring).

    Returns
    -------
    dict
        ``x, y, radius`` (m, Morton ordered), ``vessel_width_m``, ``vessel_height_m``,
        ``wall_stresses_pa`` (4,), ``porosity``, ``n_removed_floaters``, ``steps``.
    """
    rng = np.random.default_rng(seed)
    area = width_m * height_m
    radii = draw_radii(rng, (1.0 - porosity) * area, r_min_m, r_max_m)
    uniform = rng.random((len(radii) * 200, 2))
    x, y, placed = _place_random(width_m, height_m, 0.5 * radii, uniform, 200)
    if placed < len(radii):
        raise RuntimeError(
            f"genesis: placed only {placed} of {len(radii)} particles at half size; porosity "
            f"{porosity} is too low for random placement")
    order = morton_order(x, y, 2 * r_max_m)
    x, y, radii = x[order], y[order], radii[order]
    particles = Particles.create(x, y, 0.5 * radii, density_kg_m3, thickness_m)
    walls = vessel_walls(width_m, height_m)
    mat = MaterialParams.from_values(
        emod_pa=packing_emod_pa, kratio=1.0, friction=0.0, pb_emod_pa=0.0, pb_kratio=1.0,
        pb_tensile_pa=0.0, pb_cohesion_pa=0.0, pb_friction_angle_deg=0.0,
        pb_radius_multiplier=1.0, pb_moment_factor=1.0)
    model = Model(particles, walls, mat, RunControl(damping=0.7, skin_m=0.2 * r_min_m,
                                                    velocity_limit_m_s=1e4), thickness_m)
    steps = 0
    # radius expansion: half to full size in 40 stages (overlaps stay below ~2 % of R)
    stages = 40
    for k in range(1, stages + 1):
        scale = 0.5 * 2.0 ** (k / stages)
        _set_radii(particles, radii * scale, density_kg_m3, thickness_m)
        model.request_rebuild()
        model.advance(150)
        steps += 150
    steps += relax(model, 20000, ratio=1e-2)
    # servo the vessel to the installation stress
    walls.servo[:] = 1
    walls.servo_target_pa[:] = installation_stress_pa
    walls.servo_gain[:] = 0.3
    walls.servo_vmax_m_s[:] = 0.2
    steps += _servo_to_stress(model, installation_stress_pa, stress_tolerance, max_servo_steps)
    servo_converged = bool(model.servo_converged)
    # floaters (fewer than 3 contacts within the installation gap) are counted and kept, with
    # the bonds their contacts qualify for. Measured on 1,300-disk packings at 0.1 MPa: ~10 % are rattlers;
    # growing them by 1 % raised the vessel stress from 0.1 to 6 MPa, and removing them raised
    # the porosity from 0.17 to 0.24 (and cascades: removing one frees its neighbours).
    # PFC-style iterative growth (each floater grown to touch its third-nearest neighbour, then
    # the servo back to sigma_0, 12-30 passes; 20 x 10 mm, seed 1, 2026-12-13) does not converge:
    # 36 floaters -> 7 at best -> 25-43 as relaxation at sigma_0 frees others, porosity 0.183 ->
    # 0.176. A frictionless packing at p/E = 5e-6 sits at the isostatic point, where rattlers are
    # intrinsic; they vanish only at a higher installation stress.
    gap_tol = installation_gap_ratio * float(np.mean(radii))
    n_floaters = int(np.count_nonzero(model.coordination(gap_tol) < 3))
    w, h = vessel_size(walls)
    sig = vessel_stresses_pa(model)
    x0 = float(walls.x0[3])
    y0 = float(walls.y0[0])
    xs, ys, rs = particles.x - x0, particles.y - y0, particles.radius.copy()
    solid = float(np.sum(math.pi * rs**2))
    return {
        "x": xs, "y": ys, "radius": rs, "vessel_width_m": w, "vessel_height_m": h,
        "wall_stresses_pa": sig, "porosity": 1.0 - solid / (w * h),
        "n_floaters": n_floaters, "steps": steps,
        "installation_stress_converged": servo_converged,
    }


def _set_radii(particles: Particles, radii: np.ndarray, density: float, thickness: float) -> None:
    particles.radius[:] = radii
    particles.mass[:] = density * math.pi * radii**2 * thickness
    particles.inertia[:] = 0.5 * particles.mass * radii**2


def _servo_to_stress(model: Model, target_pa: float, tolerance: float, max_steps: int) -> int:
    steps = 0
    settled = 0
    model.servo_converged = False
    while steps < max_steps:
        update_servo_areas(model.walls, model.thickness_m)
        model.advance(200, record_walls=True)
        steps += 200
        sig = vessel_stresses_pa(model)
        # the installation stress is an isotropic pressure (PFC's "material pressure", the mean
        # of the wall stresses): a frictionless packing at 0.1 MPa keeps a few per cent of
        # stress anisotropy between the walls and creeps (micrometres) while it does
        err = abs(float(np.mean(sig)) - target_pa) / target_pa
        if err < tolerance and model.unbalanced_force_ratio() < 2e-2:
            settled += 1
            if settled >= 3:
                model.servo_converged = True
                break
        else:
            settled = 0
    return steps
