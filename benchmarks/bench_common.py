"""Shared set-up for the engine benchmarks (not part of the rocklab package).

Everything here drives the engine only through its public Python face
(:class:`rocklab.engine.model.Model`, :mod:`rocklab.engine.state`, :mod:`rocklab.genesis`).

Caches: the numba cache goes to ``NUMBA_CACHE_DIR`` (default ``/tmp/nb_bench``) and generated
specimens to ``ROCKLAB_CACHE_DIR`` (default ``/tmp/rocklab_bench_cache``); both are set here,
before numba is imported, unless the caller already set them.
"""
from __future__ import annotations

import copy
import json
import math
import os
import platform
import resource
import statistics
import time
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", "/tmp/nb_bench")
os.environ.setdefault("ROCKLAB_CACHE_DIR", "/tmp/rocklab_bench_cache")
# the engine kernel is serial; keep any threaded library single-threaded as well
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

REPO = Path(__file__).resolve().parents[1]

import numpy as np  # noqa: E402

from rocklab.contact.parallel_bond import MODEL as PB_MODEL, ParallelBondParams  # noqa: E402
from rocklab.engine.model import Model  # noqa: E402
from rocklab.contact.law import ContactMaterial  # noqa: E402
from rocklab.engine.state import Particles, RunControl, Walls  # noqa: E402

#: the YADE baseline's packing (10,000 disks, ``x y r`` rows in metres)
# the shared reference folder lies beside the repository (../shared from its root)
YADE_PACKING = Path(os.environ.get(
    "ROCKLAB_BENCH_PACKING",
    Path(__file__).resolve().parents[2] / "shared" / "bench" / "pack2d_N10000.txt"))
#: periodic cell of that packing (yade_bench2d.py: W = sqrt(N pi rMean^2 (1+fuzz^2/3)/0.55/2), H = 2W)
YADE_CELL_W = math.sqrt(10000 * math.pi * 1e-3**2 * (1 + 0.25**2 / 3) / 0.55 / 2.0)
YADE_CELL_H = 2.0 * YADE_CELL_W

#: Table 6, step 6 of the paper (parallel-bond material)
TABLE6_STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
                    strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0,
                    pb_radius_multiplier=1.3)
#: "unbreakable" strength used for the elastic throughput runs [MPa]: the parallel bond's cap
#: (10 GPa, ParallelBondParams), far beyond any stress of a benchmark's strain, so nothing breaks
UNBREAKABLE_MPA = 1.0e4

BOND_FACTOR = 1.05  # bond every pair with d < 1.05 (R1 + R2), as yade_bench2d.py


# ---------------------------------------------------------------------------------------------
def machine_info() -> dict:
    import numba

    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "engine": engine_fingerprint(),
        "cpu_model": cpu,
        "n_cpus": os.cpu_count(),
        "hostname": platform.node(),
        "python": platform.python_version(),
        "numba_version": numba.__version__,
        "numpy_version": np.__version__,
        "loadavg_at_start": list(os.getloadavg()),
    }


ENGINE_FILES = ("rocklab/engine/kernel.py", "rocklab/engine/kernel_template.py",
                "rocklab/engine/model.py", "rocklab/engine/state.py", "rocklab/contact/law.py",
                "rocklab/contact/linear.py", "rocklab/contact/parallel_bond.py",
                "rocklab/genesis/specimen.py", "rocklab/genesis/packing.py")


