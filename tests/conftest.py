"""Shared fixtures: an isolated specimen cache per test session, the CLI runner, and hand-built
lab-test results (fake runs, no engine) for the results and CLI tests."""
import math
import os

# One numba thread for the whole test process, set before numba starts its threading layer:
# the runner and the CLI set NUMBA_NUM_THREADS=1 around their worker pools (one single-threaded
# worker per core), and numba refuses to compile once the variable differs from the thread
# count it launched with (a later test's new kernel then failed: "Cannot set
# NUMBA_NUM_THREADS to a different value once the threads have been launched").
os.environ["NUMBA_NUM_THREADS"] = "1"

# rocklab before numpy: it pins numpy's and OpenBLAS's float kernels as they load
# (rocklab.FLOAT_KERNELS_PINNED), so the test process computes as the CLI and the worker
# processes it spawns do (with numpy first, a 3D triaxial in the test process and the same one
# in a spawned worker differed in the last bits, and theta by 0.06 %)
import rocklab  # noqa: E402,F401

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

# Property-based tests (tests/test_fuzz_inputs.py) draw from a profile, never from the machine:
# - "ci" (the default, what the README's test command and .ci/run use): derandomized (the same
#   examples on every machine for the pinned hypothesis version, pyproject.toml), no example
#   database, FUZZ_EXAMPLES examples per property;
# - "explore" (``pytest --hypothesis-profile explore tests/test_fuzz_inputs.py``): ten times the
#   examples, a random seed, the database in .hypothesis/; run before each stop, and pin what it
#   finds as an @example of the property (issue 33).
FUZZ_EXAMPLES = 40
_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("ci", max_examples=FUZZ_EXAMPLES, derandomize=True, database=None,
                          **_COMMON)
settings.register_profile("explore", max_examples=10 * FUZZ_EXAMPLES, derandomize=False,
                          **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


# Generated time loops (rocklab.engine.kernel.for_law) are named by a hash of their source, so
# they are shared with the user's runs and between sessions: numba's on-disk cache
# (NUMBA_CACHE_DIR) then compiles each law once, not once per test session (a fresh private
# folder gave every kernel a new path, and numba's cache is keyed by the file: about a minute of
# compilation per law and session). Set before ROCKLAB_CACHE_DIR is replaced below; inherited by
# the subprocesses and worker pools the tests start. Numba writes its cache files to a unique
# temporary file and renames it into place, so the xdist workers may share it.
os.environ.setdefault("ROCKLAB_KERNEL_DIR", os.path.join(
    os.environ.get("ROCKLAB_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache",
                                                        "rocklab"), "kernels"))


@pytest.fixture(scope="session", autouse=True)
def _rocklab_cache(tmp_path_factory):
    """A private specimen cache for the session, never the user's. Under pytest-xdist the
    workers of one session share it (the folder above their own base folders): a specimen is
    packed once per session, not once per worker (the cache is process-safe: a lock per
    specimen, files written whole)."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the controller's base folder, common to its workers
    folder = base / "rocklab-cache"
    folder.mkdir(exist_ok=True)
    os.environ.setdefault("ROCKLAB_CACHE_DIR", str(folder))
    yield


def pytest_xdist_auto_num_workers(config):
    """``-n auto`` (pyproject.toml's addopts): one worker per CPU this process may use (xdist
    would count physical cores, one on a 2-vCPU machine)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


@pytest.fixture(scope="session")
def cli():
    """The one CLI runner of the tests: typer's ``CliRunner()`` (``cli.invoke(app, args)``).

    With click >= 8.2 there is no ``mix_stderr``: ``res.stderr`` is always captured apart,
    ``res.stdout`` is stdout alone and ``res.output`` both streams as a terminal shows them.
    The runner keeps no state between invocations, so one per session serves every test, the
    hypothesis properties (no function-scoped fixture under @given) and module-scoped fixtures."""
    from typer.testing import CliRunner

    return CliRunner()


@pytest.fixture(scope="module")
def table5():
    """The paper's Table 5 (Dang et al. 2021: the 32 PFC2D runs of its L32 design, micro- and
    macro-parameters), one frame per test module (a test may change it); skipped if the
    reference data are missing."""
    import pandas as pd

    from rocklab.study.design import PAPER_TABLE5_CSV

    if not PAPER_TABLE5_CSV.exists():
        pytest.skip(f"reference data {PAPER_TABLE5_CSV} not available")
    return pd.read_csv(PAPER_TABLE5_CSV)


# ---- run specs --------------------------------------------------------------------------------
#: the parallel-bond material of the run specs the tests write (any valid material; the text of
#: a spec's ``material:`` block, 12 lines)
PB_MATERIAL_YAML = """\
material:
  model: parallel_bond
  emod_gpa: 17.5
  kratio: 2.1
  pb_emod_gpa: 10.5
  pb_kratio: 2.1
  pb_tensile_mpa: 85.0
  strength_ratio: 0.8
  friction: 0.5
  pb_friction_angle_deg: 45.0
  pb_radius_multiplier: 1.0
"""


@pytest.fixture(scope="session")
def run_spec_yaml():
    """``run_spec_yaml(name, specimens, tests)``: the text of a run spec named ``name`` with
    the ``specimens:`` and ``tests:`` entries given (YAML lines, each ending in a newline) and
    :data:`PB_MATERIAL_YAML` between them: the name on line 2, the specimens from line 4."""
    def build(name: str, specimens: str, tests: str) -> str:
        return (f"schema_version: 1\nname: {name}\nspecimens:\n{specimens}{PB_MATERIAL_YAML}"
                f"tests:\n{tests}")

    return build


# ---- fake runs: hand-built lab-test results (no engine run) ---------------------------------
# The builders are plain functions here, handed to the tests by the fixtures below (a test module
# never imports another test file); rocklab is imported inside them, not when pytest starts.
def _fake_frame(label: str, step: int, strain: float, nx: int = 6, ny: int = 10,
                broken: int = 0):
    """A grid of touching disks with bonds to the right and up neighbours."""
    from rocklab.labtests.base import Frame

    r = 0.5e-3
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = (2 * r * ii).ravel().astype(float)
    y = (2 * r * jj).ravel().astype(float)
    idx = np.arange(nx * ny).reshape(nx, ny)
    pairs = np.concatenate([np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()]),
                            np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])])
    state = np.full(len(pairs), 3, dtype=np.uint8)
    state[:broken] = 1
    state[broken: 2 * broken] = 2
    rng = np.random.default_rng(step)
    n = nx * ny
    return Frame(label, step, strain, x, y, np.full(n, r), rng.normal(size=n) * 1e-3,
                 rng.normal(size=n) * 1e-3, rng.normal(size=n), pairs[:, 0].astype(np.int64),
                 pairs[:, 1].astype(np.int64), state, rng.normal(size=len(pairs)) * 10.0)


