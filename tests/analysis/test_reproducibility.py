"""The project's standard: the same spec and seed give the same numbers, bit for bit.

One packing seed of the lab programme (UCS curve, Brazilian, one triaxial stage) at tiny
fidelity, run in three fresh processes with different ``PYTHONHASHSEED`` (so dict/set ordering
of strings differs): two with an empty specimen cache each (genesis runs), one with the cache
the first filled (specimens read back from HDF5). Every float, the whole UCS curve included,
must be equal; the calibration's per-seed evaluation must give the same numbers as well.
About 40 s.
"""
from __future__ import annotations

import pytest

import json
import os
import subprocess
import sys

PARAMS = dict(emod_gpa=20.0, kratio=2.0, pb_emod_gpa=12.0, pb_kratio=2.0, pb_tensile_mpa=60.0,
              strength_ratio=1.0, friction=0.5, pb_friction_angle_deg=30.0,
              pb_radius_multiplier=1.0)

SCRIPT = r"""
import json, sys
from rocklab.analysis.calibration import _evaluate_seed
from rocklab.analysis.diagnosis import simulate_seed
from rocklab.programme import Programme

def exact(v):
    if isinstance(v, float):
        return v.hex()
    if isinstance(v, dict):
        return {str(k): exact(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [exact(x) for x in v]
    return v

params = json.loads(sys.argv[1])
tests, conf = ("ucs", "brazilian", "triaxial"), (10.0,)
sim = simulate_seed(params, 2, "tiny", tests, conf)
ev = _evaluate_seed(Programme(tests, conf, 0.05).spec_data("parallel_bond", params, 2, "tiny"))
print(json.dumps({"simulate": exact(sim), "evaluate": exact(ev)}))
"""


def _run(cache_dir, hash_seed: int) -> dict:
    env = dict(os.environ, ROCKLAB_CACHE_DIR=str(cache_dir), PYTHONHASHSEED=str(hash_seed),
               NUMBA_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(PARAMS)], env=env,
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_same_seed_gives_bit_identical_results_across_processes_and_cache_states(tmp_path):
    cold_a = _run(tmp_path / "a", 1)
    cold_b = _run(tmp_path / "b", 2)
    warm_a = _run(tmp_path / "a", 3)
    sim = cold_a["simulate"]
    assert len(sim["ucs"]["strain"]) > 20 and "10.0" in sim["triaxial"]
    for name, other in (("second empty cache", cold_b), ("warm cache", warm_a)):
        for part in ("simulate", "evaluate"):
            assert other[part] == cold_a[part], (
                f"{part} differs between the first run and the run with the {name}: "
                + ", ".join(k for k in cold_a[part] if cold_a[part][k] != other[part].get(k)))
    # the calibration's evaluation and the diagnosis' simulation agree with each other too
    assert cold_a["evaluate"]["ucs_mpa"] == sim["ucs"]["ucs_mpa"]
    assert cold_a["evaluate"]["tensile_strength_mpa"] == sim["tensile_strength_mpa"]
    assert cold_a["evaluate"]["sigma1_at_10_mpa"] == sim["triaxial"]["10.0"]
