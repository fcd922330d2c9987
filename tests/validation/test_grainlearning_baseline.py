"""The GrainLearning baseline's bookkeeping (validation/calibration/grainlearning): how lab tests
are counted to the tolerance, and (only where GrainLearning is installed: it needs numpy < 2,
so not beside rocklab) its driver on a stand-in server. No lab test runs here."""
from __future__ import annotations

import importlib
import json
import math
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def bl():
    return importlib.import_module("validation.calibration.grainlearning.baseline")


def test_lab_tests_are_counted_up_to_the_first_evaluation_within_the_tolerance(bl):
    evals = [{"n_tests": 5, "worst_error_percent": 30.0},
             {"n_tests": 5, "worst_error_percent": math.inf},
             {"n_tests": 10, "worst_error_percent": 4.9},
             {"n_tests": 5, "worst_error_percent": 1.0}]
    assert bl._reach(evals) == {"reached": True, "tests": 20, "index": 2, "worst": 4.9,
                                "total": None}
    miss = bl._reach(evals[:2])
    assert not miss["reached"] and miss["worst"] == 30.0 and miss["total"] == 10


def test_worst_error_is_over_all_six_properties(bl):
    tgt = dict.fromkeys(bl.PROPS, 10.0)
    assert bl.worst_error(dict(tgt, poisson=10.6), tgt) == pytest.approx(6.0)
    assert bl.worst_error(dict(tgt, poisson=math.nan), tgt) == math.inf


SERVER = """
import json, math, sys
tgt = dict(ucs_mpa=100.0, tensile_strength_mpa=20.0, young_gpa=30.0, poisson=0.3,
           friction_angle_deg=35.0, cohesion_mpa=25.0)
space = [["a", "shape", 1.0, 5.0, True], ["b", "shape", 0.0, 1.0, False]]
for line in sys.stdin:
    r = json.loads(line)
    if r["op"] == "setup":
        out = dict(space=space, scales=[], targets=tgt, tolerance_percent=5.0)
    elif r["op"] == "eval":
        p = {k: v * (1 + 0.1 * r["x"][1]) for k, v in tgt.items()}
        out = dict(params={}, genesis={}, properties=p, n_tests=5, cpu_s=0.0,
                   worst_error_percent=max(100 * abs(p[k] / tgt[k] - 1) for k in tgt))
    else:
        break
    print(json.dumps(out), flush=True)
"""


def test_driver_runs_grainlearnings_filter_on_a_stand_in_server(tmp_path, bl):
    pytest.importorskip("grainlearning")
    (tmp_path / "server.py").write_text(SERVER)
    settings = dict(bl.GL_SETTINGS, num_samples=8, num_iter=1)
    out = tmp_path / "gl.json"
    subprocess.run([sys.executable, str(bl.HERE / "gl_driver.py"), "raw", "--out", str(out),
                    "--server", f"{sys.executable} {tmp_path / 'server.py'}",
                    "--settings", json.dumps(settings)], check=True, timeout=120)
    rec = json.loads(out.read_text())
    # the unscrambled Halton start's first sample sits on the lower bounds: within 5 %
    assert rec["evaluations"][0]["x"] == [0.0, 0.0]
    assert rec["stop"].startswith("reached 5 %") and len(rec["evaluations"]) == 1
