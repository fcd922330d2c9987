"""Render ``timing.md`` (``rocklab diagnose --fidelity fast``, calibration included, on one core)
from the raw runs of ``benchmarks/diagnose_fast.py``.

    python -m validation.diagnosis.timing run      # 3 warm runs, 1 with a TS target, then report
    python -m validation.diagnosis.timing report   # timing.md from timing/runs.jsonl

``run`` calls the benchmark with ``--append timing/runs.jsonl`` (one JSON object per run, with
the commit, the machine and its load); ``report`` reads only that file.
"""
from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from validation.report import publish

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RAW = HERE / "timing" / "runs.jsonl"
LIMIT_S = 600.0  # issue 6: under 10 minutes on one core
#: the runs ``run`` makes: label, extra benchmark arguments
PLAN = [("warm", []), ("warm", []), ("warm", []), ("warm, TS target", ["--tensile"])]


def run() -> None:
    for label, extra in PLAN:
        with tempfile.TemporaryDirectory(prefix="diagnose_fast_") as work:
            subprocess.run([sys.executable, "-m", "benchmarks.diagnose_fast",
                            "--out", work, "--append", str(RAW), "--label", label, *extra],
                           check=True, cwd=ROOT, stdout=subprocess.DEVNULL)


def load() -> list[dict]:
    return [json.loads(x) for x in RAW.read_text().splitlines() if x.strip()]


def render(runs: list[dict]) -> str:
    m = runs[0]["machine"]
    lines = [
        "# `rocklab diagnose --fidelity fast`, calibration included: time on one core", "",
        "Requirement (issue 6): with `fast`, a data set the size of the hidden-effect ones (a few "
        "curves, 10–20 peaks) is diagnosed, calibration included, in under 10 minutes on one "
        "core, and the report says which fidelity produced it.", "",
        "Rendered by `python validation/diagnosis/timing.py report` from `timing/runs.jsonl`, "
        "written by `benchmarks/diagnose_fast.py --append` (`timing.py run`; the benchmark's "
        "docstring says what it times: a closed-form data set of 3 UCS curves with a closure "
        "toe and 3 triaxial peaks at each of 10, 20, 35 and 50 MPa on a Hoek–Brown envelope, "
        "diagnosed without `--material`, so the base model is calibrated first; one "
        "single-threaded process pinned to one CPU; specimens generated afresh). Machine: "
        f"{m['n_cpus']} × \"{m['cpu_model']}\", Python {m['python']}, numba {m['numba']}. "
        "CPU time is the figure to read when the machine is shared (the load column).", "",
        "| run | commit | data set | numba cache | wall [s] | CPU [s] | simulated tests "
        "(calibration) | calibration | report states fidelity | load (1 min, mean) |",
        "|---|---|---|---|---|---|---|---|---|---|"]
    for k, r in enumerate(runs, 1):
        d = r["dataset"]
        data = f"{d['n_curves']} curves + {d['n_peaks']} peaks" + (
            f" + {d['n_brazilian']} Brazilian" if d.get("n_brazilian") else "")
        cache = "warm" if r["machine"]["numba_cache_files_before"] else "cold (JIT compile)"
        cal = (f"{r['calibration_iterations']} iterations, "
               + ("converged" if r["calibration_converged"] else "**not** converged"))
        load = r["machine"]["loadavg_1min_sampled_mean"]
        lines.append(
            f"| {k} | {r['commit']}{' (modified)' if r.get('dirty') else ''} | {data} | {cache} | "
            f"{r['wall_s']:.1f} | {r['cpu_s']:.1f} | {r['n_simulated_tests']} "
            f"({r['n_simulated_tests_calibration']}) | {cal} | "
            f"{'yes' if r.get('report_states_fidelity') else 'no'} | "
            f"{'—' if load is None else f'{load:.1f}'} |")
    like = [r for r in runs if not r.get("tensile") and r["machine"]["numba_cache_files_before"]]
    lines.append("")
    if like:
        wall = statistics.median(r["wall_s"] for r in like)
        cpu = statistics.median(r["cpu_s"] for r in like)
        worst = max(r["cpu_s"] for r in runs)
        lines += [f"**Median of the {len(like)} like-for-like runs (warm cache, no TS target): "
                  f"{wall:.1f} s wall, {cpu:.1f} s CPU**, {LIMIT_S / cpu:.1f} times under the "
                  f"10-minute limit. The slowest run took {worst:.0f} s CPU. Every run is "
                  + ("under" if all(r["under_10_min_cpu"] for r in runs) else "**not** under")
                  + " the limit.", ""]
    return "\n".join(lines)


def main(argv=None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["run"]:
        run()
    elif argv[:1] != ["report"]:
        raise SystemExit(__doc__)
    publish(HERE / "timing.md", render(load()))


if __name__ == "__main__":
    main()
