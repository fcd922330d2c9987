"""What calibration.json records beside the search (issue 28 item 6): the sensitivities the
surrogate learned (Sobol' indices of its mean, range effects, length-scales) and the cost
(distinct lab tests by stage and fidelity, CPU time from each lab test's own wall time). No
engine run."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from rocklab.analysis.calibration import CalibrationResult, Evaluation, cost_record
from rocklab.analysis.surrogate import Surrogate, sensitivities


def test_sobol_indices_and_range_effects_of_an_additive_response():
    # y = 2 z0 + z1 (z2 inert), z uniform on the unit cube: V = (4 + 1) / 12, so the
    # first-order (= total, no interaction) indices are 4/5, 1/5 and 0 (Sobol' 2001); the
    # range effects 2, 1, 0. A wavy response, sin(6 z0), has a short length-scale along z0
    # and the flat end (the bound, 20) along the others
    rng = np.random.default_rng(3)
    z = rng.random((40, 3))
    y = 2.0 * z[:, 0] + z[:, 1] + 0.002 * rng.standard_normal(40)
    sur = Surrogate(seed=0).fit(z, {"poisson": y, "friction_angle_deg": np.sin(6.0 * z[:, 0])})
    both = sensitivities(sur, ["a", "b", "c"], np.array([0.3, 0.6, 0.5]))
    out = both["poisson"]
    assert out["first_order"] == pytest.approx({"a": 0.8, "b": 0.2, "c": 0.0}, abs=0.04)
    assert out["total"] == pytest.approx({"a": 0.8, "b": 0.2, "c": 0.0}, abs=0.04)
    assert out["range_effect"] == pytest.approx({"a": 2.0, "b": 1.0, "c": 0.0}, abs=0.05)
    assert out["n_points"] == 40 and 0.0 < out["noise_sd"] < 0.02  # the 0.002 noise, as fitted
    wavy = both["friction_angle_deg"]
    assert wavy["length_scale"]["a"] < 1.0
    assert wavy["length_scale"]["b"] > 10.0 and wavy["length_scale"]["c"] > 10.0
    assert wavy["first_order"]["a"] == pytest.approx(1.0, abs=0.03)
    # the ends of the box are where the process has the fewest neighbours
    assert wavy["range_effect"]["a"] == pytest.approx(math.sin(6.0), abs=0.1)


def _ev(stage, fidelity, seeds, params, test_walls, phase=None, before=None):
    timing = [{"seed": s, "wall_s": sum(test_walls) + 0.5, "process_cpu_s": 0.5 * sum(test_walls),
               "tests": [{"test": f"t{k}", "n_tests": 1, "wall_s": w}
                         for k, w in enumerate(test_walls)]} for s in seeds]
    ev = Evaluation(dict(params), {}, {}, [{} for _ in seeds], len(seeds) * len(test_walls),
                    1.0, fidelity=fidelity, stage=stage, seeds=tuple(seeds),
                    geometry_mm={"rect_width_mm": 8.0 if fidelity == "tiny" else 16.0},
                    seed_timing=timing, phase=phase or "")
    return ev


def test_cost_counts_each_seed_programme_once_and_cpu_from_the_lab_tests():
    p, q = {"kratio": 2.0}, {"kratio": 3.0}
    design = [_ev("search", "tiny", (1, 2), p, [1.0, 2.0], "design"),
              _ev("search", "tiny", (1, 2), q, [1.0, 2.0], "design")]
    optimum = _ev("search", "tiny", (1, 2), q, [1.0, 2.0], "optimum")  # the same programmes
    verify = _ev("verify", "fast", (1, 2), q, [4.0, 6.0])
    grown = _ev("verify", "fast", (1, 2, 3, 4), q, [4.0, 6.0])  # holds verify's seeds 1, 2
    res = CalibrationResult({}, optimum, [*design, optimum, verify, grown], wall_s=42.0,
                            workers=2)
    cost = cost_record(res)
    rows = {(r["stage"], r["fidelity"]): r for r in cost["rows"]}
    assert rows[("design", "tiny")] == {"stage": "design", "fidelity": "tiny",
                                        "n_evaluations": 2, "n_lab_tests": 8, "cpu_s": 12.0}
    assert rows[("optimum", "tiny")]["n_lab_tests"] == 0  # read back, not run again
    assert rows[("verify", "fast")]["n_evaluations"] == 2
    assert rows[("verify", "fast")]["n_lab_tests"] == 8  # seeds 1-4 once each
    assert cost["by_stage"] == {"design": 8, "optimum": 0, "verify": 8}
    assert cost["by_fidelity"] == {"tiny": 8, "fast": 8}
    assert cost["n_lab_tests"] == 16
    assert cost["cpu_s"] == pytest.approx(4 * 3.0 + 4 * 10.0)
    assert cost["cpu_hours"] == pytest.approx(cost["cpu_s"] / 3600)
    assert cost["programme_wall_s"] == pytest.approx(4 * 3.5 + 4 * 10.5)
    assert cost["process_cpu_s"] == pytest.approx(0.5 * cost["cpu_s"])
    assert cost["wall_s"] == 42.0 and cost["workers"] == 2
    # a stand-in simulator reports no lab test: its programme's wall time is the CPU time
    fake = _ev("search", "tiny", (1,), p, [], "design")
    fake.seed_timing = [{"seed": 1, "wall_s": 0.25, "tests": []}]
    fake.n_tests = 5
    c = cost_record(CalibrationResult({}, fake, [fake]))
    assert c["n_lab_tests"] == 5 and c["cpu_s"] == 0.25
    assert not math.isnan(c["programme_wall_s"])


def test_seed_programmes_on_an_executor_keep_their_order_report_progress_and_fail_loudly(
        monkeypatch):
    """The executor's seed programmes come back in the specs' order whatever order they end
    in, each with its timing; while they run, progress lines say how many are done; one that
    fails raises (the others not yet started are cancelled)."""
    import time
    from concurrent.futures import ThreadPoolExecutor

    import rocklab.analysis.calibration as calmod
    from rocklab.analysis.calibration import CalibrationOptions, Calibrator

    def slow_first(spec_data, store=None):
        seed = spec_data["run"]["seed"]
        time.sleep(0.4 if seed == 1 else 0.05)  # seed 1 ends last
        return {"ucs_mpa": 100.0 + seed, "young_gpa": 20.0, "poisson": 0.25}

    monkeypatch.setattr(calmod, "_evaluate_seed", slow_first)
    lines = []
    with ThreadPoolExecutor(2) as pool:
        cal = Calibrator({"ucs_mpa": 100.0, "young_gpa": 20.0},
                         CalibrationOptions(seeds=(1, 2, 3, 4), tests=("ucs",),
                                            search="newton"), executor=pool, log=lines.append)
        out = cal._collect([{"run": {"seed": s}} for s in (1, 2, 3, 4)], None, 5, "tiny",
                           every_s=0.01, heartbeat_s=0.02)
        assert [props["ucs_mpa"] for props, _ in out] == [101.0, 102.0, 103.0, 104.0]
        assert [t["seed"] for _, t in out] == [1, 2, 3, 4]
        assert all(t["wall_s"] > 0 and t["tests"] == [] and t["process_cpu_s"] >= 0
                   for _, t in out)
        assert lines and all(re.match(r"  \d of 4 seed programmes done \(\d+ lab tests at "
                                      r"tiny, \d+ s\)$", m) for m in lines)
        assert any(m.startswith("  3 of 4") for m in lines)  # seeds 2-4 done, 1 running

        def fails(spec_data, store=None):
            if spec_data["run"]["seed"] == 2:
                raise RuntimeError("seed 2 collapsed")
            time.sleep(0.05)
            return {"ucs_mpa": 1.0}

        monkeypatch.setattr(calmod, "_evaluate_seed", fails)
        with pytest.raises(RuntimeError, match="seed 2 collapsed"):
            cal._collect([{"run": {"seed": s}} for s in (1, 2, 3, 4)], None, 5, "tiny")
