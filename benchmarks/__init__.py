"""Engine benchmarks: each script a module run from the repository root, ``python -m
benchmarks.<script> ...`` (its docstring gives the arguments); :mod:`benchmarks.bench_common`
sets the environment every benchmark shares. The raw results are under ``results/``."""
