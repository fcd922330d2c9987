"""The force loop of this tree against a base commit's, paired in one run (issue 32 item 2).

Usage::

    python -m benchmarks.force_loop_ab BASE_TREE [--models parallel_bond,flat_joint]
        [--rounds 7] [--steps 300] [--calls 100] [--out DIR]

``BASE_TREE`` is a git worktree of the base commit (``git worktree add --detach DIR REV``).
Each tree gets one worker process, started in that tree with its own ``PYTHONPATH`` and numba
cache, which imports that tree's rocklab and ``benchmarks.bench_common`` and builds the
engine_throughput ``--packing`` case (the 10,000-disk packing, Morton order, every pair closer
than 1.05 (R1 + R2) bonded, unbreakable, particle platens adding 0.2 % strain per 2,000 steps;
``--model`` parallel bond or flat joint), warms it up and keeps it. Then, per round, each
worker in turn (the first alternating: base, head, head, base, ...) times on a fresh copy of
its model

* ``steps`` steps of ``Model.advance`` (the whole step: force loop, walls, integration,
  rebuilds), wall and thread-CPU time;
* ``calls`` calls of the force loop alone (the tree's ``profile_engine._force_loop_ms``:
  the kernel's serial contact loop, as that tree defines it), thread-CPU time.

Why workers and rounds: on a shared 2-vCPU host the machine's speed drifts by 2-4x within
minutes, so two separate runs of a benchmark cannot be compared; the rounds here last seconds
and the two trees alternate inside each, so each round's ratio base/head is measured at one
load. The figures are the medians over rounds of those ratios (> 1: this tree faster), with
the load average of every round. Raw rounds go to ``OUT/rounds.jsonl``, the summary to
``OUT/summary.json``; absolute times are printed but mean nothing across runs.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKING = REPO.parent / "shared" / "bench" / "pack2d_N10000.txt"

# run by each worker inside its own tree (so it must work with the base commit's rocklab)
WORKER = r'''
import copy, json, os, sys, time
import numpy as np
from benchmarks import bench_common as B
from benchmarks import profile_engine as PE
models = {}
for line in sys.stdin:
    cmd = json.loads(line)
    if cmd["cmd"] == "build":
        x, y, r = B.read_packing(cmd["packing"])
        x, y, r = B.morton_sorted(x, y, r)
        m, _ = B.packing_model(x, y, r, B.material(strong=True, model=cmd["model"]))
        B.set_particle_platens(m, 2.0e-3, 2000)
        m.advance(100)
        PE._force_loop_ms(m, 2)  # compile (or load) the force loop alone
        models[cmd["model"]] = m
        out = {"n_particles": len(m.particles), "n_contacts": int(m.contacts.count)}
    elif cmd["cmd"] == "run":
        m = copy.deepcopy(models[cmd["model"]])
        r0 = m.n_rebuilds
        c0, w0 = time.thread_time(), time.perf_counter()
        m.advance(cmd["steps"])
        c1, w1 = time.thread_time(), time.perf_counter()
        p = m.particles
        out = {"wall_s": w1 - w0, "cpu_s": c1 - c0, "rebuilds": m.n_rebuilds - r0,
               "n_contacts": int(m.contacts.count),
               # a fingerprint of the state reached, to compare the trees' physics
               "sum_abs_vy": float(np.abs(p.vy).sum()), "sum_abs_fx": float(np.abs(p.fx).sum())}
    elif cmd["cmd"] == "force":
        out = {"force_ms_per_call": PE._force_loop_ms(models[cmd["model"]], cmd["calls"])}
    else:
        break
    print(json.dumps(out), flush=True)
'''


class Worker:
    """One tree's worker process (see the module docstring)."""

    def __init__(self, tree: Path):
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(tree), str(tree / "plugins/rocklab-hertz/src")])
        env["NUMBA_CACHE_DIR"] = str(tree / ".numba_cache")
        env.setdefault("ROCKLAB_CACHE_DIR", "/tmp/rocklab_bench_cache")
        for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                  "NUMBA_NUM_THREADS"):
            env[k] = "1"
        self.tree = tree
        self.proc = subprocess.Popen([sys.executable, "-c", WORKER], cwd=tree, env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def send(self, **cmd) -> None:
        self.proc.stdin.write(json.dumps(cmd) + "\n")
        self.proc.stdin.flush()

    def receive(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"worker in {self.tree} died (exit {self.proc.poll()})")
        return json.loads(line)

    def ask(self, **cmd) -> dict:
        self.send(**cmd)
        return self.receive()

    def close(self) -> None:
        self.send(cmd="quit")
        self.proc.wait(timeout=60)


def git_rev(tree: Path) -> str:
    rev = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain", "rocklab"],
                           capture_output=True, text=True).stdout.strip()
    return rev + ("+dirty" if dirty else "")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("base_tree", type=Path)
    ap.add_argument("--models", default="parallel_bond,flat_joint")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--calls", type=int, default=100)
    ap.add_argument("--packing", type=Path, default=PACKING)
    ap.add_argument("--head-tree", type=Path, default=REPO,
                    help="the tree measured against the base (default: this one)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    base_tree = a.base_tree.resolve()
    head_tree = a.head_tree.resolve()
    revs = {"base": git_rev(base_tree), "head": git_rev(head_tree)}
    out = a.out or REPO / "benchmarks" / "results" / "force_loop_ab" / (
        f"{revs['base']}_vs_{revs['head']}")
    out.mkdir(parents=True, exist_ok=True)
    models = a.models.split(",")
    workers = {"base": Worker(base_tree), "head": Worker(head_tree)}
    summary = {"base": revs["base"], "head": revs["head"], "rounds": a.rounds,
               "steps_per_round": a.steps, "force_calls_per_round": a.calls,
               "packing": os.path.relpath(a.packing.resolve(), REPO),
               "cpu": next((ln.split(":", 1)[1].strip() for ln in
                            Path("/proc/cpuinfo").read_text().splitlines()
                            if ln.startswith("model name")), "?"),
               "nproc": os.cpu_count(), "models": {}}
    t_start = time.time()
    with open(out / "rounds.jsonl", "w") as raw:
        for model in models:
            # both trees build (and compile) at once: the setup is not timed
            for w in workers.values():
                w.send(cmd="build", model=model, packing=str(a.packing.resolve()))
            built = {tag: w.receive() for tag, w in workers.items()}
            rows = []
            for k in range(a.rounds):
                order = ("base", "head") if k % 2 == 0 else ("head", "base")
                row = {"model": model, "round": k + 1, "order": order,
                       "loadavg_start": list(os.getloadavg())}
                for tag in order:
                    row[tag] = workers[tag].ask(cmd="run", model=model, steps=a.steps)
                    row[tag].update(workers[tag].ask(cmd="force", model=model, calls=a.calls))
                row["loadavg_end"] = list(os.getloadavg())
                raw.write(json.dumps(row) + "\n")
                raw.flush()
                rows.append(row)
                print(f"{model} round {k + 1}: step cpu base/head "
                      f"{row['base']['cpu_s'] / row['head']['cpu_s']:.3f}, force loop "
                      f"{row['base']['force_ms_per_call'] / row['head']['force_ms_per_call']:.3f}"
                      f", load {row['loadavg_start'][0]:.1f}", file=sys.stderr, flush=True)

            def med(key, tag=None):
                if tag:
                    return statistics.median(r[tag][key] for r in rows)
                return statistics.median(r["base"][key] / r["head"][key] for r in rows)

            nc = built["head"]["n_contacts"]
            summary["models"][model] = {
                "n_particles": built["head"]["n_particles"],
                "n_contacts": {t: built[t]["n_contacts"] for t in built},
                "ratio_base_over_head_median": {
                    "force_loop_cpu": med("force_ms_per_call"),
                    "whole_step_cpu": med("cpu_s"), "whole_step_wall": med("wall_s")},
                "ratio_base_over_head_per_round": {
                    "force_loop_cpu": [round(r["base"]["force_ms_per_call"]
                                             / r["head"]["force_ms_per_call"], 4) for r in rows],
                    "whole_step_cpu": [round(r["base"]["cpu_s"] / r["head"]["cpu_s"], 4)
                                       for r in rows]},
                "ns_per_contact_median": {
                    t: {"force_loop_cpu": 1e6 * med("force_ms_per_call", t) / nc,
                        "whole_step_cpu": 1e9 * med("cpu_s", t) / (a.steps * nc)}
                    for t in ("base", "head")},
                "loadavg_1min_per_round": [round(r["loadavg_start"][0], 2) for r in rows],
            }
    for w in workers.values():
        w.close()
    summary["elapsed_s"] = time.time() - t_start
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    for model, s in summary["models"].items():
        r = s["ratio_base_over_head_median"]
        print(f"{model}: base {revs['base']} / head {revs['head']}, median of {a.rounds} "
              f"rounds: force loop {r['force_loop_cpu']:.3f}x, whole step {r['whole_step_cpu']:.3f}x"
              f" (CPU), {r['whole_step_wall']:.3f}x (wall); load "
              f"{min(s['loadavg_1min_per_round']):.1f}-{max(s['loadavg_1min_per_round']):.1f}")
    print(f"raw and summary: {os.path.relpath(out, REPO)}")
    return summary


if __name__ == "__main__":
    main()
