"""rocklab: a virtual rock-mechanics laboratory.

A 2D bonded-particle discrete element engine implementing PFC's linear contact and linear
parallel-bond models (Potyondy & Cundall 2004), lab tests (UCS, Brazilian, triaxial) as
plugins, studies, analyses and calibration.
"""
import os as _os
import sys as _sys

__version__ = "0.1.0"

#: The OpenBLAS kernel set and the numpy SIMD features rocklab asks for on x86-64 CPUs with AVX2
#: and FMA (x86-64-v3): :func:`_pin_float_kernels`.
BLAS_CORETYPE = "Haswell"
NUMPY_DISABLED_FEATURES = "X86_V4 AVX512_ICL AVX512_SPR"


def _cpu_has_avx2_fma() -> bool:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    return {"avx2", "fma"} <= flags
    except OSError:
        pass
    return False


def _pin_float_kernels() -> bool:
    """Make numpy and its OpenBLAS round alike on every x86-64 machine with AVX2 and FMA.

    Why: both pick their kernels by CPU when they load, and the kernels round differently.
    Measured 2026-12-25 on an AMD EPYC with AVX-512 (numpy 2.4.6, OpenBLAS 0.3.31): numpy's
    AVX-512 (X86_V4) ``exp``, ``log`` and ``power`` differ in the last bits from its AVX2
    (X86_V3) ones, OpenBLAS's SkylakeX kernels from its Haswell ones, and so do a
    scikit-learn Gaussian-process prediction and the Mohr-Coulomb and moduli fits built on
    them. The calibrator fits Gaussian processes and picks its batch points from near-ties, so
    a twin calibration's 20th evaluation landed elsewhere on this host than on a Zen 1 host
    (no AVX-512) with the same code and lab-test numbers. The engine's own loops (numba) were
    already alike across CPU targets (tests/engine/test_kernel_cache.py). So rocklab asks for
    the AVX2 paths: numpy's AVX-512 dispatch off (``NPY_DISABLE_CPU_FEATURES``) and OpenBLAS's
    Haswell kernels (``OPENBLAS_CORETYPE``), which every x86-64 CPU since 2013 runs. Both are
    read once, when numpy loads: where numpy came before rocklab nothing is pinned, and
    provenance records the kernels that ran (``numpy_simd``, ``blas_coretype``).
    ``ROCKLAB_FLOAT_KERNELS=native`` leaves both libraries their own choice. Returns whether
    it pinned."""
    if _os.environ.get("ROCKLAB_FLOAT_KERNELS", "").lower() == "native" \
            or "numpy" in _sys.modules:
        return False
    import platform

    if platform.machine().lower() not in ("x86_64", "amd64") or not _cpu_has_avx2_fma():
        return False
    _os.environ["OPENBLAS_CORETYPE"] = BLAS_CORETYPE
    disabled = _os.environ.get("NPY_DISABLE_CPU_FEATURES", "").split()
    _os.environ["NPY_DISABLE_CPU_FEATURES"] = " ".join(
        disabled + [f for f in NUMPY_DISABLED_FEATURES.split() if f not in disabled])
    return True


FLOAT_KERNELS_PINNED = _pin_float_kernels()
