"""Material genesis after PFC (Potyondy & Cundall 2004 §3.1; Potyondy 2017, fistPkg).

Steps, each reproducible from the specimen's seed:

1. radii drawn uniformly in ``[R_min, R_max]`` until the solid area reaches ``(1 - n) A`` of the
   vessel (``n`` the target porosity); the vessel is the rectangle, or for a disk specimen a
   regular 32-gon of walls circumscribed about it (PFC's cylindrical vessel);
2. random placement at half the radii without overlap (random sequential addition);
3. radius expansion to full size in small stages, each relaxed frictionlessly inside rigid
   vessel walls;
4. servo of the vessel walls to the isotropic installation stress ``sigma_0`` (PFC's servo);
   with ``genesis: distribute`` steps 2-4 are PFC 5's ``ball distribute`` instead: full-size
   disks at random positions with overlaps, calmed and relaxed in the fixed vessel, whose
   stress then follows from the porosity (:func:`_distribute`); ``genesis: distribute_servo``
   does the same and then servos the vessel to ``sigma_0`` as in step 4 (PFC 5 practice:
   ``ball distribute``, cycling, then the walls servoed to the material pressure);
5. floaters (fewer than 3 contacts within the installation gap, vessel walls included) are
   re-seated exactly on a disk tangent to three neighbours in their cage, without dynamics, so
   the installed stress is untouched (:mod:`rocklab.genesis.floaters`);
6. the pairs with a gap below the installation gap are recorded: bonds are installed on them
   when a material is applied (:func:`rocklab.genesis.specimen.build_model`), after which the
   vessel is gone and the specimen relaxes into its locked-in state.

Genesis needs a stiffness to pack with (``packing_emod_gpa``); the geometry it produces is
independent of the material later applied, so one specimen serves every run of a study.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, NamedTuple

import numpy as np
from numba import njit

from rocklab.engine.model import Model
from rocklab.contact import linear
from rocklab.engine.state import Particles, RunControl, Walls
from rocklab.genesis.floaters import WallBoundary, remove_or_reseat_floaters

if TYPE_CHECKING:  # specimen.py imports this module
    from rocklab.genesis.specimen import SpecimenSpec


class Genesis(NamedTuple):
    """What genesis reads of a :class:`~rocklab.genesis.specimen.SpecimenSpec`, in SI, with the
    servo's limits (:meth:`of` converts a spec; the sizes of the vessel come apart, as
    :class:`Vessel`)."""

    r_min_m: float  #: smallest particle radius [m]
    r_max_m: float  #: largest particle radius [m]
    porosity: float  #: target porosity [-]: sets how many disks are drawn
    density_kg_m3: float  #: particle density [kg/m^3]
    installation_stress_pa: float  #: isotropic installation stress sigma_0 [Pa]
    packing_emod_pa: float  #: contact modulus while packing [Pa]
    seed: int  #: packing seed
    thickness_m: float  #: disk thickness t [m]
    installation_gap_ratio: float  #: bond installation gap / mean radius [-]
    procedure: str  #: one of :data:`PROCEDURES`
    stress_tolerance: float = 0.03  #: relative tolerance of the servo on sigma_0 [-]
    max_servo_steps: int = 60000  #: steps the servo may take at the most

    @classmethod
    def of(cls, spec: "SpecimenSpec", stress_tolerance: float = 0.03,
           max_servo_steps: int = 60000) -> "Genesis":
        """The genesis fields of ``spec`` (mm, MPa, GPa) in SI."""
        r_min = spec.r_min_mm * 1e-3
        return cls(r_min_m=r_min, r_max_m=r_min * spec.r_ratio, porosity=spec.porosity,
                   density_kg_m3=spec.density_kg_m3,
                   installation_stress_pa=spec.installation_stress_mpa * 1e6,
                   packing_emod_pa=spec.packing_emod_gpa * 1e9, seed=spec.seed,
                   thickness_m=spec.thickness_m,
                   installation_gap_ratio=spec.installation_gap_ratio, procedure=spec.genesis,
                   stress_tolerance=stress_tolerance, max_servo_steps=max_servo_steps)


class Vessel(NamedTuple):
    """The vessel genesis packs in: its walls, the box placement draws from, and its servo."""

    walls: Walls
    width_m: float  #: the box ``[0, W] x [0, H]`` of random placement [m]
    height_m: float
    circle_radius_m: float  #: > 0: placement only inside this circle about the box's centre [m]
    area_m2: float  #: the vessel's area (the radii fill ``(1 - n)`` of it) [m^2 per m]
    #: ``refresh_areas(walls, thickness_m)``: the walls' servo areas for the vessel's present size
    refresh_areas: Callable
    #: ``stresses(model)``: the compressive stress on each servoed wall [Pa]
    stresses: Callable
    servo_gain: float = 0.3  #: the servo's factor ``a`` in (0, 1)


def _shape(spec: "SpecimenSpec", shape: str) -> None:
    if spec.shape != shape:
        raise ValueError(f"genesis: a {spec.shape} specimen spec given to pack a {shape}")


@njit(cache=True)
def _place_random(width, height, radii, seed_values, max_tries, circle_radius=0.0):
    """Random sequential addition of disks (no overlap) in [0, W] x [0, H]; with
    ``circle_radius`` > 0 only inside the circle of that radius centred in the rectangle."""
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
            if circle_radius > 0.0:
                ox = px - 0.5 * width
                oy = py - 0.5 * height
                if ox * ox + oy * oy > (circle_radius - r) * (circle_radius - r):
                    continue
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

    Spatial sorting makes the contact loop cache friendly (measured: -15 % to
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
    width, height = vessel_size(model.walls)
    areas = np.array([width, width, height, height]) * model.thickness_m
    return wall_normal_forces_n(model, averaged)[:4] / areas


def wall_normal_forces_n(model: Model, averaged: bool = True) -> np.ndarray:
    """Compressive normal force on every wall [N per m of thickness t], averaged as in
    :func:`vessel_stresses_pa` over the last recorded ``advance`` call if asked."""
    walls = model.walls
    hist = model.last_wall_history
    if averaged and hist.shape[0] > 0:
        return -(hist[:, :, 0].mean(axis=0) * walls.nx + hist[:, :, 1].mean(axis=0) * walls.ny)
    return np.array([walls.normal_force_n(k) for k in range(len(walls))])


def clipped_disk_area(x, y, r, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Area of each disk inside the rectangle ``[x0, x1] x [y0, y1]`` [m^2 per m].

    Disks wholly inside get ``pi r^2``; the area of a disk cut by the window is the integral of
    its clipped chord, ``int r cos(t) |[y - r cos t, y + r cos t] n [y0, y1]| dt`` over
    ``x + r sin t`` in ``[x0, x1]``, by 200-point Gauss-Legendre quadrature in ``t`` (which
    removes the square-root end points of the chord; the kinks where a chord meets ``y0`` or
    ``y1`` leave an error below 1e-5 of the disk's area).
    """
    x, y, r = (np.asarray(v, float) for v in (x, y, r))
    area = np.where((x - r >= x0) & (x + r <= x1) & (y - r >= y0) & (y + r <= y1),
                    math.pi * r**2, 0.0)
    cut = np.flatnonzero((area == 0.0) & (x + r > x0) & (x - r < x1) & (y + r > y0)
                         & (y - r < y1))
    if len(cut):
        xc, yc, rc = x[cut, None], y[cut, None], r[cut, None]
        ta = np.arcsin(np.clip((x0 - xc) / rc, -1.0, 1.0))
        tb = np.arcsin(np.clip((x1 - xc) / rc, -1.0, 1.0))
        nodes, weights = np.polynomial.legendre.leggauss(200)
        theta = 0.5 * (ta + tb) + 0.5 * (tb - ta) * nodes[None, :]
        half = rc * np.cos(theta)
        chord = np.clip(np.minimum(yc + half, y1) - np.maximum(yc - half, y0), 0.0, None)
        area[cut] = np.sum(0.5 * (tb - ta) * weights[None, :] * half * chord, axis=1)
    return area


