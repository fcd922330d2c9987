"""The same spec and seed must give the same numbers whether a process found the time loop
compiled in numba's on-disk cache or not.

With the fastmath flag 'contract' (once in rocklab.engine.kernel.FASTMATH), numba 0.68's
in-process compile and the object code it caches fused multiply-adds differently, so the process
that compiled a loop and every later one gave other numbers. Measured on the main job's Brazilian
(packing seed 1, 2026-12-24): 91,750 steps and TS 8.0036 MPa in the process that compiled the
flat-joint loop, 61,000 steps and 7.9862 MPa in the next one, which loaded it; a fresh machine's
first run compiles, which is why it printed other figures than the records. The flag is gone.
With 'reassoc' (still in the 2D loop's flags, for speed) the two still differed on other
materials (below: TS 20.737 against 18.680 MPa), so no process runs a loop it compiled: a child
process compiles and caches it, and every process loads it (rocklab.engine.kernel.loaded).

Here two fresh processes share empty kernel and numba caches: the first finds nothing cached
(its child compiles the genesis loop and the flat-joint loop), the second loads both. Each packs
the specimen itself (its own specimen cache) and runs a Brazilian test on it; their particle
positions and results must agree to the last bit.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r'''
import hashlib, os, sys, yaml
from pathlib import Path
os.environ["ROCKLAB_CACHE_DIR"] = sys.argv[1]  # a specimen cache of its own: each process packs
from rocklab.genesis.specimen import get_specimen
from rocklab.runner import run_spec
from rocklab.spec.models import load_run_spec

# a flat joint whose Brazilian read TS 20.737 MPa in the process that compiled its loop and
# 18.680 MPa in one that loaded it, before rocklab.engine.kernel.loaded (2026-12-25)
spec = {"schema_version": 1, "name": "cache", "run": {"seed": 1},
        "specimens": {"disk": {"shape": "disk", "diameter_mm": 10, "seed": 3,
                               "installation_gap_ratio": 0.3}},
        "material": {"model": "flat_joint", "emod_gpa": 21.0, "kratio": 1.8,
                     "fj_tensile_mpa": 9.0, "fj_cohesion_mpa": 70.0, "friction": 1.0,
                     "fj_friction_angle_deg": 30.0, "fj_radius_multiplier": 1.0,
                     "fj_elements": 2, "slit_fraction": 0.0},
        "tests": [{"test": "brazilian", "specimen": "disk", "frames": 0}]}
path = Path(sys.argv[1]) / "cache.yaml"
path.parent.mkdir(parents=True, exist_ok=True)
path.write_text(yaml.safe_dump(spec))
run = load_run_spec(path)
(result,) = run_spec(run, workers=1).tests
specimen = get_specimen(run.specimens["disk"])  # the one the run packed
print("packing", hashlib.sha256(specimen.x.tobytes() + specimen.y.tobytes()).hexdigest())
print("steps", result.steps)
print("ts", repr(result.summary["tensile_strength_mpa"]))
print("cracks", len(result.cracks["step"]))
'''


def _advance_index(numba_cache: Path) -> list[Path]:
    """numba's cache index of the flat-joint loop's ``advance`` (one file per function)."""
    return sorted(numba_cache.rglob("rocklab_kernel_rocklab_contact_flat_joint_*.advance-*.nbi"))


def test_a_loaded_loop_and_another_cpu_target_give_the_numbers_of_the_compiled_one(tmp_path):
    """Also: a fresh host compiles the loops for its own CPU. The same Brazilian compiled for the
    generic x86-64 target (no AVX: what an older or another vendor's host could get), in caches
    of its own, must agree to the last bit with this host's, so the committed records do not
    depend on the machine they ran on (issue 28 item 5). Measured 2026-12-25 on a znver1 host:
    the host, generic, haswell and skylake-avx512 targets all gave the same packing hash,
    7,100 steps, TS 20.090363820346074 MPa and 143 cracks."""
    kernels, numba_cache = tmp_path / "kernels", tmp_path / "numba"
    # empty caches: the first process compiles every jitted function, the second loads them all
    env = dict(os.environ, ROCKLAB_KERNEL_DIR=str(kernels), NUMBA_CACHE_DIR=str(numba_cache),
               PYTHONPATH=str(ROOT))
    for key in ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"):
        env.pop(key, None)  # this host's CPU

    def run(tag: str, env=env) -> str:
        out = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path / f"specimens_{tag}")],
                             env=env, cwd=ROOT, capture_output=True, text=True, timeout=1800)
        assert out.returncode == 0, out.stderr[-3000:]
        return out.stdout

    compiled = run("compiled")
    index = _advance_index(numba_cache)
    assert index, "the first process cached no flat-joint loop"
    stamps = {p: p.stat().st_mtime_ns for p in index}
    loaded = run("loaded")
    # the second process loaded the loop: numba wrote no new overload into the index
    assert {p: p.stat().st_mtime_ns for p in index} == stamps
    assert loaded == compiled
    assert "steps" in compiled and "ts " in compiled
    generic = run("generic", dict(env, NUMBA_CPU_NAME="generic",
                                  ROCKLAB_KERNEL_DIR=str(tmp_path / "kernels_generic"),
                                  NUMBA_CACHE_DIR=str(tmp_path / "numba_generic")))
    assert generic == compiled


SCRIPT3 = r'''
import hashlib, sys
from rocklab.contact.parallel_bond3d import MODEL
from rocklab.genesis.specimen3d import Specimen3Spec, generate_specimen3
from rocklab.labtests.ucs3d import UCS3Params, run_brazilian3

material = MODEL.material(MODEL.Params(
    emod_gpa=20.0, kratio=2.0, pb_emod_gpa=20.0, pb_kratio=2.0, pb_tensile_mpa=30.0,
    strength_ratio=1.5, friction=0.5, pb_friction_angle_deg=30.0, pb_radius_multiplier=1.0))
specimen = generate_specimen3(Specimen3Spec(shape="disk3d", diameter_mm=8,
                                            installation_gap_ratio=0.1, seed=1))
out = run_brazilian3(specimen, material, UCS3Params(), seed=1)
print("packing", hashlib.sha256(specimen.x.tobytes() + specimen.z.tobytes()).hexdigest())
print("steps", out["steps"])
print("ts", repr(out["tensile_strength_mpa"]))
print("cracks", out["n_cracks"])
'''


def test_the_3d_loop_loaded_gives_the_numbers_of_the_compiled_one(tmp_path):
    """The 3D loop (rocklab.engine.kernel3d_template) compiled in one process and loaded from
    the caches in the next must give the same bits: genesis of an 8 mm disk3d (linear law) and
    its Brazilian (parallel bond). With the fastmath flag 'reassoc' in the 3D loop they did not
    (2026-12-25: the Brazilian's TS 9.9004 MPa compiled, 9.8996 MPa loaded, and a cylinder's UCS
    63.13 against 61.81 MPa); rocklab.engine.kernel.FASTMATH_3D leaves it out."""
    env = dict(os.environ, ROCKLAB_KERNEL_DIR=str(tmp_path / "kernels"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"), PYTHONPATH=str(ROOT))

    def run() -> str:
        out = subprocess.run([sys.executable, "-c", SCRIPT3], env=env, cwd=ROOT,
                             capture_output=True, text=True, timeout=1800)
        assert out.returncode == 0, out.stderr[-3000:]
        return out.stdout

    compiled = run()
    assert sorted((tmp_path / "numba").rglob("*.nbi")), "the first process cached nothing"
    loaded = run()
    assert "steps" in compiled and "ts " in compiled
    assert loaded == compiled
