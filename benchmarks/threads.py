"""The threaded force phase: contact-updates per second at 1 and 2 threads, 10^5 bonded disks.

Usage::

    python -m benchmarks.threads [--n 100000] [--steps 300] [--rounds 5] [--threads 1,2]
        [--model parallel_bond|flat_joint] [--out FILE]

Specimen: a square window of ``--n`` disks cut from the periodic YADE packing, tiled
(``bench_common.tiled_square``: radii 0.93-1.55 mm, Morton-ordered as rocklab's genesis orders
its specimens), every pair closer than 1.05 (R1 + R2) bonded with the Table 6 step-6 material
at 1 TPa bond strength (nothing breaks, so every round does the same work), particle platens
(2 mm bands) with the top one moving down at 0.2 % strain per 2,000 steps, damping 0.7,
automatic timestep: the set-up of ``engine_scaling.py`` (at 10^5 disks a neighbour rebuild,
serial, every ~85 steps: about 8 % of a serial step, history.md §3). The disks and bond pairs are cached as
``$ROCKLAB_CACHE_DIR/bench/threads_<n>_<hash>.npz`` (the hash covers the packing file).

Cases: ``serial`` (``RunControl.threads = 1``, the serial contact loop every run uses by
default) and ``threaded-k`` for each k of ``--threads`` (``RunControl.threads = k`` with a
numba pool of k threads). Each case runs in its own process, so numba's pool has exactly the
case's threads and ``ru_maxrss`` is the case's own peak memory. Every round runs every case
once, in a shuffled order (fixed seed), so a slow drift of the machine's load hits every case
alike; the per-round ratios are reported beside the ratio of the medians.

In each process: build the model, 20 warm-up steps (kernel cache load or compile, the first
rebuild), then ``--steps`` timed steps of ``Model.advance`` in chunks of 50, neighbour rebuilds
included. Metric as ``engine_throughput.py``: ``contact_updates_per_s = n_contacts * steps /
wall_s`` with ``n_contacts`` the live contact list (sampled between chunks, outside the timer).
``cpu_s`` is the process CPU time over the same calls (all threads).

Output: a table on stdout and a JSON file (default ``benchmarks/results/threads_<n>_<UTC>.json``)
with the per-case medians, the ratios, the peak RSS and the machine (platform, CPU count, load
average at the start and end). Target (issue 16): ``threaded-2 / serial >= 1.7`` at 10^5 disks,
on an otherwise idle machine.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
WARMUP_STEPS = 20
CHUNK = 50


def _specimen(n: int):
    """(x, y, r, pairs) of the n-disk bonded window, from the cache or made and cached."""
    import numpy as np

    from benchmarks import bench_common as B

    h = hashlib.sha256(Path(B.YADE_PACKING).read_bytes())
    h.update(f"{n} {B.BOND_FACTOR} morton".encode())
    folder = Path(os.environ["ROCKLAB_CACHE_DIR"]) / "bench"
    path = folder / f"threads_{n}_{h.hexdigest()[:12]}.npz"
    if path.exists():
        with np.load(path) as f:
            return f["x"], f["y"], f["r"], f["pairs"]
    x, y, r, _ = B.tiled_square(n, "morton")
    pairs = B.bond_pairs(x, y, r)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, x=x, y=y, r=r, pairs=pairs)
    os.replace(tmp, path)
    return x, y, r, pairs


def one_case(n: int, threads: int, steps: int, model: str) -> dict:
    """Time one case in this process (``NUMBA_NUM_THREADS`` set by the parent)."""
    import numba
    import numpy as np

    from benchmarks import bench_common as B
    from rocklab.engine.model import Model
    from rocklab.engine.state import Particles, RunControl, Walls

    t0 = time.perf_counter()
    x, y, r, pairs = _specimen(n)
    control = RunControl(damping=0.7, skin_m=B.skin_for_bonds(r), threads=threads)
    m = Model(Particles.create(x, y, r, 2650.0, 1.0), Walls.empty(),
              B.material(strong=True, model=model), control, 1.0)
    nb = m.install_bonds(0.0, np.random.default_rng(0), pairs=pairs)
    B.set_particle_platens(m, 2.0e-3, 2000)  # 0.2 % strain per 2,000 steps, as engine_scaling
    setup_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    m.advance(WARMUP_STEPS)
    warmup_s = time.perf_counter() - t0
    used = len(m._threads.block_nev) if m._threads is not None else 1
    # process CPU time: the threaded kernel's work is on several threads
    t = B.timed_advance(m, steps, sample_every=CHUNK, cpu_clock=time.process_time)
    nc, wall = t["n_contacts"], t["wall_s"]
    return {"threads": threads, "numba_threads_used": used,
            "numba_num_threads": numba.config.NUMBA_NUM_THREADS,
            "threading_layer": numba.threading_layer() if threads > 1 else None,
            "n_particles": len(x), "n_bonds": nb, "n_contacts": nc, "steps": steps,
            "wall_s": wall, "cpu_s": t["cpu_s"], "contact_updates_per_s": nc * steps / wall,
            "ms_per_step": 1e3 * wall / steps, "n_rebuilds": t["n_rebuilds"],
            "setup_s": setup_s, "warmup_s": warmup_s, "peak_rss_mb": B.peak_rss_mb()}


def _spawn(n: int, threads: int, numba_threads: int, steps: int, model: str) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(numba_threads))
    cmd = [sys.executable, "-m", "benchmarks.threads", "--one", str(threads), "--n", str(n),
           "--steps", str(steps), "--model", model]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=HERE.parent)
    if res.returncode != 0:
        raise RuntimeError(f"case threads={threads} failed:\n{res.stderr[-3000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100_000, help="disks (default 10^5)")
    ap.add_argument("--steps", type=int, default=300, help="timed steps per run")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", default="1,2", help="thread counts of the threaded cases")
    ap.add_argument("--model", choices=("parallel_bond", "flat_joint"), default="parallel_bond")
    ap.add_argument("--out", default=None, help="JSON file (default benchmarks/results/...)")
    ap.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    from benchmarks import bench_common as B  # sets the cache folders and single-threaded BLAS, as every bench

    if a.one is not None:
        out = one_case(a.n, a.one, a.steps, a.model)
        print(json.dumps(out))
        return out
    import numpy as np

    counts = [int(t) for t in a.threads.split(",")]
    cases = {"serial": (1, 1)}
    cases.update({f"threaded-{k}": (max(k, 2), k) for k in counts})  # (RunControl.threads, pool)
    machine = B.machine_info()
    machine.update(platform=platform.platform(), machine=platform.machine(),
                   cpu_count=os.cpu_count())
    _specimen(a.n)  # made once here, not in the first timed case's process
    rng = np.random.default_rng(1)
    runs = {name: [] for name in cases}
    order = []
    for _ in range(a.rounds):
        names = [str(s) for s in rng.permutation(list(cases))]
        order.append(names)
        for name in names:
            threads, pool = cases[name]
            runs[name].append(_spawn(a.n, threads, pool, a.steps, a.model))
    summary = {}
    for name, rs in runs.items():
        cu = [q["contact_updates_per_s"] for q in rs]
        summary[name] = {"contact_updates_per_s_median": float(np.median(cu)),
                         "contact_updates_per_s_stats": B.stats(cu),
                         "ms_per_step_median": float(np.median([q["ms_per_step"] for q in rs])),
                         "cpu_over_wall_median": float(np.median([q["cpu_s"] / q["wall_s"]
                                                                  for q in rs])),
                         "peak_rss_mb_max": max(q["peak_rss_mb"] for q in rs),
                         "numba_threads_used": sorted({q["numba_threads_used"] for q in rs}),
                         "n_contacts": rs[0]["n_contacts"]}
    ratios = {}
    base = summary["serial"]["contact_updates_per_s_median"]
    for name in cases:
        if name == "serial":
            continue
        per_round = [q["contact_updates_per_s"] / s["contact_updates_per_s"]
                     for q, s in zip(runs[name], runs["serial"])]
        ratios[f"{name}/serial"] = {
            "of_medians": summary[name]["contact_updates_per_s_median"] / base,
            "per_round_median": float(np.median(per_round))}
    if "threaded-1" in summary:
        one = summary["threaded-1"]["contact_updates_per_s_median"]
        for k in counts:
            if k != 1:
                ratios[f"threaded-{k}/threaded-1"] = {
                    "of_medians": summary[f"threaded-{k}"]["contact_updates_per_s_median"] / one}
    machine["loadavg_at_end"] = list(os.getloadavg())
    result = {"benchmark": "threads", "n_particles": runs["serial"][0]["n_particles"],
              "n_bonds": runs["serial"][0]["n_bonds"], "model": a.model, "steps": a.steps,
              "rounds": a.rounds, "round_order": order, "summary": summary, "ratios": ratios,
              "target": "threaded-2/serial >= 1.7 at 10^5 disks (issue 16 item 2)",
              "machine": machine, "runs": runs,
              "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    out = Path(a.out) if a.out else (HERE / "results" / (
        f"threads_{a.n}_{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}.json"))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"{result['n_particles']} disks, {result['n_bonds']} bonds ({a.model}), "
          f"{a.steps} steps x {a.rounds} rounds; load average {machine['loadavg_at_start']} "
          f"-> {machine['loadavg_at_end']} on {machine['cpu_count']} CPUs "
          f"({machine['cpu_model']})")
    print(f"{'case':<12} {'threads':>7} {'M updates/s':>12} {'min':>8} {'max':>8} "
          f"{'ms/step':>8} {'cpu/wall':>8} {'RSS MB':>8}")
    for name, s in summary.items():
        st = s["contact_updates_per_s_stats"]
        print(f"{name:<12} {','.join(map(str, s['numba_threads_used'])):>7} "
              f"{s['contact_updates_per_s_median'] / 1e6:>12.2f} {st['min'] / 1e6:>8.2f} "
              f"{st['max'] / 1e6:>8.2f} {s['ms_per_step_median']:>8.2f} "
              f"{s['cpu_over_wall_median']:>8.2f} {s['peak_rss_mb_max']:>8.0f}")
    for name, v in ratios.items():
        extra = (f" (per-round median {v['per_round_median']:.2f})"
                 if "per_round_median" in v else "")
        print(f"{name}: {v['of_medians']:.2f}x{extra}")
    print(f"written {out}")
    return result


if __name__ == "__main__":
    main()