def bulk_porosity(x, y, r, width_m: float, height_m: float, margin_m: float) -> float:
    """Porosity of the window ``margin_m`` inside the vessel ``[0, W] x [0, H]`` [-].

    A flat wall cannot be tiled by disks: the first layer against it is looser than the bulk
    (the whole-vessel porosity exceeds the bulk's by 0.015-0.017 on 20 x 10 mm packings,
    0.009-0.010 on 40 x 20 mm and 0.005 on the paper's 80 x 40 mm, about in proportion to
    perimeter / area). The
    material's porosity is the bulk's, measured like PFC's measurement regions away from the
    walls, with the exact area of the disks cut by the window (:func:`clipped_disk_area`).
    """
    x0, y0, x1, y1 = margin_m, margin_m, width_m - margin_m, height_m - margin_m
    solid = float(np.sum(clipped_disk_area(x, y, r, x0, y0, x1, y1)))
    return 1.0 - solid / ((x1 - x0) * (y1 - y0))


def bulk_porosity_circle(x, y, r, cx: float, cy: float, window_radius_m: float) -> float:
    """Porosity inside the circle of ``window_radius_m`` about ``(cx, cy)`` [-], with the exact
    area of each disk inside it (the lens of two circles; the disk specimen's
    :func:`bulk_porosity`)."""
    x, y, r = (np.asarray(v, float) for v in (x, y, r))
    big = window_radius_m
    d = np.hypot(x - cx, y - cy)
    area = np.where(d + r <= big, math.pi * r**2, 0.0)
    cut = np.flatnonzero((d + r > big) & (d < big + r))
    if len(cut):
        dc, rc = d[cut], r[cut]
        # lens area of circles (big, rc) at distance dc (e.g. Weisstein, "Circle-Circle
        # Intersection", MathWorld, eq. 14)
        a1 = rc**2 * np.arccos(np.clip((dc**2 + rc**2 - big**2) / (2 * dc * rc), -1, 1))
        a2 = big**2 * np.arccos(np.clip((dc**2 + big**2 - rc**2) / (2 * dc * big), -1, 1))
        a3 = 0.5 * np.sqrt(np.clip((-dc + rc + big) * (dc + rc - big) * (dc - rc + big)
                                   * (dc + rc + big), 0, None))
        area[cut] = a1 + a2 - a3
    return 1.0 - float(np.sum(area)) / (math.pi * big**2)


