"""Contact-update rate of each contact model on the 10,000-disk benchmark packing, paired in one
run (issue 11 item 6: the flat joint at least half the parallel bond's rate).

Usage::

    python -m benchmarks.model_throughput [--steps N] [--rounds R] [--out FILE.json]

Both models run on the same packing (``../shared/bench/pack2d_N10000.txt``, Morton order,
every pair closer than 1.05 (R1+R2) bonded, unbreakable strengths, two particle platens adding
0.2 % axial strain over the timed steps; ``engine_throughput.build``). The rounds interleave the
models (PB, FJ, PB, FJ, ...), each timing a fresh copy of its snapshot, so host-speed drift hits
both alike; the figure of merit is the ratio of the medians, and each round's ratio is kept.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from benchmarks import bench_common as B
from benchmarks import engine_throughput as T

import numpy as np

MODELS = ("parallel_bond", "flat_joint")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--packing", default=str(B.YADE_PACKING))
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    snaps = {m: T.build(a.packing, a.steps, "morton", m) for m in MODELS}
    rounds = []
    for _ in range(a.rounds):
        row = {}
        for m in MODELS:
            snap, _case = snaps[m]
            r = T.run_repeats(snap, a.steps, 1)[0]
            row[m] = r["n_contacts"] * r["steps"] / r["wall_s"]
            # thread CPU time: robust to descheduling on a loaded host
            row[f"{m}_cpu"] = r["n_contacts"] * r["steps"] / r["cpu_s"]
        row["ratio_fj_over_pb"] = row["flat_joint"] / row["parallel_bond"]
        row["ratio_fj_over_pb_cpu"] = row["flat_joint_cpu"] / row["parallel_bond_cpu"]
        rounds.append(row)
    med = {m: float(np.median([r[m] for r in rounds])) for m in MODELS}
    med_cpu = {m: float(np.median([r[f"{m}_cpu"] for r in rounds])) for m in MODELS}
    out = {"machine": B.machine_info(), "steps": a.steps, "rounds": rounds,
           "contact_updates_per_s_median": med,
           "contact_updates_per_cpu_s_median": med_cpu,
           "ratio_of_medians_fj_over_pb": med["flat_joint"] / med["parallel_bond"],
           "ratio_of_cpu_medians_fj_over_pb": med_cpu["flat_joint"] / med_cpu["parallel_bond"],
           "cases": {m: snaps[m][1] for m in MODELS}}
    text = json.dumps(out, indent=2, default=float)
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(text + "\n")
    print(text)
    return out


if __name__ == "__main__":
    main()
