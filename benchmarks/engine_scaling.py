"""Cost per step versus the number of particles, 1e3 to 1e5 (one core, serial kernel).

Usage::

    python -m benchmarks.engine_scaling [--sizes 1000,2000,...] [--steps 0] [--repeats 3]
        [--order morton|file] [--generator tile|genesis]

Packings (``--generator``):

* ``tile`` (default): square windows cut from the periodic YADE packing
  (../shared/bench/pack2d_N10000.txt) tiled by whole periodic cells, so every N has the same
  radius distribution (0.93-1.55 mm), packing fraction (0.847) and bonds per disk (~2.29); no
  seams, no overlaps beyond those of the packing itself, ready in well under a second even at
  1e5. Particles are Morton-ordered by default (as rocklab genesis orders them).
* ``genesis``: rocklab's own genesis (rocklab.genesis.specimen, square, R_min 0.3 mm,
  R_max/R_min 1.66) -- ~1 min per 10^4 disks, so only for small N as a cross-check.

Each size runs in its own subprocess (so ``ru_maxrss`` is that size's peak memory), set up as in
engine_throughput.py --packing: every pair closer than 1.05 (R1+R2) bonded (bond strengths 1 TPa),
skin 1.2 x the largest bondable gap, particle platens (2 mm bands) with the top moving so
2,000 steps add 0.2 % axial strain, damping 0.7; warm-up 100 steps, then ``--repeats`` timed runs
of ``--steps`` steps (default: 2,000, or 5e7/n_contacts but at least 500 above 2.5e4 contacts),
each from a fresh copy of the warmed-up model. A forced neighbour rebuild is
timed separately (``ms_per_rebuild``).

Prints one JSON line per size ``{n_particles, n_contacts, ms_per_step, ns_per_contact_update,
...}`` and a final JSON line ``{"summary": ...}`` with a linear fit ``ms_per_step = a + b *
n_contacts``, the ratio of ns/contact-update at the largest vs the smallest N (1.0 = perfectly
linear), and the peak memory at the largest N (must stay under 1 GiB).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from benchmarks import bench_common as B

import numpy as np

DEFAULT_SIZES = "1000,2000,5000,10000,20000,50000,100000"


def genesis_square(n_target: int):
    from rocklab.genesis.specimen import SpecimenSpec, get_specimen

    # mean disk area for R uniform in [0.3, 0.498] mm, porosity 0.16
    rmin, rmax = 0.3e-3, 0.3e-3 * 1.66
    mean_a = np.pi * (rmin**2 + rmin * rmax + rmax**2) / 3.0
    side_mm = 1e3 * np.sqrt(n_target * mean_a / 0.84)
    spec = get_specimen(SpecimenSpec(shape="rectangle", length_mm=round(side_mm, 2),
                                     width_mm=round(side_mm, 2)))
    return spec.x, spec.y, spec.radius, spec.width_m


def one_size(n: int, steps: int, repeats: int, order: str, generator: str) -> dict:
    t0 = time.perf_counter()
    if generator == "genesis":
        x, y, r, side = genesis_square(n)
        if order == "file":
            order = "genesis(morton)"
        density = 2950.0
        band = 1.6 * float(np.mean(r))
    else:
        x, y, r, side = B.tiled_square(n, order)
        density = 2650.0
        band = 2.0e-3
    model, info = B.packing_model(x, y, r, B.material(strong=True), density=density)
    plat = B.set_particle_platens(model, band, 2000)
    setup_s = time.perf_counter() - t0
    model.advance(100)
    snap = B.clone(model)
    if steps <= 0:
        steps = int(min(2000, max(500, 5e7 / max(model.contacts.count, 1))))
    runs = [B.timed_advance(B.clone(snap), steps) for _ in range(repeats)]
    # cost of one neighbour rebuild: forced rebuild + 1 step, minus 1 plain step
    m = B.clone(snap)
    m.advance(1)
    t_re, t_pl = [], []
    for _ in range(5):
        m.request_rebuild()
        a = time.perf_counter()
        m.advance(1)
        t_re.append(time.perf_counter() - a)
        a = time.perf_counter()
        m.advance(1)
        t_pl.append(time.perf_counter() - a)
    ms = [1e3 * q["wall_s"] / q["steps"] for q in runs]
    ms_cpu = [1e3 * q["cpu_s"] / q["steps"] for q in runs]
    k = int(np.argsort(ms)[len(ms) // 2])
    nc = runs[k]["n_contacts"]
    na = runs[k]["n_active_contacts"]
    med = float(np.median(ms))
    return {
        "n_particles": len(x),
        "n_contacts": nc,
        "n_active_contacts": na,
        "ms_per_step": med,
        "ms_per_step_stats": B.stats(ms),
        "ms_per_step_cpu": float(np.median(ms_cpu)),
        "ns_per_contact_update_cpu": 1e6 * float(np.median(ms_cpu)) / nc,
        "ns_per_contact_update": 1e6 * med / nc,
        "ns_per_active_contact_update": 1e6 * med / na,
        "n_rebuilds_per_run": [q["n_rebuilds"] for q in runs],
        "ms_per_rebuild": 1e3 * float(np.median(t_re) - np.median(t_pl)),
        "steps": steps, "repeats": repeats, "order": order, "generator": generator,
        "side_m": side, "n_bonds": info["n_bonds_installed"], "skin_m": info["skin_m"],
        "platen_velocity_m_s": plat["platen_velocity_m_s"], "timestep_s": plat["timestep_s"],
        "setup_s": setup_s,
        "peak_rss_mb": B.peak_rss_mb(),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default=DEFAULT_SIZES)
    ap.add_argument("--steps", type=int, default=0,
                    help="timed steps per run; 0 (default): 2000, fewer above 2.5e4 contacts "
                         "(5e7 / n_contacts, at least 500) to keep a run short")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--order", choices=("morton", "file"), default="morton")
    ap.add_argument("--generator", choices=("tile", "genesis"), default="tile")
    ap.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one is not None:
        print(json.dumps(one_size(a.one, a.steps, a.repeats, a.order, a.generator)))
        return
    sizes = [int(float(s)) for s in a.sizes.split(",")]
    rows = []
    for n in sizes:
        cmd = [sys.executable, "-m", "benchmarks.engine_scaling", "--one", str(n),
               "--steps", str(a.steps), "--repeats", str(a.repeats), "--order", a.order,
               "--generator", a.generator]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=B.REPO).stdout
        row = json.loads(out.strip().splitlines()[-1])
        rows.append(row)
        print(json.dumps(row), flush=True)
    nc = np.array([r["n_contacts"] for r in rows])
    lo, hi = rows[int(np.argmin(nc))], rows[int(np.argmax(nc))]
    summary = {"fit": "ms_per_step = a + b * n_contacts (least squares over the sizes)"}
    for tag, key in (("", "ms_per_step"), ("_cpu", "ms_per_step_cpu")):
        ms = np.array([r[key] for r in rows])
        A = np.column_stack([np.ones_like(nc), nc])
        (a0, b1), *_ = np.linalg.lstsq(A, ms, rcond=None)
        pred = a0 + b1 * nc
        r2 = (1.0 - float(np.sum((ms - pred) ** 2) / np.sum((ms - ms.mean()) ** 2))
              if len(ms) > 2 else 1.0)
        summary.update({
            f"a_ms{tag}": float(a0), f"b_ns_per_contact{tag}": float(1e6 * b1), f"r2{tag}": r2,
            f"max_rel_residual{tag}": float(np.max(np.abs(ms - pred) / ms)),
            f"ns_per_contact_ratio_largest_vs_smallest{tag}":
                (hi[key] / hi["n_contacts"]) / (lo[key] / lo["n_contacts"]),
        })
    summary.update({
        "smallest_n": lo["n_particles"], "largest_n": hi["n_particles"],
        "peak_rss_mb_largest": hi["peak_rss_mb"],
        "peak_rss_under_1GiB": hi["peak_rss_mb"] < 1024.0,
        "order": a.order, "generator": a.generator,
        "machine": B.machine_info(),
    })
    print(json.dumps({"summary": summary}))


if __name__ == "__main__":
    main()