def relax(model: Model, max_steps: int, ratio: float = 1e-3, chunk: int = 200) -> int:
    """Step until the unbalanced-force ratio is below ``ratio``; returns steps taken."""
    steps = 0
    while steps < max_steps:
        model.advance(chunk)
        steps += chunk
        if model.unbalanced_force_ratio() < ratio:
            break
    return steps


def pack_rectangle(spec: "SpecimenSpec", stress_tolerance: float = 0.03,
                   max_servo_steps: int = 60000) -> dict:
    """Pack a rectangular vessel to an isotropic stress (steps 1–5 of the module docstring).

    ``spec`` is a rectangle's :class:`~rocklab.genesis.specimen.SpecimenSpec`: the vessel is its
    ``width_mm`` x ``length_mm``, the rest its genesis fields (:meth:`Genesis.of`);
    ``stress_tolerance`` [-] and ``max_servo_steps`` bound the servo.

    Returns
    -------
    dict
        ``x, y, radius`` (m, Morton ordered), ``vessel_width_m``, ``vessel_height_m``,
        ``wall_stresses_pa`` (4,), ``porosity`` (the bulk's, :func:`bulk_porosity`),
        ``vessel_porosity`` (solid over the whole vessel), ``n_floaters_packed`` (before
        elimination), ``n_floaters_reseated``, ``n_floaters_removed`` (those no admissible
        disk fits), ``n_floaters`` (left), ``steps``.
    """
    _shape(spec, "rectangle")
    return pack_box(spec.width_mm * 1e-3, spec.length_mm * 1e-3,
                    Genesis.of(spec, stress_tolerance, max_servo_steps))


