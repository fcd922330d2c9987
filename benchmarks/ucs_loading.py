"""Steps and wall-clock time of the UCS lab test on the paper's specimen, per loading schedule.

Usage::

    python -m benchmarks.ucs_loading [--repeats 3] [--out benchmarks/results/session4]
        [--cases bench constant adaptive]

Cases, run interleaved (one of each per round, ``--repeats`` rounds) in this process:

* ``bench``: ``ucs_paper_specimen.py``'s own loop (constant 0.05 m/s, no ramp, stop at 70 %
  post-peak): the figure quoted before issue 16 (151,000 steps, 29.8 s).
* ``constant`` / ``adaptive``: the UCS plugin (``rocklab.labtests.ucs``) with
  ``loading: constant`` / ``adaptive`` and every other parameter at its default, on the
  specimen and material of specs/barun_dolomite_paper_step6.yaml (80 x 40 mm, Table 6 step 6,
  damping 0.7, seed 1).

``wall_s`` of a plugin case is the test's own wall time (model build from the cached specimen
included, about 1 s); ``cpu_s`` the thread CPU time of the same call. One JSON file per run is
written to ``--out`` (``ucs_<case>_<round>.json``) and a line per run printed.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from benchmarks import bench_common as B

HERE = Path(__file__).resolve().parent

from rocklab.runner import control_from_spec, material_from_spec
from rocklab.spec.models import load_run_spec
from rocklab.labtests.base import TestContext
from rocklab.labtests.ucs import UCSTest

SPEC = HERE.parent / "specs" / "barun_dolomite_paper_step6.yaml"
KEYS = ("ucs_mpa", "young_gpa", "poisson", "tangent_young_gpa", "peak_axial_strain",
        "n_cracks_tensile", "n_cracks_shear")


def run_plugin(loading: str) -> dict:
    spec = load_run_spec(SPEC)
    material, _ = material_from_spec(spec)
    ctx = TestContext(dict(spec.specimens), material, control_from_spec(spec), spec.run.seed)
    entry = next(t for t in spec.tests if t.test == "ucs")
    params = UCSTest.Params(**{**entry.model_dump(exclude={"test"}), "loading": loading})
    c0 = time.thread_time()
    res = UCSTest().run(ctx, params)
    cpu = time.thread_time() - c0
    k = int(res.curves["axial_stress_mpa"].argmax())
    return {"wall_s": res.wall_s, "cpu_s": cpu, "steps": res.steps,
            "steps_to_peak": int(res.curves["step"][k]),
            **{key: res.summary[key] for key in KEYS}, "checks": res.checks,
            "params": res.params}


def run_bench() -> dict:
    import contextlib
    import io

    from benchmarks import ucs_paper_specimen

    with contextlib.redirect_stdout(io.StringIO()):
        out = ucs_paper_specimen.main([])
    return {k: out[k] for k in ("wall_s", "cpu_s", "steps", "steps_to_peak", "peak_stress_mpa",
                                "young_modulus_gpa_10_50pct", "stop_reason")}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "results" / "session4"))
    ap.add_argument("--cases", nargs="+", default=["bench", "constant", "adaptive"],
                    choices=["bench", "constant", "adaptive"])
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    machine = B.machine_info()
    for r in range(a.repeats):
        for case in a.cases:
            load0 = list(os.getloadavg())
            t0 = time.time()
            row = run_bench() if case == "bench" else run_plugin(case)
            row.update(case=case, round=r, started_unix=t0, loadavg_at_start=load0,
                       loadavg_at_end=list(os.getloadavg()), machine=machine)
            (out / f"ucs_{case}_{r}.json").write_text(json.dumps(row, indent=1, default=float))
            print(json.dumps({k: row[k] for k in ("case", "round", "wall_s", "cpu_s", "steps")}
                             | {k: row.get(k) for k in ("ucs_mpa", "young_gpa", "poisson",
                                                        "peak_stress_mpa")}), flush=True)


if __name__ == "__main__":
    main()
