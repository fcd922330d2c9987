"""Wall and CPU time of ``rocklab diagnose --fidelity fast`` with calibration, on one core.

Issue 6 asks that, with ``fast``, a data set the size of the hidden-effect ones (a few curves,
10–20 peaks) is diagnosed, calibration included, in under 10 minutes on one core, and that the
report says which fidelity produced it. This script checks exactly that.

Usage::

    NUMBA_CACHE_DIR=/tmp/nc python -m benchmarks.diagnose_fast [--out DIR] [--tensile] \
        [--eps-c 3e-4] [--m-i 15] [--keep-specimen-cache] [--cpu K]

What it does:

1. builds a closed-form data set with :func:`rocklab.analysis.synthetic.programme_dataset`
   (the generators the hidden-effect tests use): 3 UCS curves with a closure toe
   (``--eps-c``, default 3e-4) and 3 replicate triaxial peaks at 10, 20, 35 and 50 MPa on a
   Hoek–Brown envelope (``--m-i``, default 15), sigma_ci 100 MPa, E 40 GPa: 15 peaks, 3 curves;
   ``--tensile`` adds 3 Brazilian values around 8 MPa (and TS as a calibration target);
2. runs ``python -m rocklab.cli diagnose DATA --fidelity fast --out DIR/diagnosis`` **without
   --material** (so the base model is calibrated first) in one single-threaded process
   (``NUMBA_NUM_THREADS=1``; the CLI runs the seeds serially), pinned to one CPU
   (``--cpu``, default the last one) — one worker, one core;
3. prints one JSON object: ``wall_s``, ``cpu_s`` (user + system CPU of the diagnosis process,
   read with ``getrusage(RUSAGE_CHILDREN)``, plus this process's own over the same span),
   ``n_simulated_tests`` (calibration + comparison, from ``findings.json``), the calibration's
   iterations and convergence, ``fidelity``, whether ``report.md`` states the fidelity, the
   findings, and machine information (``/proc/cpuinfo``, ``os.getloadavg()`` before, after and
   sampled every 10 s during the run).

Specimens are generated afresh (a private, empty ``ROCKLAB_CACHE_DIR`` under ``DIR``) unless
``--keep-specimen-cache`` is given, so genesis is part of the timing, as on a fresh machine. The
numba cache (``NUMBA_CACHE_DIR``) is used as it is: the JSON says whether it held compiled code.
Results: ``validation/diagnosis/timing.md``.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def cpu_info() -> dict:
    info = {"cpu_model": "unknown", "n_cpus": os.cpu_count(), "mhz": None}
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name") and info["cpu_model"] == "unknown":
                info["cpu_model"] = line.split(":", 1)[1].strip()
            elif line.startswith("cpu MHz") and info["mhz"] is None:
                info["mhz"] = float(line.split(":", 1)[1])
    except OSError:
        pass
    return info


def numba_cache_files(path: str | None) -> int:
    """Compiled-code files in the numba cache: ``NUMBA_CACHE_DIR``, or without it the
    ``__pycache__`` folders of the rocklab package (numba's default place)."""
    root = Path(path) if path else REPO / "rocklab"
    if not root.is_dir():
        return 0
    return sum(1 for _ in root.rglob("*.nbc"))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=None, help="working folder (default: a temp dir)")
    ap.add_argument("--eps-c", type=float, default=3e-4, help="hidden closure toe strain")
    ap.add_argument("--m-i", type=float, default=15.0, help="hidden Hoek-Brown m_i (0: straight)")
    ap.add_argument("--tensile", action="store_true", help="add 3 Brazilian values (TS target)")
    ap.add_argument("--keep-specimen-cache", action="store_true",
                    help="use the caller's ROCKLAB_CACHE_DIR instead of an empty private one")
    ap.add_argument("--cpu", type=int, default=None, help="CPU to pin to (default: the last)")
    ap.add_argument("--fidelity", default="fast")
    ap.add_argument("--append", type=Path, default=None,
                    help="also append the JSON object as one line to this file (the raw file "
                         "of validation/diagnosis/timing.md: validation/diagnosis/timing/runs.jsonl)")
    ap.add_argument("--label", default="", help="what the run is (kept in the JSON)")
    args = ap.parse_args(argv)

    from rocklab.analysis.synthetic import ClosedFormProgramme, programme_dataset

    work = args.out or Path(tempfile.mkdtemp(prefix="diagnose_fast_"))
    work.mkdir(parents=True, exist_ok=True)
    data = work / "data"
    ds = programme_dataset(data, ClosedFormProgramme(eps_c=args.eps_c, m_i=args.m_i or None,
                                                     tensile_mpa=8.0 if args.tensile else None),
                           seed=0, name="benchmark-programme")
    out = work / "diagnosis"
    env = dict(os.environ)
    for v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[v] = "1"
    if not args.keep_specimen_cache:
        env["ROCKLAB_CACHE_DIR"] = str(work / "specimen_cache")
    cpu = args.cpu if args.cpu is not None else sorted(os.sched_getaffinity(0))[-1]
    cmd = [sys.executable, "-m", "rocklab.cli", "diagnose", str(data), "--fidelity",
           args.fidelity, "--out", str(out), "--force"]
    nbc_before = numba_cache_files(env.get("NUMBA_CACHE_DIR"))
    load_before = list(os.getloadavg())
    ru0_c = resource.getrusage(resource.RUSAGE_CHILDREN)
    ru0_s = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    with open(work / "diagnose.log", "w") as logf:
        proc = subprocess.Popen(cmd, env=env, stdout=logf, stderr=subprocess.STDOUT,
                                preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
        samples = []
        while proc.poll() is None:
            time.sleep(1.0)
            if time.perf_counter() - t0 >= 10 * (len(samples) + 1):
                samples.append(os.getloadavg()[0])
    wall = time.perf_counter() - t0
    ru1_c = resource.getrusage(resource.RUSAGE_CHILDREN)
    ru1_s = resource.getrusage(resource.RUSAGE_SELF)
    cpu_child = (ru1_c.ru_utime - ru0_c.ru_utime) + (ru1_c.ru_stime - ru0_c.ru_stime)
    cpu_self = (ru1_s.ru_utime - ru0_s.ru_utime) + (ru1_s.ru_stime - ru0_s.ru_stime)
    result: dict = {"benchmark": "diagnose_fast", "exit_code": proc.returncode,
                    "command": " ".join(cmd[1:]), "fidelity": args.fidelity,
                    "wall_s": round(wall, 2), "cpu_s": round(cpu_child + cpu_self, 2),
                    "cpu_s_diagnose_process": round(cpu_child, 2),
                    "under_10_min_cpu": cpu_child + cpu_self < 600.0,
                    "pinned_cpu": cpu, "threads": 1}
    fj = out / "findings.json"
    if fj.exists():
        doc = json.loads(fj.read_text())
        cal = doc.get("calibration") or {}
        result.update(
            n_simulated_tests=doc.get("n_simulated_tests"),
            n_simulated_tests_calibration=cal.get("n_simulated_tests"),
            calibration_iterations=cal.get("iterations"),
            calibration_converged=cal.get("converged"),
            calibration_errors_percent=cal.get("errors_percent"),
            comparison_seeds=doc.get("seeds"),
            findings=[f["effect"] for f in doc.get("findings", [])],
            not_testable=[f["effect"] for f in doc.get("not_testable", [])],
            diagnosis_wall_s=doc.get("wall_s"),
            material_source=doc.get("material_source"))
        report = (out / "report.md").read_text()
        result["report_states_fidelity"] = f"**{args.fidelity}** fidelity" in report
        result["report_first_line"] = next((ln for ln in report.splitlines()
                                            if ln.startswith("Produced by")), None)
    sp = ds.specimens
    result["dataset"] = {"folder": "DIR/data", "n_curves": sum(s.curve is not None for s in sp),
                         "n_peaks": sum(s.test in ("ucs", "triaxial") for s in sp),
                         "n_brazilian": sum(s.test == "brazilian" for s in sp),
                         "confinements_mpa": sorted({s.confining_mpa for s in sp
                                                     if s.test == "triaxial"}),
                         "eps_c": args.eps_c, "m_i": args.m_i or None}
    import numba

    result["machine"] = {**cpu_info(), "hostname": platform.node(),
                         "python": platform.python_version(), "numba": numba.__version__,
                         "loadavg_before": load_before, "loadavg_after": list(os.getloadavg()),
                         "loadavg_1min_sampled_mean": (round(sum(samples) / len(samples), 2)
                                                       if samples else None),
                         "numba_cache_dir": env.get("NUMBA_CACHE_DIR"),
                         "numba_cache_files_before": nbc_before,
                         "specimen_cache": env.get("ROCKLAB_CACHE_DIR", "default")}
    from rocklab.results.store import source_commit

    commit = source_commit()
    result.update(label=args.label, eps_c=args.eps_c, m_i=args.m_i, tensile=args.tensile,
                  commit=commit["short"], dirty=commit["dirty"],
                  finished_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    # the machine's folders are not part of the record (committed raw files name none)
    result["machine"]["numba_cache_dir"] = "set" if env.get("NUMBA_CACHE_DIR") else None
    result["machine"]["specimen_cache"] = ("private, empty" if not args.keep_specimen_cache
                                           else "the caller's")
    result["command"] = result["command"].replace(str(work), "DIR")
    print(json.dumps(result, indent=1))
    if args.append is not None:
        args.append.parent.mkdir(parents=True, exist_ok=True)
        with args.append.open("a") as fh:
            fh.write(json.dumps(result) + "\n")
    return result


if __name__ == "__main__":
    sys.exit(0 if main().get("exit_code") == 0 else 1)
