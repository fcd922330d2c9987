"""Wall and CPU time of a 3D UCS of a cylinder of about 20,000 spheres on one core (issue 31
item 5: "a UCS of a 20,000-sphere cylinder takes <= 10 min on one core"; benchmark only).

Usage::

    python -m benchmarks.ucs3d_cylinder [--diameter-mm 17.6] [--seed 1] [--json FILE]

The cylinder (L/D 2, the paper's sphere sizes: R_min 0.3 mm, R_max/R_min 1.66, porosity 0.38,
installation gap 0.1 mean radii) is packed by 3D genesis (not from the cache: its time is
reported too) and loaded by :func:`rocklab.labtests.ucs3d.run_ucs3` with the default loading
(0.05 m/s, post-peak stop at 0.7 of the peak) on the parallel bond of
``tests/labtests/test_ucs3d.py`` (E_c = E_bar = 20 GPa, kappa 2, 30 MPa bonds, C/T 1.5).
17.6 mm gives about 20,000 spheres (the solid volume over the mean sphere's). One thread
(``NUMBA_NUM_THREADS`` is not touched: the serial loop runs). JIT compile or cache load is
timed apart (``warm_s``: a 6 mm cylinder's UCS run first).

Prints one JSON object: ``n_spheres``, ``genesis_wall_s`` / ``genesis_cpu_s``, ``ucs_wall_s`` /
``ucs_cpu_s`` (the loading and the model's build and relaxation), ``steps``, ``ucs_mpa``,
``young_gpa``, ``poisson``, the machine and the engine's fingerprint.
"""
from __future__ import annotations

import argparse
import time

from benchmarks import bench_common as B


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--diameter-mm", type=float, default=17.6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default=None, help="also write the JSON here")
    args = ap.parse_args(argv)

    from rocklab.contact.parallel_bond3d import MODEL
    from rocklab.genesis.specimen3d import Specimen3Spec, generate_specimen3, get_specimen3
    from rocklab.labtests.ucs3d import UCS3Params, run_ucs3

    material = MODEL.material(MODEL.Params(
        emod_gpa=20.0, kratio=2.0, pb_emod_gpa=20.0, pb_kratio=2.0, pb_tensile_mpa=30.0,
        strength_ratio=1.5, friction=0.5, pb_friction_angle_deg=30.0, pb_radius_multiplier=1.0))
    t0 = time.perf_counter()
    small = get_specimen3(Specimen3Spec(shape="cylinder", diameter_mm=6.0,
                                        installation_gap_ratio=0.1, seed=1))
    run_ucs3(small, material, UCS3Params())
    warm_s = time.perf_counter() - t0

    spec = Specimen3Spec(shape="cylinder", diameter_mm=args.diameter_mm,
                         installation_gap_ratio=0.1, seed=args.seed)
    w0, c0 = time.perf_counter(), time.process_time()
    specimen = generate_specimen3(spec)
    genesis_wall, genesis_cpu = time.perf_counter() - w0, time.process_time() - c0
    w0, c0 = time.perf_counter(), time.process_time()
    out = run_ucs3(specimen, material, UCS3Params())
    ucs_wall, ucs_cpu = time.perf_counter() - w0, time.process_time() - c0
    return B.emit_json({
        "benchmark": "ucs3d_cylinder", "diameter_mm": args.diameter_mm,
        "length_mm": 2.0 * args.diameter_mm, "seed": args.seed,
        "n_spheres": specimen.n_particles, "n_bond_pairs": int(len(specimen.bond_pairs)),
        "warm_s": warm_s, "genesis_wall_s": genesis_wall, "genesis_cpu_s": genesis_cpu,
        "genesis_steps": int(specimen.info["steps"]),
        "ucs_wall_s": ucs_wall, "ucs_cpu_s": ucs_cpu, "steps": int(out["steps"]),
        "ucs_mpa": float(out["ucs_mpa"]), "young_gpa": float(out["young_gpa"]),
        "poisson": float(out["poisson"]), "n_cracks": int(out["n_cracks"]),
        "peak_rss_mb": B.peak_rss_mb(), "machine": B.machine_info(),
        "engine": B.engine_fingerprint()}, args.json)


if __name__ == "__main__":
    main()
