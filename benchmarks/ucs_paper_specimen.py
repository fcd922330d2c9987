"""Wall-clock time of a full UCS test of the paper's specimen on one core (benchmark only).

Usage::

    python -m benchmarks.ucs_paper_specimen [--velocity 0.05] [--post-peak 0.7] [--chunk 500]
        [--curve FILE.csv]

The model is built as in engine_throughput.py (the paper's 80 x 40 mm specimen from rocklab
genesis, Table 6 step-6 parallel-bond material with 85 MPa bonds, bonded and relaxed by
``build_model``), then two frictionless walls are added at the bottom (lowest particle edge)
and the top (highest particle edge), each twice the specimen width long (centred), and moved
towards each other at ``--velocity`` in total (each wall half of it, 0.025 m/s by default). No
velocity ramp. The axial stress is the mean of the two walls' normal forces
(``model.walls.normal_force_n``) divided by the initial specimen width (thickness 1 m), averaged
over each chunk of ``--chunk`` steps (from the per-step wall history). The test stops at the
first chunk whose stress is below ``--post-peak`` x the peak so far, once the peak has exceeded
1 MPa (so that start-up noise cannot stop it); safety limits: 3e6 steps or 9 min.

``wall_s`` is the time of the loading loop only (model build and JIT load excluded, reported
separately). Prints one JSON object {wall_s, steps, peak_stress_mpa, n_particles, n_contacts,
...}. A proper lab-test plugin is the lead's; this is only the benchmark.
"""
from __future__ import annotations

import argparse
import json
import time

from benchmarks import bench_common as B

import numpy as np

from rocklab.engine.model import Model
from rocklab.engine.state import Walls

MAX_STEPS = 3_000_000
MAX_WALL_S = 540.0
ARM_STRESS_PA = 1.0e6


def build(velocity_m_s: float):
    model, info = B.paper_model(strong=False)
    spec = info.pop("specimen")
    p = model.particles
    ybot = float(np.min(p.y - p.radius))
    ytop = float(np.max(p.y + p.radius))
    xmid = 0.5 * (float(np.min(p.x - p.radius)) + float(np.max(p.x + p.radius)))
    width = spec.width_m
    half = width  # walls 2 W long
    walls = Walls.create([(xmid - half, ybot), (xmid + half, ytop)],
                         [(xmid + half, ybot), (xmid - half, ytop)],
                         [(0.0, 1.0), (0.0, -1.0)])
    walls.vy[0] = +0.5 * velocity_m_s
    walls.vy[1] = -0.5 * velocity_m_s
    # a new Model over the same particles and contacts (bond state and history carried over)
    ucs = Model(p, walls, model.material, model.control, model.thickness_m,
                contacts=model.contacts)
    ucs.prepare()
    info.update(width_m=width, height_m=ytop - ybot, specimen_height_m=spec.height_m,
                n_bonds_at_start=ucs.n_bonds_intact())
    return ucs, info


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--velocity", type=float, default=0.05, help="closing speed, total [m/s]")
    ap.add_argument("--post-peak", type=float, default=0.7)
    ap.add_argument("--chunk", type=int, default=500)
    ap.add_argument("--curve", default=None, help="write strain,stress_mpa,cracks per chunk (CSV)")
    a = ap.parse_args(argv)

    machine = B.machine_info()
    t0 = time.perf_counter()
    model, info = build(a.velocity)
    build_s = time.perf_counter() - t0
    width, h0 = info["width_m"], info["height_m"]
    area = width * model.thickness_m
    gap0 = float(model.walls.y0[1] - model.walls.y0[0])

    n0_contacts = model.contacts.count
    n0_active = B.n_active_contacts(model)
    r0 = model.n_rebuilds
    curve = []
    peak, peak_strain, peak_step = 0.0, 0.0, 0
    steps = 0
    nc_sum = 0.0
    reason = "limit"
    c0 = time.thread_time()
    t0 = time.perf_counter()
    while steps < MAX_STEPS:
        model.advance(a.chunk, record_walls=True)
        steps += a.chunk
        nc_sum += model.contacts.count * a.chunk
        h = model.last_wall_history
        fn = -(h[:, :, 0] * model.walls.nx + h[:, :, 1] * model.walls.ny)  # (steps, 2)
        stress = float(np.mean(fn)) / area
        gap = float(h[-1, 1, 3] - h[-1, 0, 3])
        strain = (gap0 - gap) / h0
        curve.append((steps, strain, stress / 1e6, len(model.cracks)))
        if stress > peak:
            peak, peak_strain, peak_step = stress, strain, steps
        elif peak > ARM_STRESS_PA and stress < a.post_peak * peak:
            reason = "post_peak"
            break
        if time.perf_counter() - t0 > MAX_WALL_S:
            reason = "wall_time_limit"
            break
    wall = time.perf_counter() - t0
    cpu = time.thread_time() - c0
    cracks = model.cracks.count_by_mode()
    # elastic modulus from the curve between 10 % and 50 % of peak (pre-peak)
    arr = np.array(curve)
    pre = arr[arr[:, 0] <= peak_step]
    sel = (pre[:, 2] > 0.1 * peak / 1e6) & (pre[:, 2] < 0.5 * peak / 1e6)
    emod = float(np.polyfit(pre[sel, 1], pre[sel, 2], 1)[0]) / 1e3 if sel.sum() >= 2 else None
    n_mean = nc_sum / steps
    out = {
        "wall_s": wall,
        "steps": steps,
        "peak_stress_mpa": peak / 1e6,
        "n_particles": len(model.particles),
        "n_contacts": n_mean,
        "n_contacts_at_start": n0_contacts,
        "n_active_contacts_at_start": n0_active,
        "cpu_s": cpu,
        "ms_per_step": 1e3 * wall / steps,
        "ns_per_contact_update": 1e9 * wall / (n_mean * steps),
        "stop_reason": reason,
        "final_stress_mpa": curve[-1][2],
        "axial_strain_at_peak": peak_strain,
        "axial_strain_final": curve[-1][1],
        "steps_to_peak": peak_step,
        "young_modulus_gpa_10_50pct": emod,
        "timestep_s": model.timestep_s,
        "simulated_time_s": model.time_s,
        "n_rebuilds": model.n_rebuilds - r0,
        "n_cracks": len(model.cracks), "cracks_by_mode": cracks,
        "wall_velocity_total_m_s": a.velocity,
        "chunk_steps": a.chunk,
        "build_s": build_s,
        "setup": {k: v for k, v in info.items()},
        "machine": machine,
        "numba_version": machine["numba_version"],
    }
    out["machine"]["loadavg_at_end"] = list(__import__("os").getloadavg())
    if a.curve:
        with open(a.curve, "w") as f:
            f.write("step,axial_strain,stress_mpa,n_cracks\n")
            for row in curve:
                f.write("%d,%.6e,%.6f,%d\n" % row)
    print(json.dumps(out, default=float))
    return out


if __name__ == "__main__":
    main()