def pack_box(width_m: float, height_m: float, genesis: Genesis) -> dict:
    """:func:`pack_rectangle` for a vessel of ``width_m`` x ``height_m`` [m] (the block a
    :func:`carve_disk` is cut from); the same fields."""
    g = genesis
    vessel = Vessel(vessel_walls(width_m, height_m), width_m, height_m, 0.0, width_m * height_m,
                    update_servo_areas, vessel_stresses_pa)
    model, radii, steps = _pack(vessel, g)
    walls = model.walls
    w, h = vessel_size(walls)
    sig = vessel_stresses_pa(model)
    out = _reseat_floaters(model, radii, g, float(walls.x0[3]), float(walls.y0[0]),
                           WallBoundary.box(0.0, 0.0, w, h), steps)
    xs, ys, rs = out["x"], out["y"], out["radius"]
    return {
        **out, "vessel_width_m": w, "vessel_height_m": h, "wall_stresses_pa": sig,
        "porosity": bulk_porosity(xs, ys, rs, w, h, 2.0 * g.r_max_m),
        "vessel_porosity": 1.0 - float(np.sum(math.pi * rs**2)) / (w * h),
    }


def _reseat_floaters(model: Model, radii: np.ndarray, genesis: Genesis, shift_x: float,
                     shift_y: float, boundary: WallBoundary, steps: int) -> dict:
    """Step 5 of the module docstring on the packed ``model``, in coordinates shifted by
    ``(-shift_x, -shift_y)``; returns ``x, y, radius`` and the fields every packing reports.

    Growing floaters dynamically and servoing back to sigma_0 does not converge (20 x 10 mm,
    seed 1, 2026-12-13: 36 floaters -> 7 at best -> 25-43 over 12-30 passes), because every
    cycle at sigma_0 frees others; the exact re-seating adds only zero-force contacts.
    """
    p = model.particles
    gap_tol = genesis.installation_gap_ratio * float(np.mean(radii))
    xs, ys, rs, floaters = remove_or_reseat_floaters(p.x - shift_x, p.y - shift_y, p.radius,
                                                     gap_tol, boundary, genesis.r_min_m,
                                                     genesis.r_max_m)
    return {
        "x": xs, "y": ys, "radius": rs,
        "n_floaters_packed": floaters["n_initial"], "n_floaters_reseated": floaters["n_reseated"],
        "n_floaters_removed": floaters["n_removed"], "n_floaters": floaters["n_left"],
        "steps": steps, "installation_stress_converged": bool(model.servo_converged),
    }


def carve_disk(spec: "SpecimenSpec") -> dict:
    """A disk specimen of ``spec`` carved from a packed block: a square vessel of side
    ``diameter_m + 4 r_max_m`` packed by :func:`pack_box` (the same procedure and fields), then
    only the disks whose centres lie within ``diameter_m / 2`` of the block's centre kept. The rim is a
    cut through the packing, as a core drilled from a block or a disk cut from a bigger
    bonded-particle specimen, where :func:`pack_disk` gives a packed wall surface; the margin of
    2 ``r_max`` each side keeps the block's own walls out of the disk.

    Returns
    -------
    dict
        As :func:`pack_disk`: ``x, y`` with the centre at ``(diameter_m / 2, diameter_m / 2)``
        (block order, Morton), ``vessel_diameter_m`` the carved diameter, ``porosity`` the bulk's
        inside ``diameter_m / 2 - 2 r_max``; plus ``carved_from_side_m`` and
        ``carved_particles`` / ``block_particles``.
    """
    _shape(spec, "disk")
    g = Genesis.of(spec)
    diameter_m, r_max_m = spec.diameter_mm * 1e-3, g.r_max_m
    side = diameter_m + 4.0 * r_max_m
    block = pack_box(side, side, g)
    cx, cy = 0.5 * block["vessel_width_m"], 0.5 * block["vessel_height_m"]
    rad = 0.5 * diameter_m
    keep = (block["x"] - cx) ** 2 + (block["y"] - cy) ** 2 <= rad * rad
    xs = block["x"][keep] - cx + rad
    ys = block["y"][keep] - cy + rad
    rs = block["radius"][keep]
    out = {k: v for k, v in block.items()
           if k not in ("x", "y", "radius", "vessel_width_m", "vessel_height_m", "porosity",
                        "vessel_porosity")}
    out.update(x=xs, y=ys, radius=rs, vessel_diameter_m=diameter_m, carved_from_side_m=side,
               carved_particles=int(keep.sum()), block_particles=int(keep.size),
               porosity=bulk_porosity_circle(xs, ys, rs, rad, rad, rad - 2.0 * r_max_m),
               vessel_porosity=1.0 - float(np.sum(math.pi * rs ** 2)) / (math.pi * rad * rad))
    return out


