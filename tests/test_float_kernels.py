"""rocklab asks numpy and OpenBLAS for their AVX2 kernels on every x86-64 machine with AVX2 and
FMA (rocklab._pin_float_kernels), so that the calibrator's Gaussian processes, and the fits
they are fed, give the same bits on an AVX-512 host as on an AVX2-only one.

Measured 2026-12-25 on an AMD EPYC with AVX-512 (numpy 2.4.6, OpenBLAS 0.3.31): with numpy's
own choice (X86_V4) np.exp, np.log and np.power and a scikit-learn GP prediction differ in
their last bits from the X86_V3 ones; the twin fj_gap04's flat-joint design then measured 61.1 %
at design point 11 where a Zen 1 host (X86_V3) had measured 65.9 %.

Each case runs in a fresh process, since both libraries read their settings once, on load.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import rocklab

ROOT = Path(__file__).resolve().parents[1]

# the fingerprint of what the pin governs: numpy's SIMD transcendental functions, a BLAS-backed
# Gaussian-process fit and prediction (the calibrator's surrogate), and the kernels that ran
SCRIPT = r'''
import hashlib, json, sys
import rocklab
import numpy as np
from rocklab.analysis.surrogate import Surrogate
from rocklab.results.store import blas_coretype, numpy_simd

rng = np.random.default_rng(0)
x = rng.random(100_000) * 10.0 - 5.0
z = rng.random((28, 4))
y = {"r": np.sin(3.0 * z).sum(axis=1) + 0.05 * rng.standard_normal(28)}
mean, sd = Surrogate(seed=0).fit(z, y).predict(rng.random((256, 4)))
digest = lambda a: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()
print(json.dumps({"exp": digest(np.exp(x)), "log": digest(np.log(np.abs(x) + 1e-3)),
                  "power": digest(np.power(np.abs(x), 1.7)), "gp": digest(mean["r"]),
                  "gp_sd": digest(sd["r"]), "numpy_simd": numpy_simd(),
                  "blas_coretype": blas_coretype(), "pinned": rocklab.FLOAT_KERNELS_PINNED}))
'''


def _run(**env_changes) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "ROCKLAB_FLOAT_KERNELS")}
    env.update(env_changes, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, cwd=ROOT, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


needs_avx2 = pytest.mark.skipif(not rocklab._cpu_has_avx2_fma(),
                                reason="the pin applies to x86-64 CPUs with AVX2 and FMA")


@pytest.mark.slow
@needs_avx2
def test_rocklab_runs_the_avx2_kernels_as_an_avx2_only_host_would():
    pinned = _run()
    assert pinned["pinned"] is True
    assert pinned["numpy_simd"] == "X86_V3" and pinned["blas_coretype"] == "Haswell"
    # an AVX2-only host (x86-64-v3, e.g. a Zen 1), emulated: numpy without its AVX-512 paths and
    # OpenBLAS's Haswell kernels, rocklab leaving both alone
    avx2_host = _run(ROCKLAB_FLOAT_KERNELS="native",
                     NPY_DISABLE_CPU_FEATURES=rocklab.NUMPY_DISABLED_FEATURES,
                     OPENBLAS_CORETYPE=rocklab.BLAS_CORETYPE)
    assert avx2_host["pinned"] is False
    for key in ("exp", "log", "power", "gp", "gp_sd"):
        assert pinned[key] == avx2_host[key], key


@pytest.mark.slow
@needs_avx2
def test_unpinned_on_an_avx512_host_the_bits_differ():
    """Why the pin exists: on a host whose numpy dispatches AVX-512, its own choice rounds
    otherwise (skipped on AVX2-only hosts, where there is nothing to differ)."""
    native = _run(ROCKLAB_FLOAT_KERNELS="native")
    if native["numpy_simd"] != "X86_V4":
        pytest.skip(f"numpy runs {native['numpy_simd']} here: no AVX-512 paths to compare")
    pinned = _run()
    assert native["pinned"] is False
    assert native["exp"] != pinned["exp"] or native["gp"] != pinned["gp"]


def test_provenance_names_the_float_kernels():
    from rocklab.results.store import collect_provenance

    prov = collect_provenance([])
    assert prov["numpy_simd"] and isinstance(prov["blas_coretype"], str)


def test_the_test_process_runs_on_the_pinned_kernels():
    """tests/conftest.py imports rocklab before numpy, so the tests compute as the CLI and the
    worker processes they spawn do (rocklab.FLOAT_KERNELS_PINNED; False only where the host
    has no AVX2 and FMA or ROCKLAB_FLOAT_KERNELS=native)."""
    import os

    import rocklab

    if os.environ.get("ROCKLAB_FLOAT_KERNELS", "").lower() == "native" \
            or not rocklab._cpu_has_avx2_fma():
        pytest.skip("nothing to pin on this host")
    assert rocklab.FLOAT_KERNELS_PINNED