def _fake_curves(n: int = 30, prefix: str = "", peak: float = 80.0) -> dict:
    eps = np.linspace(0, 0.01, n)
    sig = peak * np.sin(np.linspace(0, 0.8 * math.pi, n))
    return {prefix + "axial_strain": eps, prefix + "axial_stress_mpa": sig,
            prefix + "lateral_strain": -0.25 * eps,
            prefix + "top_force_n": sig * 1e3, prefix + "kinetic_energy_j": eps * 1e-3,
            prefix + "n_cracks_tensile": np.floor(np.linspace(0, 40, n)),
            prefix + "n_cracks_shear": np.floor(np.linspace(0, 10, n)),
            prefix + "time_s": eps * 10, prefix + "step": np.arange(n, dtype=np.int64) * 250}


def _fake_cracks(k: int = 12) -> dict:
    rng = np.random.default_rng(1)
    return {"step": np.arange(k, dtype=np.int64) * 400, "time_s": np.arange(k) * 1e-6,
            "x_m": rng.uniform(0, 5e-3, k), "y_m": rng.uniform(0, 9e-3, k),
            "particle_i": np.arange(k, dtype=np.int64), "particle_j": np.arange(k) + 1,
            "mode": (1 + (np.arange(k) % 3 == 0)).astype(np.int8),
            "normal_force_n": rng.normal(size=k), "shear_force_n": rng.normal(size=k),
            "moment_nm": rng.normal(size=k)}


def _fake_ucs():
    from rocklab.labtests.base import TestResult

    return TestResult(
        test="ucs", params={"specimen": "s1", "platen_velocity_m_s": 0.05, "frames": 3},
        curves=_fake_curves(), cracks=_fake_cracks(),
        summary={"ucs_mpa": 80.0, "young_gpa": 30.5, "poisson": math.nan,
                 "n_cracks_tensile": 40.0, "n_particles": 60.0},
        checks={"force_imbalance_at_half_peak": 0.004},
        warnings=["loading may be too fast: example"],
        frames=[_fake_frame("start", 0, 0.0), _fake_frame("f1", 2500, 0.005, broken=2),
                _fake_frame("peak", 3000, 0.006, broken=3),
                _fake_frame("end", 7000, 0.01, broken=8)],
        specimen_info={"porosity": 0.16, "seed_used": 3, "sizes": [1, 2]},
        wall_s=1.5, steps=7000)