#: facets of the polygonal vessel of a disk specimen: a 32-gon circumscribed about the disk
#: departs from the circle by at most 1 - cos(pi / 32) = 0.48 % of its radius (0.1 mm on the
#: Brazilian D = 40 mm, a quarter of a mean particle radius)
DISK_VESSEL_FACETS = 32
DISK_SERVO_GAIN = 0.8


def disk_vessel_walls(radius_m: float, facets: int = DISK_VESSEL_FACETS) -> Walls:
    """A regular polygon of ``facets`` walls circumscribed about the circle of ``radius_m``
    centred at ``(radius_m, radius_m)``; each facet reaches half a facet past its corners so
    the facets still close the vessel when the servo moves them apart."""
    half = radius_m * math.tan(math.pi / facets)
    p0, p1, normals = [], [], []
    for k in range(facets):
        phi = 2 * math.pi * k / facets
        ox, oy = math.cos(phi), math.sin(phi)  # outward normal of facet k
        mx, my = radius_m + radius_m * ox, radius_m + radius_m * oy
        tx, ty = -oy, ox
        p0.append((mx - 2 * half * tx, my - 2 * half * ty))
        p1.append((mx + 2 * half * tx, my + 2 * half * ty))
        normals.append((-ox, -oy))
    return Walls.create(p0, p1, normals)


def disk_vessel_apothems(walls: Walls, radius_m: float) -> np.ndarray:
    """Distance of each facet from the vessel's centre ``(radius_m, radius_m)`` [m]."""
    return walls.nx * (radius_m - walls.x0) + walls.ny * (radius_m - walls.y0)


def pack_disk(spec: "SpecimenSpec", stress_tolerance: float = 0.03,
              max_servo_steps: int = 300000) -> dict:
    """Pack a disk specimen in a polygonal vessel (PFC's cylindrical vessel, in 2D).

    ``spec`` is a disk's :class:`~rocklab.genesis.specimen.SpecimenSpec` (``diameter_mm`` and
    its genesis fields); ``stress_tolerance`` [-] and ``max_servo_steps`` bound the servo.

    The facets carry one or two contacts each on small disks, so the servo settles slowly
    (12 mm disks, seeds 1-3: 116,000-182,000 steps, against under 60,000 for a rectangle).

    The same steps as :func:`pack_rectangle`, with placement inside the circle and a vessel of
    :data:`DISK_VESSEL_FACETS` servo-controlled facets, so the rim is a packed wall surface
    rather than a cut through a bigger packing.

    Returns
    -------
    dict
        As :func:`pack_rectangle`, with ``vessel_diameter_m`` (twice the mean facet distance
        from the centre) and ``vessel_apothem_range_m`` (nearest and farthest facet) instead
        of width and height; ``x, y`` put the centre at ``(vessel_diameter_m / 2,
        vessel_diameter_m / 2)``; ``wall_stresses_pa`` is the mean, least and largest facet
        stress.
    """
    _shape(spec, "disk")
    g = Genesis.of(spec, stress_tolerance, max_servo_steps)
    diameter_m = spec.diameter_mm * 1e-3
    rad = 0.5 * diameter_m
    facets = DISK_VESSEL_FACETS
    tan = math.tan(math.pi / facets)  # a facet of a regular N-gon of apothem a is 2 a tan(pi/N)

    def refresh_areas(walls: Walls, t: float) -> None:
        walls.servo_area_m2[:] = 2 * float(np.mean(disk_vessel_apothems(walls, rad))) * tan * t

    def stresses(model: Model) -> np.ndarray:
        return wall_normal_forces_n(model) / model.walls.servo_area_m2

    model, radii, steps = _pack(Vessel(disk_vessel_walls(rad, facets), diameter_m, diameter_m,
                                       rad, facets * rad**2 * tan, refresh_areas, stresses,
                                       servo_gain=DISK_SERVO_GAIN), g)
    sig = stresses(model)
    apothem = disk_vessel_apothems(model.walls, rad)
    a_mean = float(np.mean(apothem))
    shift = rad - a_mean  # centre the specimen in [0, 2 a_mean]^2
    out = _reseat_floaters(model, radii, g, shift, shift,
                           WallBoundary.from_walls(model.walls, shift, shift), steps)
    xs, ys, rs = out["x"], out["y"], out["radius"]
    return {
        **out, "vessel_diameter_m": 2 * a_mean,
        # the facets servo one by one, so the polygon is not quite regular
        "vessel_apothem_range_m": [float(apothem.min()), float(apothem.max())],
        "wall_stresses_pa": np.array([sig.mean(), sig.min(), sig.max()]),
        "porosity": bulk_porosity_circle(xs, ys, rs, a_mean, a_mean, a_mean - 2.0 * g.r_max_m),
        "vessel_porosity": 1.0 - float(np.sum(math.pi * rs**2)) / (float(np.sum(apothem**2)) * tan),
    }