def engine_fingerprint() -> dict:
    """git HEAD, whether the engine files differ from it, and a hash of their current text.

    The working tree can change between runs (uncommitted engine work): the hash tells which
    engine a figure was measured on.
    """
    import hashlib
    import subprocess

    h = hashlib.sha256()
    for f in ENGINE_FILES:
        try:
            h.update((REPO / f).read_bytes())
        except OSError:
            h.update(b"<missing>")
    out = {"files_sha256_12": h.hexdigest()[:12]}
    try:
        out["git_head"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                         capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", *ENGINE_FILES],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        out["engine_files_modified_vs_head"] = bool(dirty)
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def emit_json(out: dict, path=None) -> dict:
    """Print ``out`` as indented JSON and, with ``path``, write the same text there."""
    text = json.dumps(out, indent=1)
    print(text)
    if path:
        Path(path).write_text(text + "\n")
    return out


def peak_rss_mb() -> float:
    """Peak resident set size of this process [MiB] (Linux ru_maxrss is in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def stats(values) -> dict:
    v = [float(a) for a in values]
    return {"median": statistics.median(v), "min": min(v), "max": max(v)}


# ---------------------------------------------------------------------------------------------
#: a flat-jointed counterpart of the step-6 material for the engine benchmarks: the same
#: particle modulus and stiffness ratio, two elements per interface (PFC2D's default)
FLAT_JOINT_BENCH = dict(emod_gpa=17.5, kratio=2.1, fj_tensile_mpa=85.0, fj_cohesion_mpa=68.0,
                        fj_friction_angle_deg=30.0, friction=0.5, fj_radius_multiplier=1.0,
                        fj_elements=2)


def material(strong: bool, model: str = "parallel_bond") -> ContactMaterial:
    """Table 6 step-6 parallel-bond material (or its flat-jointed counterpart,
    :data:`FLAT_JOINT_BENCH`); ``strong``: bond strengths set to 1 TPa."""
    if model == "flat_joint":
        from rocklab.contact.flat_joint import MODEL as FJ_MODEL

        kw = dict(FLAT_JOINT_BENCH)
        if strong:
            kw["fj_tensile_mpa"] = kw["fj_cohesion_mpa"] = 1e3  # 1 GPa: the flat joint's cap
        return FJ_MODEL.material(FJ_MODEL.Params(**kw))
    kw = dict(TABLE6_STEP6)
    if strong:
        kw["pb_tensile_mpa"] = UNBREAKABLE_MPA
    return PB_MODEL.material(ParallelBondParams(**kw))


def read_packing(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = np.loadtxt(path, ndmin=2)
    return d[:, 0].copy(), d[:, 1].copy(), d[:, 2].copy()


def morton_sorted(x, y, r):
    from rocklab.genesis.packing import morton_order

    o = morton_order(x, y, 2.0 * float(r.max()))
    return x[o], y[o], r[o]


def bond_pairs(x, y, r, factor: float = BOND_FACTOR) -> np.ndarray:
    """Pairs (i < j), sorted, with centre distance < ``factor`` (R_i + R_j)."""
    from scipy.spatial import cKDTree

    tree = cKDTree(np.column_stack([x, y]))
    cand = tree.query_pairs(factor * 2.0 * float(r.max()), output_type="ndarray")
    if len(cand) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    i, j = cand[:, 0], cand[:, 1]
    d = np.hypot(x[j] - x[i], y[j] - y[i])
    pairs = np.sort(cand[d < factor * (r[i] + r[j])], axis=1).astype(np.int64)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def skin_for_bonds(r: np.ndarray, factor: float = BOND_FACTOR) -> float:
    """Verlet skin large enough that every pair closer than ``factor`` (R_i+R_j) is a candidate.

    The largest bondable gap is ``(factor - 1) * 2 R_max``; the skin is 20 % above it (and never
    below the engine default 0.2 R_min). For pack2d_N10000 (R_max = 1.551 mm) that is
    0.05 * 3.102 mm * 1.2 = 0.186 mm.
    """
    need = (factor - 1.0) * 2.0 * float(r.max())
    return max(1.2 * need, 0.2 * float(r.min()))


def set_particle_platens(model: Model, band_m: float, steps: int, strain: float = 0.002) -> dict:
    """Bottom and top rows become velocity-prescribed platen particles (fixed = 1|2|4 = 7).

    Particles whose centre lies within ``band_m`` of the lowest / highest centre are platens,
    as in yade_bench2d.py (``blockedDOFs='xyzXYZ'``). The bottom row is held; the top row moves
    down so that ``steps`` steps of the current timestep add ``strain`` axial strain over the
    centre-to-centre height. Returns a description.
    """
    p = model.particles
    model.prepare()
    dt = model.timestep_s
    ymin, ymax = float(p.y.min()), float(p.y.max())
    bottom = p.y < ymin + band_m
    top = p.y > ymax - band_m
    v = strain * (ymax - ymin) / (steps * dt)
    p.fixed[bottom | top] = 7
    p.vx[bottom | top] = 0.0
    p.vy[bottom | top] = 0.0
    p.omega[bottom | top] = 0.0
    p.vy[top] = -v
    return {"n_platen_bottom": int(bottom.sum()), "n_platen_top": int(top.sum()),
            "platen_band_m": band_m, "platen_velocity_m_s": v, "timestep_s": dt,
            "strain_per_timed_run": strain, "height_m": ymax - ymin}


def packing_model(x, y, r, mat: ContactMaterial, density: float = 2650.0,
                  control: RunControl | None = None) -> tuple[Model, dict]:
    """Bonded model of a packing: every pair closer than 1.05 (R1+R2) gets a parallel bond."""
    skin = skin_for_bonds(r)
    control = control or RunControl(damping=0.7, skin_m=skin)
    particles = Particles.create(x, y, r, density, 1.0)
    model = Model(particles, Walls.empty(), mat, control, 1.0)
    pairs = bond_pairs(x, y, r)
    nb = model.install_bonds(0.0, np.random.default_rng(0), pairs=pairs)
    assert nb == len(pairs), (nb, len(pairs))
    return model, {"n_bonds_installed": nb, "skin_m": skin}


def paper_specimen():
    from rocklab.genesis.specimen import SpecimenSpec, get_specimen

    return get_specimen(SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40))


def paper_model(strong: bool = False, relax_steps: int = 20000) -> tuple[Model, dict]:
    """The paper's 80 x 40 mm specimen with the Table 6 step-6 material, bonded and relaxed."""
    from rocklab.genesis.specimen import build_model

    t0 = time.perf_counter()
    spec = paper_specimen()
    t1 = time.perf_counter()
    model = build_model(spec, material(strong), RunControl(damping=0.7), seed=0,
                        relax_steps=relax_steps)
    t2 = time.perf_counter()
    return model, {"specimen": spec, "genesis_or_cache_s": t1 - t0, "build_relax_s": t2 - t1,
                   "n_bonds_installed": len(spec.bond_pairs),
                   "skin_m": model.engine_params().skin_m}


def n_active_contacts(model: Model) -> int:
    """Bonded (intact) or touching (overlap > 0) pairs in the live contact list."""
    c = model.contacts
    if c.count == 0:
        return 0
    *_, overlap = model.contact_geometry()
    bonded = model.intact_bonds()
    return int(np.count_nonzero(bonded | (overlap > 0.0)))


def timed_advance(model: Model, steps: int, sample_every: int = 100,
                  cpu_clock=time.thread_time) -> dict:
    """Advance ``steps`` steps in chunks of ``sample_every``; only ``advance()`` is timed.

    Between chunks (outside the timer) the live and active contact counts are sampled; the
    reported counts are their averages over the samples (start, each chunk end). ``cpu_s`` is
    ``cpu_clock`` over the same calls: the calling thread's CPU time by default (on a shared
    machine ``wall_s - cpu_s`` is time the process was descheduled), ``time.process_time`` for
    a kernel that runs on several threads.
    """
    live, active = [model.contacts.count], [n_active_contacts(model)]
    r0, b0 = model.n_rebuilds, len(model.cracks)
    wall = 0.0
    cpu = 0.0
    done = 0
    while done < steps:
        k = min(sample_every, steps - done)
        c0 = cpu_clock()
        t0 = time.perf_counter()
        model.advance(k)
        wall += time.perf_counter() - t0
        cpu += cpu_clock() - c0
        done += k
        live.append(model.contacts.count)
        active.append(n_active_contacts(model))
    return {"wall_s": wall, "cpu_s": cpu, "steps": steps, "n_contacts": float(np.mean(live)),
            "n_active_contacts": float(np.mean(active)), "n_rebuilds": model.n_rebuilds - r0,
            "n_bond_breaks": len(model.cracks) - b0}


def clone(model: Model) -> Model:
    return copy.deepcopy(model)


def tiled_square(n_target: int, order: str = "morton", path=None):
    """A square window holding ~``n_target`` disks cut from the periodic YADE packing, tiled.

    pack2d_N10000.txt holds the wrapped positions of a *periodic* packing (cell
    ``YADE_CELL_W x YADE_CELL_H``), so copies of it shifted by whole cells continue it without
    seams. The window side is ``sqrt(n_target / number density)``; the disks whose centres lie
    inside it are kept (same radius distribution 0.93-1.55 mm, packing fraction 0.847, ~2.3
    bondable pairs per disk at any N). ``order``: 'morton' (what rocklab genesis produces) or
    'file' (tile by tile in the file's random order).
    """
    x0, y0, r0 = read_packing(path or YADE_PACKING)
    w, h = YADE_CELL_W, YADE_CELL_H
    dens = len(x0) / (w * h)
    side = math.sqrt(n_target / dens)
    nx, ny = int(math.ceil(side / w)), int(math.ceil(side / h))
    xs, ys, rs = [], [], []
    for a in range(nx):
        for b in range(ny):
            xs.append(x0 + a * w)
            ys.append(y0 + b * h)
            rs.append(r0)
    x, y, r = np.concatenate(xs), np.concatenate(ys), np.concatenate(rs)
    keep = (x < side) & (y < side)
    x, y, r = x[keep], y[keep], r[keep]
    if order == "morton":
        x, y, r = morton_sorted(x, y, r)
    return x, y, r, side
