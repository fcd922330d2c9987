"""Memory bandwidth of this machine on 1 and 2 threads: the ceiling of a memory-bound kernel.

Usage::

    python -m benchmarks.memory_bandwidth [--rounds 5] [--threads 1,2] [--out FILE]

The STREAM triad ``a[i] = b[i] + s c[i]`` (McCalpin's STREAM benchmark; 3 arrays of float64, 24
bytes moved per element, write-allocate traffic not counted, as STREAM counts it) as a numba
``prange`` loop, for two working sets:

* ``dram``: 3 x 64 MB, far beyond any cache, so the rate is the memory's;
* ``l3``: 3 x 2.4 MB (300,000 elements), inside a last-level cache;

and a register-only case, ``compute``: 64 independent blocks of a scalar recurrence with a
square root and a division per iteration (the kind of arithmetic a contact update does), no
memory traffic at all. Its 2-thread ratio is what two of these vCPUs give arithmetic: about 2
if they are two cores, well below 2 if the host runs them on one core's two hyperthreads (a
guest cannot tell from ``lscpu``).

Each round runs every (working set, thread count) case once, in a shuffled order (fixed seed),
median of ``--rounds``. It answers one question for the threaded force phase (issue 16, item 2):
how much faster two threads can stream memory than one. At 10^5 bonded disks the contact state
alone is about 40 MB per step (read and written), so a 2-thread speed-up of the force phase above
the ``dram`` ratio needs the work to be compute-bound, not memory-bound.
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ITERATIONS = 2_000_000  # per block of the compute case


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--out", default=None, help="JSON file (default: stdout only)")
    a = ap.parse_args(argv)
    counts = [int(t) for t in a.threads.split(",")]
    import os

    # numba sizes its pool when it starts; bench_common would make it 1
    os.environ["NUMBA_NUM_THREADS"] = str(max(counts))
    from benchmarks import bench_common as B  # cache folders, single-threaded BLAS, emit_json

    import numba
    import numpy as np
    from numba import njit, prange

    @njit(parallel=True)
    def triad(out, b, c, s):
        for i in prange(len(out)):
            out[i] = b[i] + s * c[i]

    @njit(parallel=True)
    def recurrence(out, iterations):
        for b in prange(len(out)):
            x = 1.0 + b * 1e-3
            for _ in range(iterations):
                x = math.sqrt(x * 1.000001 + 0.5) + 1.0 / (x + 1.0)
            out[b] = x

    sets = {"dram": 8_000_000, "l3": 300_000}
    arrays = {k: (np.zeros(n), np.ones(n), np.full(n, 2.0)) for k, n in sets.items()}
    rng = np.random.default_rng(1)
    blocks = np.zeros(64)
    cases = [(k, t) for k in list(sets) + ["compute"] for t in counts]
    rates = {f"{k}_{t}": [] for k, t in cases}
    for k, t in cases:  # compile and touch every page first
        numba.set_num_threads(t)
        if k == "compute":
            recurrence(blocks, 10)
        else:
            triad(*arrays[k], 3.0)
    for _ in range(a.rounds):
        for idx in rng.permutation(len(cases)):
            k, t = cases[idx]
            numba.set_num_threads(t)
            if k == "compute":
                t0 = time.perf_counter()
                recurrence(blocks, ITERATIONS)
                rates[f"{k}_{t}"].append(len(blocks) * ITERATIONS / (time.perf_counter() - t0)
                                         / 1e9)
                continue
            reps = max(3, 20_000_000 // sets[k])
            t0 = time.perf_counter()
            for _ in range(reps):
                triad(*arrays[k], 3.0)
            dt = (time.perf_counter() - t0) / reps
            rates[f"{k}_{t}"].append(24.0 * sets[k] / dt / 1e9)
    med = {k: float(np.median(v)) for k, v in rates.items()}
    out = {"benchmark": "stream_triad", "bytes_per_element": 24, "elements": sets,
           "units": {"dram": "GB/s", "l3": "GB/s", "compute": "G iterations/s of the recurrence"}, "compute_iterations": ITERATIONS,
           "rounds": a.rounds, "median": med,
           "min_max": {k: [float(min(v)), float(max(v))] for k, v in rates.items()},
           "machine": B.machine_info()}
    if 1 in counts:
        for k in list(sets) + ["compute"]:
            for t in counts:
                if t > 1:
                    out[f"{k}_ratio_{t}_threads_vs_1"] = med[f"{k}_{t}"] / med[f"{k}_1"]
    return B.emit_json(out, a.out)


if __name__ == "__main__":
    main()