#: the genesis procedures (``SpecimenSpec.genesis``)
PROCEDURES = ("servo", "distribute", "distribute_servo")
#: distribute: steps of calming (velocities zeroed every CALM_INTERVAL steps) before relaxing
CALM_STEPS = 3000
CALM_INTERVAL = 10


def _distribute(vessel: Vessel, radii: np.ndarray, rng: np.random.Generator,
                genesis: Genesis) -> tuple[Model, np.ndarray, int]:
    """PFC 5's ``ball distribute`` then cycling to equilibrium in a fixed vessel (Itasca, PFC
    5.0 command reference, ``ball distribute``: balls at random positions, overlaps allowed, at
    the porosity asked; then ``cycle ... calm``, ``solve``): full-size disks at uniform random
    centres inside the vessel, calmed (velocities zeroed every :data:`CALM_INTERVAL` steps for
    :data:`CALM_STEPS` steps) and relaxed frictionlessly with the walls fixed. The vessel's
    stress is whatever the porosity gives: no servo. Returns the model, radii and steps."""
    g = genesis
    walls, circle_radius_m = vessel.walls, vessel.circle_radius_m
    width_m, height_m, thickness_m = vessel.width_m, vessel.height_m, g.thickness_m
    n = len(radii)
    if circle_radius_m > 0.0:  # uniform in the disk of radius (R - r) about the centre
        rad = (circle_radius_m - radii) * np.sqrt(rng.random(n))
        ang = 2.0 * math.pi * rng.random(n)
        x = 0.5 * width_m + rad * np.cos(ang)
        y = 0.5 * height_m + rad * np.sin(ang)
    else:
        x = radii + (width_m - 2 * radii) * rng.random(n)
        y = radii + (height_m - 2 * radii) * rng.random(n)
    order = morton_order(x, y, 2 * g.r_max_m)
    x, y, radii = x[order], y[order], radii[order]
    particles = Particles.create(x, y, radii, g.density_kg_m3, thickness_m)
    mat = linear.material_si(emod_pa=g.packing_emod_pa, kratio=1.0, friction=0.0)
    model = Model(particles, walls, mat, RunControl(damping=0.7, skin_m=0.2 * g.r_min_m,
                                                    velocity_limit_m_s=1e4), thickness_m)
    steps = 0
    while steps < CALM_STEPS:  # the overlaps of random placement release a lot of energy
        model.advance(CALM_INTERVAL)
        steps += CALM_INTERVAL
        particles.vx[:] = 0.0
        particles.vy[:] = 0.0
        particles.omega[:] = 0.0
    steps += relax(model, 60000, ratio=1e-3)
    model.servo_converged = False  # no installation stress was servoed to
    return model, radii, steps


