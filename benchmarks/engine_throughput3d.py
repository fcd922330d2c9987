"""3D engine throughput on the YADE baseline's sphere packing (issue 31 item 5, speed).

Usage::

    python -m benchmarks.engine_throughput3d [--packing FILE] [--steps N] [--repeats R] \
        [--order morton|file] [--threads K] [--json]

which is ``python -m benchmarks.engine_throughput --packing ../shared/bench/pack3d_N10000.txt
--steps 1000 ...``: that command reads a 4-column packing with this module's :func:`build`.

It mirrors ``../shared/bench/yade_bench3d.py``: the spheres of ``pack3d_N10000.txt`` (``x y z
r`` rows, metres), every pair closer than 1.05 (R1 + R2) bonded with a 3D parallel bond
(:mod:`rocklab.contact.parallel_bond3d`: the Table 6 step-6 moduli, bond strengths 1e4 MPa so
nothing breaks), density 2650 kg/m3, local damping 0.7, the spheres within 2 mean radii of the
lowest and highest centre velocity-prescribed as platens (YADE's ``blockedDOFs='xyzXYZ'``), the
top moving down so that each timed run adds 0.2 % axial strain (z), the engine's automatic
timestep. ``--order morton`` (default) re-orders the spheres along a 3D Morton curve first, as
rocklab's 3D genesis does.

Timing as :mod:`benchmarks.engine_throughput`: JIT compile (or cache load) + 100 warm-up steps,
a snapshot, then every repeat advances a fresh copy of it over ``--steps`` steps in chunks of 100
(the contact counts sampled between chunks, outside the timer). ``contact_updates_per_s`` counts
the live contact list; ``active_contact_updates_per_s`` counts bonded-or-touching pairs, what
YADE's ``countReal`` counts (the figure to compare with yade_bench3d.py's RESULT line).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from benchmarks import bench_common as B

WARMUP_STEPS = 100
DEFAULT_PACKING = B.REPO.parent / "shared" / "bench" / "pack3d_N10000.txt"


def build(packing: Path, steps: int, order: str = "morton", strain: float = 0.002):
    """The bonded 3D model of ``packing`` with its platens set, compiled and warmed up; and a
    description of the case."""
    from rocklab.contact.parallel_bond3d import MODEL as PB3
    from rocklab.engine.model3d import bonded_assembly, neighbour_pairs, read_spheres
    from rocklab.engine.state import RunControl
    from rocklab.engine.state3d import FIX_ALL
    from rocklab.genesis.packing3d import morton_order3

    t0 = time.perf_counter()
    sph = read_spheres(packing)
    if order == "morton":
        sph = sph[morton_order3(sph[:, 0], sph[:, 1], sph[:, 2], 2.0 * float(sph[:, 3].max()))]
    kw = dict(B.TABLE6_STEP6, pb_tensile_mpa=B.UNBREAKABLE_MPA)
    material = PB3.material(PB3.Params(**{k: v for k, v in kw.items()
                                          if k in PB3.Params.model_fields}))
    pairs = neighbour_pairs(sph, B.BOND_FACTOR)
    model = bonded_assembly(sph, pairs, material, density_kg_m3=2650.0,
                            control=RunControl(damping=0.7))
    p = model.particles
    band = 2.0 * float(np.mean(p.radius))
    zmin, zmax = float(p.z.min()), float(p.z.max())
    bottom, top = p.z < zmin + band, p.z > zmax - band
    dt = model.timestep_s
    v = strain * (zmax - zmin) / (steps * dt)
    platen = bottom | top
    p.fixed[platen] = FIX_ALL
    for name in ("vx", "vy", "vz", "wx", "wy", "wz"):
        getattr(p, name)[platen] = 0.0
    p.vz[top] = -v
    case = {"case": "packing", "packing": os.path.relpath(packing, B.REPO), "order": order,
            "model": "parallel_bond3d", "n_bonds_installed": int(len(pairs)),
            "material": "Table6 step6 moduli, bond strengths 1e4 MPa (unbreakable)",
            "n_platen_bottom": int(bottom.sum()), "n_platen_top": int(top.sum()),
            "platen_band_m": band, "platen_velocity_m_s": v, "timestep_s": dt,
            "strain_per_timed_run": strain, "height_m": zmax - zmin,
            "skin_m": model.engine_params().skin_m, "setup_s": time.perf_counter() - t0}
    t0 = time.perf_counter()
    model.advance(1)
    case["first_call_s"] = time.perf_counter() - t0
    model.advance(WARMUP_STEPS - 1)
    case["n_bonds_intact"] = int(np.count_nonzero(model.intact_bonds()))
    return model, case


def main(argv=None) -> dict:
    """``benchmarks.engine_throughput``'s command on ``pack3d_N10000.txt`` by default (1,000
    steps, as yade_bench3d.py times)."""
    import sys

    from benchmarks.engine_throughput import main as throughput_main

    argv = list(sys.argv[1:] if argv is None else argv)
    if "--packing" not in argv:
        argv = ["--packing", str(DEFAULT_PACKING)] + argv
    if "--steps" not in argv:
        argv += ["--steps", "1000"]
    return throughput_main(argv)


if __name__ == "__main__":
    main()
