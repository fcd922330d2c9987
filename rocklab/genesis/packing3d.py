"""Material genesis in 3D (issue 31 item 2): the 2D genesis' steps (:mod:`rocklab.genesis.packing`,
after Potyondy & Cundall 2004 §3.1 and Potyondy 2017's fistPkg) with spheres.

1. radii drawn uniformly in ``[R_min, R_max]`` until the solid volume reaches ``(1 - n) V`` of
   the vessel (``n`` the target porosity);
2. random sequential addition at half the radii without overlap, inside the vessel;
3. radius expansion to full size in 40 stages of 150 steps, relaxed frictionlessly inside rigid
   vessel walls (the 2D schedule);
4. servo of every vessel wall to the isotropic installation stress ``sigma_0`` (PFC's servo,
   ``v = G (sigma_target - sigma)``, :class:`~rocklab.engine.state3d.Walls3`);
5. the pairs with a gap below ``installation_gap_ratio`` times the mean radius are recorded as
   bondable (a material installs its bonds on them).

Vessels: a box of six walls (a prism specimen), and a regular prism of :data:`FACETS` planar
facets about the z axis closed by two end walls (a cylinder, and the Brazilian disk of thickness
``t``), as PFC3D's cylindrical vessel approximated by planes (the 2D disk's vessel is a 32-gon,
:data:`rocklab.genesis.packing.DISK_VESSEL_FACETS`). The specimen's axis is z.

Floaters (fewer than 3 contacts within the installation gap, walls included: fistPkg's
criterion, the 2D genesis' ``N_f = 3``) are counted, not re-seated: the 2D re-seating
(:mod:`rocklab.genesis.floaters`) has no 3D counterpart yet.

The bulk porosity is measured in a window ``2 R_max`` inside the walls, by sampling points
(:func:`bulk_porosity3`).
"""
from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np
from numba import njit

from rocklab.contact import linear3d
from rocklab.engine.model3d import Model3D
from rocklab.engine.state import RunControl
from rocklab.engine.state3d import Particles3, Walls3
from rocklab.genesis.packing import Genesis, relax

#: facets of the cylindrical vessel (a regular prism of planes about the axis)
FACETS = 24
#: the servo's factor ``a`` of the vessel walls (the 2D rectangle's)
SERVO_GAIN = 0.3
#: the unbalanced-force ratio (Model.unbalanced_force_ratio) the servo must also settle below.
#: 2D uses 2e-2; a frictionless sphere packing at 0.1 MPa keeps rearranging: on a 5 x 5 x 8 mm
#: prism (seed 1) it hovered at 0.014-0.030 while servoed at the stress and at 0.013-0.038 with
#: the walls then held fixed (2026-12-25), so 2e-2 is met only by chance
UNBALANCED_RATIO = 5e-2
#: radius expansion: stages from half to full size, and steps per stage (the 2D schedule)
EXPANSION_STAGES = 40
EXPANSION_STEPS = 150


class Vessel3(NamedTuple):
    """A vessel: its walls, where placement draws from, its volume and its servo areas."""

    walls: Walls3
    kind: str  #: "box" or "prism" (the faceted cylinder)
    size_m: tuple  #: box (W, D, H); prism (radius, length)
    volume_m3: float
    #: ``refresh_areas(walls)``: each wall's servo area for the vessel's present size [m^2]
    refresh_areas: Callable


def box_vessel(width_m: float, depth_m: float, height_m: float) -> Vessel3:
    """Six walls bounding ``[0, W] x [0, D] x [0, H]`` (x, y, z), inward normals."""
    walls = Walls3.create(
        [(0, 0, 0), (width_m, 0, 0), (0, 0, 0), (0, depth_m, 0), (0, 0, 0), (0, 0, height_m)],
        [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)])

    def refresh_areas(w: Walls3) -> None:
        a = w.px[1] - w.px[0]
        b = w.py[3] - w.py[2]
        c = w.pz[5] - w.pz[4]
        w.servo_area_m2[:] = (b * c, b * c, a * c, a * c, a * b, a * b)

    return Vessel3(walls, "box", (width_m, depth_m, height_m), width_m * depth_m * height_m,
                   refresh_areas)


