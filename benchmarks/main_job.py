"""Wall time of the main job (``rocklab run specs/barun_dolomite.yaml``) on this machine.

Usage::

    python -m benchmarks.main_job [--workers 2] [--out DIR] [--json FILE]

Runs the README's main-job command in a subprocess with ``--workers`` worker processes (the
default of ``rocklab run`` is one per core), into ``--out`` (a temporary folder by default; the
command's printed table is kept there as ``printed.txt``), and reports: the wall time of the
whole command (start-up, specimen cache, every lab test, writing the results), the CPU time
of the command and its workers, the peak resident memory of the largest process, each test's
steps and wall time as the run recorded them, the steps of each
triaxial stage, and whether the six simulated properties are the same numbers, bit for bit, as
the committed main-job record ``validation/calibration/barun_main_job/summary.json`` (the check
that an engine change kept the main job's results).

The specimens come from the genesis cache (``ROCKLAB_CACHE_DIR``) when they are there; the JSON
says whether they were (``specimens_cached``), since a fresh genesis adds about a minute.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SPEC = ROOT / "specs" / "barun_dolomite.yaml"
RECORD = ROOT / "validation" / "calibration" / "barun_main_job" / "summary.json"
# the environment the command is run in: the user's, captured before bench_common sets its
# benchmark cache folders (the main job uses the README's default cache)
USER_ENV = dict(os.environ)
PROPERTIES = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson", "friction_angle_deg",
              "cohesion_mpa")


def _stage_steps(h5_path: Path) -> dict[str, int]:
    """Steps of each triaxial stage (the last ``c<sigma3>_step`` of its curves)."""
    import h5py

    out = {}
    with h5py.File(h5_path, "r") as f:
        for name, group in f["tests"].items():
            if not name.endswith("_triaxial"):
                continue
            for key in group["curves"]:
                if key.endswith("_step") and key.startswith("c"):
                    out[key.removesuffix("_step")] = int(group["curves"][key][-1])
    return out


def _specimens_cached() -> bool:
    """Whether every specimen of the spec is in the genesis cache the command will use."""
    from rocklab.spec.models import load_run_spec

    root = Path(USER_ENV.get("ROCKLAB_CACHE_DIR", Path.home() / ".cache" / "rocklab"))
    spec = load_run_spec(SPEC)
    return all((root / "specimens" / f"{s.key()}.h5").exists() for s in spec.specimens.values())


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="results folder (default: a temporary one)")
    ap.add_argument("--json", default=None, help="write the figures to this file as well")
    a = ap.parse_args(argv)
    from benchmarks import bench_common as B

    out_dir = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="rocklab_main_job_"))
    cached = _specimens_cached()
    machine = B.machine_info()
    cmd = [sys.executable, "-m", "rocklab.cli", "run", str(SPEC), "--out", str(out_dir),
           "--workers", str(a.workers), "--quiet", "--force"]
    env = dict(USER_ENV)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"main job failed ({res.returncode}):\n{res.stderr[-3000:]}")
    # what the command printed (the measured-vs-simulated table), kept beside its results
    (out_dir / "printed.txt").write_text(res.stdout)
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    summary = json.loads((out_dir / "summary.json").read_text())
    record = json.loads(RECORD.read_text())
    out = {"benchmark": "main_job", "spec": SPEC.relative_to(ROOT).as_posix(),
           "workers": a.workers, "wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
           "peak_rss_mb_largest_process": usage.ru_maxrss / 1024.0,
           "specimens_cached": cached,
           "tests": [{"test": t["test"], "steps": t["steps"], "wall_s": t["wall_s"]}
                     for t in summary["tests"]],
           "triaxial_stage_steps": _stage_steps(out_dir / "result.h5"),
           "properties": {k: summary[k] for k in PROPERTIES},
           "same_as_record": {k: summary[k] == record[k] for k in PROPERTIES},
           "record": RECORD.relative_to(ROOT).as_posix(), "machine": machine}
    return B.emit_json(out, a.json)


if __name__ == "__main__":
    main()
