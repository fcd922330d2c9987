"""Engine throughput in contact-updates per second (notes-performance §0 metric).

Usage::

    python -m benchmarks.engine_throughput [--packing FILE] [--steps N] [--threads K] \
        [--repeats R] [--order morton|file] [--model parallel_bond|flat_joint] --json

* without ``--packing``: the paper's 80 x 40 mm specimen (rocklab genesis, cached) with the
  Table 6 step-6 parallel-bond material (85 MPa bonds), bonded and relaxed by
  :func:`rocklab.genesis.specimen.build_model`, loaded by two particle platens (the bottom and
  top rows, centres within 1.6 mean radii of the extreme centres, velocity-prescribed);
* with ``--packing FILE`` of ``x y z r`` rows (e.g. ../shared/bench/pack3d_N10000.txt): the 3D
  loop on the same terms, as :mod:`benchmarks.engine_throughput3d` builds it (the same JSON);
* with ``--packing FILE`` (``x y r`` rows in metres, e.g. ../shared/bench/pack2d_N10000.txt):
  mirrors yade_bench2d.py: every pair closer than 1.05 (R1+R2) is bonded (explicit pairs passed
  to ``Model.install_bonds``), Verlet skin 1.2 x the largest bondable gap (0.05 x 2 R_max) so that
  every such pair is a neighbour candidate, platens = particles within 2 mm of the lowest /
  highest centre (YADE's ``2*rMean``), density 2650, bond strengths 1 TPa so nothing breaks.
  ``--order morton`` (the default) re-orders the particles along a Morton curve first, as
  rocklab's genesis orders every specimen it makes (``rocklab.genesis.packing.morton_order``);
  ``--order file`` keeps the file's order (YADE's ``cloud`` order). The ``BENCH_ORDER``
  environment variable, if set, gives the default.

In both cases the top platen moves down so that the timed steps add 0.2 % axial strain, damping
is 0.7, and the timestep is the engine's automatic one (0.8 of critical).

Timing: JIT compile (or cache load) + 100 warm-up steps, then a snapshot; every repeat starts
from a fresh copy of the snapshot and times ``Model.advance`` over the ``--steps`` steps (in
chunks of 100, the contact counts sampled between chunks outside the timer), so neighbour
rebuilds and all other per-step work are included.

``cpu_s_all`` / ``contact_updates_per_cpu_s``: the same with thread CPU time instead of wall
time (on a shared machine the difference is time spent descheduled); the headline figures are
wall-time based.

Metric: ``contact_updates_per_s = n_contacts * steps / wall_s`` with ``n_contacts`` the live
contact list (``model.contacts.count``, candidates within the skin included: all of them are
processed every step). ``n_active_contacts`` (bonded or touching, what YADE's ``countReal``
counts) and ``active_contact_updates_per_s`` are reported too; the latter is the figure to
compare with yade_bench2d.py.

``--threads K > 1``: the kernel is serial, so K independent copies of the benchmark run in K
processes at once (fork, each single-threaded, started together at a barrier for every
repeat); the JSON then has ``"mode": "independent_processes"``, the aggregate throughput (sum
over processes) and the per-process figures.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import time

from benchmarks import bench_common as B

import numpy as np

WARMUP_STEPS = 100


def build(packing: str | None, steps: int, order: str = "morton",
          model_name: str = "parallel_bond") -> tuple:
    if packing is not None and np.loadtxt(packing, ndmin=2, max_rows=1).shape[1] == 4:
        # an x y z r file: the 3D loop on the same terms (benchmarks.engine_throughput3d)
        from pathlib import Path

        from benchmarks.engine_throughput3d import build as build3d

        if model_name != "parallel_bond":
            raise SystemExit(f"{packing}: a 3D packing runs the 3D parallel bond only "
                             f"(--model {model_name} given)")
        return build3d(Path(packing), steps, order)
    t0 = time.perf_counter()
    if packing is None:
        model, info = B.paper_model(strong=False)
        spec = info.pop("specimen")
        band = 1.6 * float(np.mean(model.particles.radius))
        case = {"case": "paper_specimen_80x40mm", "material": "Table6 step6 parallel bond",
                "specimen_width_m": spec.width_m, "specimen_height_m": spec.height_m}
    else:
        x, y, r = B.read_packing(packing)
        if order == "morton":
            x, y, r = B.morton_sorted(x, y, r)
        model, info = B.packing_model(x, y, r, B.material(strong=True, model=model_name))
        band = 2.0e-3
        case = {"case": "packing", "packing": os.path.relpath(packing, B.REPO), "order": order, "model": model_name,
                "material": "Table6 step6 moduli, bond strengths 1 TPa (unbreakable)"
                if model_name == "parallel_bond" else
                "bench_common.FLAT_JOINT_BENCH, strengths 1 GPa (unbreakable here)"}
    case.update(info)
    case.update(B.set_particle_platens(model, band, steps))
    case["setup_s"] = time.perf_counter() - t0
    # JIT compile (cache load) + warm-up
    t0 = time.perf_counter()
    model.advance(1)
    case["first_call_s"] = time.perf_counter() - t0
    model.advance(WARMUP_STEPS - 1)
    case["n_bonds_intact"] = model.n_bonds_intact()
    return model, case


def run_repeats(snapshot, steps: int, repeats: int, barrier=None) -> list[dict]:
    out = []
    for _ in range(repeats):
        m = B.clone(snapshot)
        if barrier is not None:
            barrier.wait()
        out.append(B.timed_advance(m, steps))
    return out


def _worker(snapshot, steps, repeats, barrier, queue, rank):
    try:
        # a short private warm-up (caches, page faults) before the first barrier
        B.clone(snapshot).advance(WARMUP_STEPS)
        res = run_repeats(snapshot, steps, repeats, barrier)
        queue.put((rank, res, B.peak_rss_mb()))
    except BaseException as e:  # pragma: no cover - reported to the parent
        queue.put((rank, repr(e), 0.0))
        barrier.abort()


def summarise(res: list[dict]) -> dict:
    cu = [r["n_contacts"] * r["steps"] / r["wall_s"] for r in res]
    acu = [r["n_active_contacts"] * r["steps"] / r["wall_s"] for r in res]
    med = float(np.median(cu))
    i_med = int(np.argsort(cu)[len(cu) // 2])
    return {
        "contact_updates_per_s": med,
        "contact_updates_per_s_stats": B.stats(cu),
        "active_contact_updates_per_s": float(np.median(acu)),
        "active_contact_updates_per_s_stats": B.stats(acu),
        "wall_s": float(np.median([r["wall_s"] for r in res])),
        "wall_s_all": [round(r["wall_s"], 5) for r in res],
        "cpu_s_all": [round(r["cpu_s"], 5) for r in res],
        "contact_updates_per_cpu_s": float(np.median(
            [r["n_contacts"] * r["steps"] / r["cpu_s"] for r in res])),
        "ms_per_step": 1e3 * float(np.median([r["wall_s"] / r["steps"] for r in res])),
        "ns_per_contact_update": 1e9 / med,
        "ns_per_active_contact_update": 1e9 / float(np.median(acu)),
        "n_contacts": res[i_med]["n_contacts"],
        "n_active_contacts": res[i_med]["n_active_contacts"],
        "n_rebuilds_per_run": [r["n_rebuilds"] for r in res],
        "n_bond_breaks_per_run": [r["n_bond_breaks"] for r in res],
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--packing", default=None, help="x y r file [m]; default: paper specimen")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--model", choices=("parallel_bond", "flat_joint"), default="parallel_bond",
                    help="contact model of the --packing case (the paper specimen is PB)")
    ap.add_argument("--order", choices=("morton", "file"),
                    default=os.environ.get("BENCH_ORDER", "morton"),
                    help="particle order of a --packing file (default: morton, as genesis)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.threads < 1 or a.repeats < 1:
        ap.error("--steps, --threads and --repeats must be >= 1")

    machine = B.machine_info()
    model, case = build(a.packing, a.steps, a.order, a.model)
    snapshot = B.clone(model)
    del model

    if a.threads == 1:
        res = run_repeats(snapshot, a.steps, a.repeats)
        out = summarise(res)
        out.update(mode="serial", threads=1, peak_rss_mb=B.peak_rss_mb())
    else:
        ctx = mp.get_context("fork")  # children inherit the compiled kernel and the snapshot
        barrier = ctx.Barrier(a.threads)
        queue = ctx.Queue()
        procs = [ctx.Process(target=_worker, args=(snapshot, a.steps, a.repeats, barrier, queue, k))
                 for k in range(a.threads)]
        for p in procs:
            p.start()
        got = [queue.get() for _ in procs]
        for p in procs:
            p.join()
        got.sort(key=lambda g: g[0])
        bad = [g for g in got if isinstance(g[1], str)]
        if bad:
            raise RuntimeError(f"worker failed: {bad}")
        per = [summarise(g[1]) for g in got]
        # aggregate per repeat (all processes ran that repeat at the same time)
        agg_cu, agg_acu, makespan = [], [], []
        for k in range(a.repeats):
            rs = [g[1][k] for g in got]
            agg_cu.append(sum(r["n_contacts"] * r["steps"] / r["wall_s"] for r in rs))
            agg_acu.append(sum(r["n_active_contacts"] * r["steps"] / r["wall_s"] for r in rs))
            makespan.append(max(r["wall_s"] for r in rs))
        out = {
            "mode": "independent_processes",
            "threads": a.threads,
            "contact_updates_per_s": float(np.median(agg_cu)),
            "contact_updates_per_s_stats": B.stats(agg_cu),
            "active_contact_updates_per_s": float(np.median(agg_acu)),
            "active_contact_updates_per_s_stats": B.stats(agg_acu),
            "wall_s": float(np.median(makespan)),
            "wall_s_note": "median over repeats of the slowest process's wall time",
            "n_contacts": per[0]["n_contacts"],
            "n_active_contacts": per[0]["n_active_contacts"],
            "per_process": [
                {"contact_updates_per_s": q["contact_updates_per_s"],
                 "ms_per_step": q["ms_per_step"], "wall_s_all": q["wall_s_all"],
                 "cpu_s_all": q["cpu_s_all"],
                 "ns_per_contact_update": q["ns_per_contact_update"],
                 "n_rebuilds_per_run": q["n_rebuilds_per_run"], "peak_rss_mb": g[2]}
                for q, g in zip(per, got)],
            "note": ("the kernel is serial: K independent copies of the same model ran in K "
                     "single-threaded processes at once; contact_updates_per_s is their sum"),
        }
    st = out["contact_updates_per_s_stats"]
    out.update(contact_updates_per_s_median=st["median"], contact_updates_per_s_min=st["min"],
               contact_updates_per_s_max=st["max"])
    out.update(
        n_particles=len(snapshot.particles.radius),
        steps=a.steps,
        repeats=a.repeats,
        metric=("contact_updates_per_s = n_contacts (live contact list, model.contacts.count) "
                "x steps / wall_s; active_* uses bonded-or-touching contacts"),
        machine=machine,
        numba_version=machine["numba_version"],
        setup=case,
    )
    out["machine"]["loadavg_at_end"] = list(__import__("os").getloadavg())
    if a.json:
        print(json.dumps(out, default=float))
    else:
        print(f"{out['n_particles']} particles, {out['n_contacts']:.0f} contacts "
              f"({out['n_active_contacts']:.0f} active), {a.steps} steps x {a.repeats}: "
              f"{out['contact_updates_per_s'] / 1e6:.2f} M contact-updates/s "
              f"({out['mode']}, {a.threads} proc)")
    return out


if __name__ == "__main__":
    main()