def prism_vessel(radius_m: float, length_m: float, facets: int = FACETS) -> Vessel3:
    """A regular prism of ``facets`` planes circumscribed about the circle of ``radius_m``
    centred at ``(radius_m, radius_m)`` in x-y, closed by the planes z = 0 and z = ``length_m``.
    Walls 0..facets-1 are the facets, then the bottom and the top."""
    pts, nrm = [], []
    for k in range(facets):
        phi = 2.0 * math.pi * k / facets
        ox, oy = math.cos(phi), math.sin(phi)  # the facet's outward normal
        pts.append((radius_m + radius_m * ox, radius_m + radius_m * oy, 0.5 * length_m))
        nrm.append((-ox, -oy, 0.0))
    pts += [(radius_m, radius_m, 0.0), (radius_m, radius_m, length_m)]
    nrm += [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
    walls = Walls3.create(pts, nrm)
    tan = math.tan(math.pi / facets)  # a facet of a regular N-gon of apothem a is 2 a tan(pi/N)

    def refresh_areas(w: Walls3) -> None:
        a = float(np.mean(prism_apothems(w, radius_m, facets)))
        length = w.pz[facets + 1] - w.pz[facets]
        w.servo_area_m2[:facets] = 2.0 * a * tan * length
        w.servo_area_m2[facets:] = facets * a * a * tan

    return Vessel3(walls, "prism", (radius_m, length_m),
                   facets * radius_m**2 * tan * length_m, refresh_areas)


def prism_apothems(walls: Walls3, radius_m: float, facets: int = FACETS) -> np.ndarray:
    """Distance of each facet from the vessel's axis through ``(radius_m, radius_m)`` [m]."""
    return (walls.nx[:facets] * (radius_m - walls.px[:facets])
            + walls.ny[:facets] * (radius_m - walls.py[:facets]))


def draw_radii3(rng: np.random.Generator, solid_volume_m3: float, r_min: float,
                r_max: float) -> np.ndarray:
    """Radii uniform in ``[r_min, r_max]`` until their spheres' volume reaches
    ``solid_volume_m3`` [m^3] (step 1)."""
    mean_volume = math.pi * (r_max**4 - r_min**4) / (3.0 * (r_max - r_min)) if r_max > r_min \
        else 4.0 / 3.0 * math.pi * r_min**3
    out: list[np.ndarray] = []
    total = 0.0
    while total < solid_volume_m3:
        n = max(16, int(1.1 * (solid_volume_m3 - total) / mean_volume))
        r = rng.uniform(r_min, r_max, n)
        vol = np.cumsum(4.0 / 3.0 * math.pi * r**3)
        keep = int(np.searchsorted(vol, solid_volume_m3 - total)) + 1
        keep = min(keep, n)
        out.append(r[:keep])
        total += float(vol[keep - 1])
    return np.concatenate(out)


@njit(cache=True)
def _place_random3(kind, size, radii, draws, max_tries):
    """Random sequential addition of spheres (no overlap) inside the vessel: ``kind`` 0 a box
    ``size = (W, D, H)``, 1 a cylinder ``size = (radius, length, 0)`` about the axis through
    ``(radius, radius)``; ``draws`` (M, 3) uniform numbers consumed in order. Returns x, y, z
    and how many spheres were placed (in order; the rest found no room in ``max_tries``)."""
    n = len(radii)
    if kind == 0:
        ext_x, ext_y, ext_z = size[0], size[1], size[2]
    else:
        ext_x, ext_y, ext_z = 2.0 * size[0], 2.0 * size[0], size[1]
    cell = 2.0 * radii.max()
    ncx = int(ext_x / cell) + 1
    ncy = int(ext_y / cell) + 1
    ncz = int(ext_z / cell) + 1
    cap = 32
    grid = -np.ones((ncz, ncy, ncx, cap), dtype=np.int64)
    fill = np.zeros((ncz, ncy, ncx), dtype=np.int64)
    x = np.zeros(n)
    y = np.zeros(n)
    z = np.zeros(n)
    k = 0
    m = len(draws)
    for p in range(n):
        r = radii[p]
        ok = False
        for _ in range(max_tries):
            u = draws[k % m]
            k += 1
            px = r + (ext_x - 2.0 * r) * u[0]
            py = r + (ext_y - 2.0 * r) * u[1]
            pz = r + (ext_z - 2.0 * r) * u[2]
            if kind == 1:
                ox = px - size[0]
                oy = py - size[0]
                if ox * ox + oy * oy > (size[0] - r) * (size[0] - r):
                    continue
            cx = min(int(px / cell), ncx - 1)
            cy = min(int(py / cell), ncy - 1)
            cz = min(int(pz / cell), ncz - 1)
            clash = False
            # the 27 cells about (cx, cy, cz) that exist, in ascending order
            for qz in range(max(cz - 1, 0), min(cz + 2, ncz)):
                for qy in range(max(cy - 1, 0), min(cy + 2, ncy)):
                    for qx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                        for s in range(fill[qz, qy, qx]):
                            q = grid[qz, qy, qx, s]
                            dx = x[q] - px
                            dy = y[q] - py
                            dz = z[q] - pz
                            rr = radii[q] + r
                            if dx * dx + dy * dy + dz * dz < rr * rr:
                                clash = True
                                break
                        if clash:
                            break
                    if clash:
                        break
                if clash:
                    break
            if not clash and fill[cz, cy, cx] < cap:
                x[p] = px
                y[p] = py
                z[p] = pz
                grid[cz, cy, cx, fill[cz, cy, cx]] = p
                fill[cz, cy, cx] += 1
                ok = True
                break
        if not ok:
            return x, y, z, p
    return x, y, z, n


def morton_order3(x: np.ndarray, y: np.ndarray, z: np.ndarray, cell: float) -> np.ndarray:
    """Permutation sorting points along a 3D Morton (Z-order) curve of cells of size ``cell``
    (neighbours in space become neighbours in memory, as in 2D)."""
    def spread(v: np.ndarray) -> np.ndarray:
        v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
        v = (v | (v << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
        v = (v | (v << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
        v = (v | (v << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
        v = (v | (v << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
        v = (v | (v << np.uint64(2))) & np.uint64(0x1249249249249249)
        return v

    ix = np.floor((x - x.min()) / cell)
    iy = np.floor((y - y.min()) / cell)
    iz = np.floor((z - z.min()) / cell)
    code = spread(ix) | (spread(iy) << np.uint64(1)) | (spread(iz) << np.uint64(2))
    return np.argsort(code, kind="stable")


def _set_radii3(p: Particles3, radii: np.ndarray, density: float) -> None:
    p.radius[:] = radii
    p.mass[:] = density * 4.0 / 3.0 * math.pi * radii**3
    p.inertia[:] = 0.4 * p.mass * radii**2


def wall_stresses_pa(model: Model3D) -> np.ndarray:
    """Compressive stress on each wall [Pa]: the normal force averaged over the last
    ``advance(..., record_walls=True)`` (the instantaneous one if none was recorded) over the
    wall's servo area."""
    w = model.walls
    hist = model.last_wall_history
    if len(hist):
        f = hist[:, :, 0:3].mean(axis=0)
        force = -(f[:, 0] * w.nx + f[:, 1] * w.ny + f[:, 2] * w.nz)
    else:
        force = np.array([w.normal_force_n(k) for k in range(len(w))])
    return force / w.servo_area_m2


def pack3d(vessel: Vessel3, genesis: Genesis) -> dict:
    """Steps 1-4 of the module docstring in ``vessel`` with the genesis fields of ``genesis``
    (the 2D :class:`~rocklab.genesis.packing.Genesis`: its ``thickness_m`` and ``procedure``
    are not read); returns ``x, y, z, radius`` [m]
    (Morton ordered), ``wall_stresses_pa`` (mean, least, largest), ``servo_converged``,
    ``vessel_size_m`` (the servoed box W, D, H, or the prism's mean apothem and length),
    ``steps`` and ``n_spheres``."""
    g = genesis
    rng = np.random.default_rng(g.seed)
    radii = draw_radii3(rng, (1.0 - g.porosity) * vessel.volume_m3, g.r_min_m, g.r_max_m)
    half = 0.5 * radii
    kind = 0 if vessel.kind == "box" else 1
    size = np.array(tuple(vessel.size_m) + (0.0,) * (3 - len(vessel.size_m)), dtype=np.float64)
    draws = rng.random((200 * len(radii) + 1000, 3))
    x, y, z, placed = _place_random3(kind, size, half, draws, 200)
    if placed < len(radii):
        raise RuntimeError(f"genesis3d: {len(radii) - placed} of {len(radii)} spheres found no "
                           "room at half size (porosity too low for random placement)")
    order = morton_order3(x, y, z, 2.0 * g.r_max_m)
    x, y, z, radii = x[order], y[order], z[order], radii[order]
    particles = Particles3.create(x, y, z, 0.5 * radii, g.density_kg_m3)
    mat = linear3d.material_si(emod_pa=g.packing_emod_pa, kratio=1.0, friction=0.0)
    walls = vessel.walls
    model = Model3D(particles, walls, mat, RunControl(damping=0.7, skin_m=0.2 * g.r_min_m,
                                                      velocity_limit_m_s=1e4))
    steps = 0
    for k in range(1, EXPANSION_STAGES + 1):
        _set_radii3(particles, radii * 0.5 * 2.0 ** (k / EXPANSION_STAGES), g.density_kg_m3)
        model.request_rebuild()
        model.advance(EXPANSION_STEPS)
        steps += EXPANSION_STEPS
    steps += relax(model, 20000, ratio=1e-2)
    # step 4: every wall servoed to sigma_0
    walls.servo[:] = 1
    walls.servo_target_pa[:] = g.installation_stress_pa
    walls.servo_gain[:] = SERVO_GAIN
    walls.servo_vmax_m_s[:] = 0.2
    settled = 0
    converged = False
    servo_steps = 0
    sig = np.zeros(len(walls))
    ratio = math.inf
    while servo_steps < g.max_servo_steps:
        vessel.refresh_areas(walls)
        model.advance(200, record_walls=True)
        servo_steps += 200
        sig = wall_stresses_pa(model)
        err = abs(float(np.mean(sig)) - g.installation_stress_pa) / g.installation_stress_pa
        ratio = model.unbalanced_force_ratio()
        if err < g.stress_tolerance and ratio < UNBALANCED_RATIO:
            settled += 1
            if settled >= 3:
                converged = True
                break
        else:
            settled = 0
    steps += servo_steps
    p = model.particles
    if vessel.kind == "box":
        size_now = (float(walls.px[1] - walls.px[0]), float(walls.py[3] - walls.py[2]),
                    float(walls.pz[5] - walls.pz[4]))
        origin = (float(walls.px[0]), float(walls.py[2]), float(walls.pz[4]))
    else:
        rad = vessel.size_m[0]
        apothems = prism_apothems(walls, rad)
        a = float(np.mean(apothems))
        nf = len(walls) - 2
        size_now = (a, float(walls.pz[nf + 1] - walls.pz[nf]))
        origin = (rad - a, rad - a, float(walls.pz[nf]))  # the axis moved to (a, a)
    extra = {} if vessel.kind == "box" else {
        # the facets servo one by one, so the polygon is not quite regular (as in 2D)
        "vessel_apothem_range_m": [float(apothems.min()), float(apothems.max())]}
    return {**extra, "x": p.x - origin[0], "y": p.y - origin[1], "z": p.z - origin[2],
            "radius": p.radius.copy(), "wall_stresses_pa": np.array([sig.mean(), sig.min(),
                                                                     sig.max()]),
            "servo_converged": converged, "unbalanced_force_ratio": float(ratio),
            "vessel_size_m": size_now, "steps": steps,
            "n_spheres": int(len(p.x))}


#: sample points of the bulk-porosity estimate (its binomial sd is at most 0.5 / sqrt(N))
POROSITY_SAMPLES = 200_000


def bulk_porosity3(x, y, z, r, vessel_kind: str, size_m: tuple, margin_m: float,
                   samples: int = POROSITY_SAMPLES) -> float:
    """Bulk porosity in the window ``margin_m`` inside the walls: the fraction of ``samples``
    points, uniform in the window (a fixed seed, so the same packing gives the same number),
    that no sphere covers. Box ``size_m = (W, D, H)`` from the origin; prism ``(apothem a,
    length)`` about the axis through ``(a, a)``. Its sampling sd is about 0.001 at 200,000
    points. (A centre count, the spheres whose centres lie in the window, is biased by the
    layering near the walls: 0.28 against 0.36 on a 5 x 5 x 8 mm prism.)"""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(0)
    if vessel_kind == "box":
        w, d, h = size_m
        lo = np.array([margin_m, margin_m, margin_m])
        hi = np.array([w - margin_m, d - margin_m, h - margin_m])
        if np.any(hi <= lo):
            raise ValueError("genesis3d: the specimen is too small for a porosity window "
                             f"{margin_m:.3g} m inside its walls")
        pts = rng.uniform(lo, hi, (samples, 3))
    else:
        a, length = size_m
        rw = a - margin_m
        if rw <= 0 or length <= 2 * margin_m:
            raise ValueError("genesis3d: the specimen is too small for a porosity window "
                             f"{margin_m:.3g} m inside its walls")
        rho = rw * np.sqrt(rng.random(samples))
        phi = 2.0 * math.pi * rng.random(samples)
        pts = np.column_stack([a + rho * np.cos(phi), a + rho * np.sin(phi),
                               rng.uniform(margin_m, length - margin_m, samples)])
    centres = np.column_stack([x, y, z])
    rmax = float(r.max())
    # every sphere covering a point has its centre within R_max of it: at most a few in a packing
    dist, idx = cKDTree(centres).query(pts, k=16, distance_upper_bound=rmax)
    valid = idx < len(r)
    radius = np.where(valid, r[np.minimum(idx, len(r) - 1)], 0.0)
    covered = np.any(valid & (dist < radius), axis=1)
    return 1.0 - float(covered.mean())


def bondable_pairs3(x, y, z, r, gap_m: float) -> np.ndarray:
    """Pairs ``(i, j)``, ``i < j``, lexicographically sorted, whose surface gap is below
    ``gap_m`` [m] (overlaps included): where a material installs its bonds (step 5)."""
    from scipy.spatial import cKDTree

    pts = np.column_stack([x, y, z])
    reach = 2.0 * float(r.max()) + gap_m
    pairs = cKDTree(pts).query_pairs(reach, output_type="ndarray").astype(np.int64)
    if len(pairs) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.sort(pairs, axis=1)
    d = np.linalg.norm(pts[pairs[:, 1]] - pts[pairs[:, 0]], axis=1)
    pairs = pairs[d - r[pairs[:, 0]] - r[pairs[:, 1]] < gap_m]
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def wall_gap_counts(x, y, z, r, vessel_kind: str, size_m: tuple, gap_m: float) -> np.ndarray:
    """Per sphere: how many vessel walls lie within ``gap_m`` of its surface (floaters count
    them as contacts, as in 2D)."""
    if vessel_kind == "box":
        w, d, h = size_m
        dist = np.stack([x, w - x, y, d - y, z, h - z]) - r
    else:
        a, length = size_m
        rho = np.sqrt((x - a) ** 2 + (y - a) ** 2)
        dist = np.stack([a - rho, z, length - z]) - r
    return np.count_nonzero(dist < gap_m, axis=0)