def _pack(vessel: Vessel, genesis: Genesis) -> tuple[Model, np.ndarray, int]:
    """Steps 1-4 of the module docstring in ``vessel`` (``servo``), or :func:`_distribute`
    (``distribute``); returns the model, radii and steps."""
    g = genesis
    walls, circle_radius_m = vessel.walls, vessel.circle_radius_m
    density_kg_m3, thickness_m, r_max_m = g.density_kg_m3, g.thickness_m, g.r_max_m
    procedure = g.procedure
    if procedure not in PROCEDURES:
        raise ValueError(f"genesis: must be one of {', '.join(PROCEDURES)} (got {procedure!r})")
    rng = np.random.default_rng(g.seed)
    radii = draw_radii(rng, (1.0 - g.porosity) * vessel.area_m2, g.r_min_m, r_max_m)
    if procedure in ("distribute", "distribute_servo"):
        model, radii, steps = _distribute(vessel, radii, rng, g)
        if procedure == "distribute_servo":
            steps += _servo_stage(model, vessel, g)
        return model, radii, steps
    uniform = rng.random((len(radii) * 200, 2))
    x, y, placed = _place_random(vessel.width_m, vessel.height_m, 0.5 * radii, uniform, 200,
                                 circle_radius_m)
    if placed < len(radii):
        raise RuntimeError(
            f"genesis: placed only {placed} of {len(radii)} particles at half size; porosity "
            f"{g.porosity} is too low for random placement")
    order = morton_order(x, y, 2 * r_max_m)
    x, y, radii = x[order], y[order], radii[order]
    particles = Particles.create(x, y, 0.5 * radii, density_kg_m3, thickness_m)
    mat = linear.material_si(emod_pa=g.packing_emod_pa, kratio=1.0, friction=0.0)
    model = Model(particles, walls, mat, RunControl(damping=0.7, skin_m=0.2 * g.r_min_m,
                                                    velocity_limit_m_s=1e4), thickness_m)
    steps = 0
    # radius expansion: half to full size in 40 stages (overlaps stay below ~2 % of R)
    # (measured on 20 x 10 mm, seeds 1-4: 120 stages, 600 steps per stage or damping 0.2 move
    # the mean bulk porosity by under 0.004, within the seed scatter)
    stages = 40
    for k in range(1, stages + 1):
        scale = 0.5 * 2.0 ** (k / stages)
        _set_radii(particles, radii * scale, density_kg_m3, thickness_m)
        model.request_rebuild()
        model.advance(150)
        steps += 150
    steps += relax(model, 20000, ratio=1e-2)
    steps += _servo_stage(model, vessel, g)
    return model, radii, steps


def _servo_stage(model: Model, vessel: Vessel, genesis: Genesis) -> int:
    """Step 4: servo the vessel walls to the installation stress; returns the steps."""
    walls = vessel.walls
    walls.servo[:] = 1
    walls.servo_target_pa[:] = genesis.installation_stress_pa
    walls.servo_gain[:] = vessel.servo_gain
    walls.servo_vmax_m_s[:] = 0.2
    return _servo_to_stress(model, genesis.installation_stress_pa, genesis.stress_tolerance,
                            genesis.max_servo_steps, vessel.refresh_areas, vessel.stresses)


def _set_radii(particles: Particles, radii: np.ndarray, density: float, thickness: float) -> None:
    particles.radius[:] = radii
    particles.mass[:] = density * math.pi * radii**2 * thickness
    particles.inertia[:] = 0.5 * particles.mass * radii**2


def _servo_to_stress(model: Model, target_pa: float, tolerance: float, max_steps: int,
                     refresh_areas=None, stresses=None) -> int:
    """Run the wall servo until the mean wall stress is ``target_pa`` within ``tolerance``.

    ``refresh_areas(walls, thickness)`` and ``stresses(model)`` default to the rectangular
    vessel's (:func:`update_servo_areas`, :func:`vessel_stresses_pa`).
    """
    refresh_areas = refresh_areas or update_servo_areas
    stresses = stresses or vessel_stresses_pa
    steps = 0
    settled = 0
    model.servo_converged = False
    while steps < max_steps:
        refresh_areas(model.walls, model.thickness_m)
        model.advance(200, record_walls=True)
        steps += 200
        sig = stresses(model)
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