def _fake_triaxial():
    from rocklab.labtests.base import TestResult

    curves = {}
    for s3, pk in ((5, 100.0), (10, 120.0), (20, 160.0)):
        curves.update(_fake_curves(25, f"c{s3}_", pk))
    curves["envelope_sigma3_mpa"] = np.array([5.0, 10.0, 20.0])
    curves["envelope_sigma1_mpa"] = np.array([100.0, 120.0, 160.0])
    return TestResult(
        test="triaxial", params={"specimen": "s1", "confining_mpa": [5.0, 10.0, 20.0]},
        curves=curves, cracks=_fake_cracks(5),
        summary={"c5_sigma1_peak_mpa": 100.0, "friction_angle_deg": 27.0,
                 "cohesion_mpa": 20.0},
        frames=[_fake_frame("c5_start", 0, 0.0), _fake_frame("c20_end", 9000, 0.01, broken=5)],
        specimen_info={}, wall_s=3.0, steps=20000)


def _fake_run(status: str = "complete"):
    from rocklab.results.store import RunRecord, collect_provenance, spec_sha256

    spec = {"name": "demo", "seed": 7, "specimens": {"s1": {"width_mm": 5.0}},
            "tests": [{"ucs": {"specimen": "s1"}}, {"triaxial": {"specimen": "s1"}}]}
    prov = collect_provenance([{"name": "ucs", "group": "rocklab.labtests",
                                "package": "rocklab", "version": "0.1.0"}],
                              started="2025-01-01T00:00:00+00:00",
                              finished="2025-01-01T00:01:00+00:00")
    fr = _fake_frame("x", 0, 0.0)
    specimens = {"s1": {"info": {"porosity": 0.16, "n": 60, "note": "grid"},
                        "x": fr.x, "y": fr.y, "radius": fr.radius,
                        "bond_pairs": np.column_stack([fr.bond_i, fr.bond_j])}}
    return RunRecord(spec_resolved=spec, spec_hash=spec_sha256(spec), seed=7, provenance=prov,
                     specimens=specimens, tests=[_fake_ucs(), _fake_triaxial()],
                     summary={"ucs_mpa": 80.0, "young_gpa": 30.5, "cohesion_mpa": math.nan},
                     status=status, error=None)


@pytest.fixture(scope="session")
def make_frame():
    """``make_frame(label, step, strain, nx=6, ny=10, broken=0)``: a :class:`Frame` of a grid of
    touching disks bonded to their right and up neighbours, ``broken`` bonds tensile and as many
    shear cracks."""
    return _fake_frame


@pytest.fixture(scope="session")
def make_ucs():
    """``make_ucs()``: a UCS :class:`TestResult` with curves, cracks and four frames."""
    return _fake_ucs


@pytest.fixture(scope="session")
def make_triaxial():
    """``make_triaxial()``: a triaxial :class:`TestResult` at 5, 10 and 20 MPa."""
    return _fake_triaxial


@pytest.fixture(scope="session")
def make_run():
    """``make_run(status="complete")``: a :class:`RunRecord` of one specimen, a UCS and a
    triaxial test."""
    return _fake_run


# ---- pytest-xdist: what runs together, and in which order ------------------------------------
# The README's test command runs on every CPU (``-n auto --dist loadgroup``, pyproject.toml).
# - A module-scoped fixture is set up once per worker that runs a test using it, so the tests of
#   a module that use one are sent to one worker together (xdist_group = the module): the YADE
#   comparison, the tiny interlock diagnosis, the smoke study's cluster run are computed once.
# - xdist hands out its units (a group, or one test) in collection order as workers free up, so
#   the workers collect the heavy units first: the grouped tests, then the other slow ones, then
#   the rest; the many short tests at the end even out the two workers' finishing times. A run
#   without xdist keeps pytest's order.
def _module_fixtures(item) -> bool:
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return False
    return any(defs and defs[-1].scope == "module" for defs in info.name2fixturedefs.values())


def pytest_collection_modifyitems(config, items):
    if not hasattr(config, "workerinput"):  # not an xdist worker
        return
    group_of, slow_groups = {}, set()
    for item in items:
        if item.get_closest_marker("xdist_group") is None and _module_fixtures(item):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
        mark = item.get_closest_marker("xdist_group")
        if mark is not None:
            name = mark.args[0] if mark.args else mark.kwargs.get("name", "default")
            group_of[item.nodeid] = name
            if item.get_closest_marker("slow") is not None:
                slow_groups.add(name)

    def rank(item) -> int:
        if group_of.get(item.nodeid) in slow_groups:
            return 0  # a group holding a slow test: its shared fixture is the costly part
        return 1 if item.get_closest_marker("slow") is not None else 2

    items.sort(key=rank)  # stable: pytest's order within each rank
