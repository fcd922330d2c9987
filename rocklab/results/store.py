"""One HDF5 file per run: write, read, summarise.

Layout (H5MD-like; every group carries ``rocklab_type`` and
``schema_version`` attributes)::

    run.h5                      attrs: status ('incomplete'|'complete'|'failed'), error,
    │                                  spec_hash, seed, schema_version, rocklab_type="run"
    ├── h5md/                   attrs: version=[1, 1], creator_name, creator_version
    ├── provenance/             attrs: spec_sha256, seed, rocklab, numba, numpy, python, h5py,
    │   │                              host, started, finished (scalars only, for h5ls)
    │   ├── spec_yaml           str  resolved spec, exactly what ran
    │   ├── spec_json           str  the same, as JSON (read back by read_run)
    │   └── provenance_json     str  the full provenance dict, plugins list included
    ├── specimens/<name>/       attrs: the specimen info; x, y, radius [m], bond_pairs [B, 2]
    ├── summary                 attrs: run macro-properties (ucs_mpa, young_gpa, ...)
    └── tests/<k>_<test>/       attrs: test, index, wall_s, steps; specimen_info (JSON)
        ├── params              str  JSON of the resolved test parameters
        ├── warnings            str[]
        ├── curves/<key>        datasets, attr unit (see unit_of)
        ├── summary             attrs
        ├── checks              attrs
        ├── cracks/<column>     the crack log (mode 1 tensile, 2 shear), attr unit
        └── frames/<label>/     attrs label, index, step, axial_strain;
                                x, y, radius, vx, vy, omega, bond_i, bond_j, bond_state,
                                bond_normal_force_n

Crash safety: :class:`RunWriter` marks the file ``incomplete`` before writing anything else,
flushes after every test and sets ``complete`` only in ``close(ok=True)``. An exception in the
``with`` block marks it ``failed`` (with the message); an interrupt (KeyboardInterrupt,
SystemExit) leaves it ``incomplete``. A file killed mid-run therefore never looks finished.
"""
from __future__ import annotations

import datetime as _dt
import functools
import io
import json
import math
import os
import platform
import socket
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Literal

import h5py
import numpy as np

from rocklab.data.dataset import PROPERTY_KEYS
from rocklab.jsonio import atomic_write_json, jsonable, plain, spec_sha256

from rocklab.labtests.base import Frame, TestResult

__all__ = [
    "RunRecord",
    "RunWriter",
    "write_run",
    "read_run",
    "read_status",
    "unit_of",
    "collect_provenance",
    "spec_sha256",
    "summary_json",
    "write_summary_json",
    "format_summary",
    "PROPERTY_KEYS",
    "SCHEMA_VERSION",
]

SCHEMA_VERSION = 1
Status = Literal["complete", "incomplete", "failed"]
STATUSES = ("complete", "incomplete", "failed")


_FRAME_ARRAYS = ("x", "y", "radius", "vx", "vy", "omega", "bond_i", "bond_j", "bond_state",
                 "bond_normal_force_n")
_FRAME_UNITS = {"x": "m", "y": "m", "radius": "m", "vx": "m/s", "vy": "m/s", "omega": "rad/s",
                "bond_i": "1", "bond_j": "1", "bond_state": "1", "bond_normal_force_n": "N"}


# ---------------------------------------------------------------------------------------------
# the record


@dataclass
class RunRecord:
    """Everything one run produced (what one HDF5 file holds).

    Attributes
    ----------
    spec_resolved : dict
        The resolved spec, exactly what ran.
    spec_hash : str
        SHA-256 of the resolved spec (see :func:`spec_sha256`).
    seed : int
        Root seed of the run.
    provenance : dict
        Versions (rocklab, numba, numpy, python, h5py), ``plugins`` (list of
        ``{name, group, package, version}``), host, ``started``/``finished`` (ISO 8601) and any
        extra keys (see :func:`collect_provenance`).
    specimens : dict[str, dict]
        name -> ``{"info": dict, "x", "y", "radius": (N,), "bond_pairs": (B, 2)}``.
    tests : list[TestResult]
        In the order they ran.
    summary : dict
        Run macro-properties (``ucs_mpa``, ``young_gpa``, ``friction_angle_deg``, ...).
    status : {'complete', 'incomplete', 'failed'}
    error : str or None
        Why the run failed or stopped.
    """

    spec_resolved: dict = field(default_factory=dict)
    spec_hash: str = ""
    seed: int = 0
    provenance: dict = field(default_factory=dict)
    specimens: dict[str, dict] = field(default_factory=dict)
    tests: list[TestResult] = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    status: Status = "incomplete"
    error: str | None = None


# ---------------------------------------------------------------------------------------------
# helpers: units, JSON, attributes

_SUFFIX_UNITS = (  # longest first; matched against the end of the key
    ("_kn_per_m", "kN/m"), ("_kg_m3", "kg/m^3"), ("_m_s2", "m/s^2"), ("_rad_s", "rad/s"),
    ("_m_s", "m/s"), ("_mpa", "MPa"), ("_gpa", "GPa"), ("_kpa", "kPa"), ("_pa", "Pa"),
    ("_kn", "kN"), ("_nm", "N m"), ("_n", "N"), ("_kj", "kJ"), ("_j", "J"), ("_ms", "ms"),
    ("_s", "s"), ("_mm", "mm"), ("_m2", "m^2"), ("_m", "m"), ("_deg", "deg"), ("_rad", "rad"),
)
_DIMENSIONLESS = ("strain", "poisson", "ratio", "fraction", "porosity", "imbalance", "mode",
                  "count", "step", "index", "slope", "m_i")


def unit_of(key: str) -> str:
    """The unit a key names by its suffix (rocklab's "unit in the name" convention).

    ``_mpa`` -> MPa, ``_gpa`` -> GPa, ``_n`` -> N, ``_j`` -> J, ``_s`` -> s, ``_m`` -> m,
    ``_m_s`` -> m/s, ``_deg`` -> deg, ``_kn_per_m`` -> kN/m ...; strains, counts (``n_...``),
    steps, modes, indices, ratios and Poisson's ratio -> ``"1"``; anything else -> ``""``
    (unknown). Stage prefixes do not matter: ``c5_axial_stress_mpa`` -> MPa.

    >>> unit_of("c5_axial_stress_mpa"), unit_of("axial_strain"), unit_of("n_cracks_shear")
    ('MPa', '1', '1')
    """
    k = key.lower()
    for suffix, unit in _SUFFIX_UNITS:
        if k.endswith(suffix):
            return unit
    base = k.rsplit("/", 1)[-1]
    if base.startswith("n_") or any(w in base for w in _DIMENSIONLESS) \
            or base in ("particle_i", "particle_j", "bond_i", "bond_j", "bond_state"):
        return "1"
    return ""


def _json_dumps(obj: Any) -> str:
    # NaN/inf survive the internal round trip (json reads them back); summary_json cleans them.
    return json.dumps(plain(obj), default=str)


_JSON_KEYS = "_json_keys"


def _put_attrs(obj: h5py.HLObject, values: dict) -> None:
    """Store a dict as attributes: numbers, bools and strings natively, the rest as JSON."""
    json_keys = []
    for k, v in values.items():
        k = str(k)
        v = plain(v)
        native = isinstance(v, (bool, float, str)) or (isinstance(v, int)
                                                       and -2**63 <= v < 2**63)
        if native:
            obj.attrs[k] = v
        else:  # None, lists, dicts, huge ints
            json_keys.append(k)
            obj.attrs[k] = _json_dumps(v)
    if json_keys:
        obj.attrs[_JSON_KEYS] = json.dumps(json_keys)


def _get_attrs(obj: h5py.HLObject, skip: Iterable[str] = ()) -> dict:
    json_keys = set(json.loads(obj.attrs[_JSON_KEYS])) if _JSON_KEYS in obj.attrs else set()
    skip = set(skip) | {_JSON_KEYS, "rocklab_type", "schema_version"}
    out = {}
    for k, v in obj.attrs.items():
        if k in skip:
            continue
        if k in json_keys:
            out[k] = json.loads(v)
        elif isinstance(v, bytes):
            out[k] = v.decode()
        elif isinstance(v, np.generic):
            out[k] = v.item()
        elif isinstance(v, np.ndarray):
            out[k] = v.tolist()
        else:
            out[k] = v
    return out


def _mark(obj: h5py.HLObject, kind: str) -> None:
    obj.attrs["rocklab_type"] = kind
    obj.attrs["schema_version"] = SCHEMA_VERSION


def _str_dataset(g: h5py.Group, name: str, text: str) -> None:
    g.create_dataset(name, data=text, dtype=h5py.string_dtype())


def _read_str(ds: h5py.Dataset) -> str:
    v = ds[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def _array_dataset(g: h5py.Group, name: str, data, unit: str | None = None) -> h5py.Dataset:
    arr = np.asarray(data)
    if arr.dtype.kind in "OUS":  # strings
        arr = np.asarray([str(a) for a in arr.ravel()], dtype=object).reshape(arr.shape)
        ds = g.create_dataset(name, data=arr, dtype=h5py.string_dtype())
    elif arr.size >= 4096:
        ds = g.create_dataset(name, data=arr, compression="gzip", compression_opts=4,
                              shuffle=True)
    else:
        ds = g.create_dataset(name, data=arr)
    if unit is not None:
        ds.attrs["unit"] = unit
    return ds


def _read_array(ds: h5py.Dataset) -> np.ndarray:
    if h5py.check_string_dtype(ds.dtype) is not None:
        return np.asarray(ds.asstr()[()], dtype=object)
    return ds[()]


def _safe_name(name: str) -> str:
    name = str(name).replace("/", "_").strip() or "_"
    return "_" + name if name == "." or name == ".." else name


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


@functools.lru_cache(maxsize=1)
def source_commit() -> dict:
    """The git commit of the rocklab checkout this process runs from: full and short sha, and
    whether ``rocklab/`` had local modifications (then a result is not reproducible from the
    commit alone). Outside a git checkout (an installed package) the commit is None. Asked once
    per process (a study's thousand runs do not each call git)."""
    import subprocess

    package = Path(__file__).resolve().parents[1]
    repo = package.parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True,
                             text=True, timeout=10).stdout.strip()
        if not sha:
            raise OSError("not a git checkout")
        dirty = subprocess.run(["git", "status", "--porcelain", "--", str(package)], cwd=repo,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return {"commit": sha, "short": sha[:7], "dirty": bool(dirty)}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "short": f"unknown (installed rocklab {_version('rocklab')}, "
                                         f"not a git checkout)", "dirty": None}


@functools.lru_cache(maxsize=1)
def numpy_simd() -> str:
    """numpy's highest x86-64 SIMD level in use (``X86_V4``, ``X86_V3``, ``X86_V2``), or the
    machine's name elsewhere. Asked once per process, as the commit is (fixed when numpy
    loads)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:
        return platform.machine()
    for level in ("X86_V4", "X86_V3", "X86_V2"):
        if features.get(level):
            return level
    return platform.machine()


@functools.lru_cache(maxsize=1)
def blas_coretype() -> str:
    """The kernel set numpy's OpenBLAS runs (threadpoolctl's ``architecture``), or ``""``."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return ""
    for lib in threadpool_info():
        if lib.get("internal_api") == "openblas":
            return str(lib.get("architecture") or "")
    return ""


def collect_provenance(plugins: Iterable[Any] = (), *, started: str | None = None,
                       finished: str | None = None, **extra: Any) -> dict:
    """The provenance dict of a run.

    Parameters
    ----------
    plugins : iterable
        The plugins the run used: :class:`rocklab.plugins.PluginInfo` objects (their
        ``provenance()`` is taken) or dicts ``{name, group, package, version}``.
    started, finished : str, optional
        ISO 8601 times; ``started`` defaults to now, ``finished`` to None (set by
        :meth:`RunWriter.close`).
    **extra
        Anything else to record (git commit, kernel hash, seed entropy, ...).
    """
    import rocklab

    plugs = []
    for p in plugins:
        d = p.provenance() if hasattr(p, "provenance") else dict(p)
        plugs.append({k: str(d.get(k, "")) for k in ("name", "group", "package", "version")})
    out = {
        "rocklab": getattr(rocklab, "__version__", _version("rocklab")),
        # the commit (and whether rocklab/ differed from it) that the numbers came from
        "rocklab_commit": source_commit()["commit"],
        "rocklab_dirty": source_commit()["dirty"],
        "numba": _version("numba"),
        "numpy": np.__version__,
        "h5py": h5py.__version__,
        "python": platform.python_version(),
        "python_implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "cpu": platform.processor() or platform.machine(),
        # the float kernels numpy and OpenBLAS ran round the fits (rocklab._pin_float_kernels)
        "numpy_simd": numpy_simd(),
        "blas_coretype": blas_coretype(),
        "host": socket.gethostname(),
        "plugins": plugs,
        "started": started or _now(),
        "finished": finished,
    }
    out.update(plain(extra))
    return out


# ---------------------------------------------------------------------------------------------
# writing


class RunWriter:
    """Write a run file incrementally, crash-safely.

    >>> with RunWriter("run.h5", spec_resolved=spec, spec_hash=h, seed=1,
    ...                provenance=collect_provenance(plugins)) as w:   # doctest: +SKIP
    ...     w.add_specimen("s1", info, x, y, radius, bond_pairs)
    ...     for test in tests:
    ...         w.add_test(run_one(test))       # on disk (flushed) as soon as it returns
    ...     w.set_summary(props)
    ... # clean exit -> close(ok=True) -> status "complete"

    The file is marked ``status="incomplete"`` before anything else is written. Only
    ``close(ok=True)`` (also called by a clean exit from the ``with`` block) marks it
    ``complete``; an exception marks it ``failed`` with the message, an interrupt
    (KeyboardInterrupt, SystemExit) leaves it ``incomplete``.

    Parameters
    ----------
    path : path-like
        The HDF5 file to create.
    force : bool
        Replace an existing file. Without it an existing ``path`` raises FileExistsError.
    spec_resolved, spec_hash, seed, provenance
        Written at once into ``/provenance`` (``spec_hash`` defaults to
        :func:`spec_sha256` of the spec, ``provenance`` to :func:`collect_provenance`).
    """

    def __init__(self, path: str | os.PathLike, *, force: bool = False,
                 spec_resolved: dict | None = None, spec_hash: str | None = None, seed: int = 0,
                 provenance: dict | None = None):
        self.path = Path(path)
        if self.path.exists() and not force:
            raise FileExistsError(
                f"{self.path} already exists; refusing to overwrite it (use force=True / "
                f"--overwrite to replace it)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.spec_resolved = dict(spec_resolved or {})
        self.spec_hash = spec_hash if spec_hash is not None else spec_sha256(self.spec_resolved)
        self.seed = int(seed)
        self.provenance = dict(provenance) if provenance is not None else collect_provenance()
        self.provenance.setdefault("started", _now())
        self._n_tests = 0
        self._status: str | None = None
        # "w" truncates; it is only reached with force=True or for a new file
        self._f: h5py.File | None = h5py.File(self.path, "w", track_order=True)
        try:
            self._init_file()
        except BaseException as exc:
            self._finish("failed", f"{type(exc).__name__}: {exc}")
            raise

    def _init_file(self) -> None:
        f = self._file()
        f.attrs["status"] = "incomplete"  # first thing on disk
        f.attrs["error"] = ""
        f.flush()
        _mark(f, "run")
        f.attrs["spec_hash"] = self.spec_hash
        f.attrs["seed"] = self.seed
        h5md = f.create_group("h5md")
        h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
        h5md.attrs["creator_name"] = "rocklab"
        h5md.attrs["creator_version"] = str(self.provenance.get("rocklab", ""))
        self._write_provenance()
        _mark(f.create_group("specimens", track_order=True), "specimens")
        _mark(f.create_group("tests", track_order=True), "tests")
        _mark(f.create_group("summary", track_order=True), "summary")
        f.flush()

    # -- context manager ---------------------------------------------------------------------
    def __enter__(self) -> "RunWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if self._f is None:
            return False
        if exc_type is None:
            self.close(ok=True)
        elif issubclass(exc_type, Exception):
            self._finish("failed", f"{exc_type.__name__}: {exc}")
        else:  # KeyboardInterrupt, SystemExit, GeneratorExit: stopped, not failed
            self._finish("incomplete", f"interrupted: {exc_type.__name__}")
        return False

    def __del__(self):  # a writer dropped without close() must not leave the file open
        try:
            if self._f is not None:
                self._finish("incomplete", "writer was not closed")
        except Exception:
            pass

    @property
    def closed(self) -> bool:
        return self._f is None

    def _file(self) -> h5py.File:
        if self._f is None:
            raise ValueError(f"{self.path}: the run file is already closed")
        return self._f

    # -- sections ----------------------------------------------------------------------------
    def _write_provenance(self) -> None:
        from rocklab.spec.loader import dump_yaml

        f = self._file()
        if "provenance" in f:
            del f["provenance"]
        g = f.create_group("provenance", track_order=True)
        _mark(g, "provenance")
        g.attrs["spec_sha256"] = self.spec_hash
        g.attrs["seed"] = self.seed
        for k, v in self.provenance.items():
            v = plain(v)
            if isinstance(v, (str, int, float, bool)):
                g.attrs[k] = v
        try:
            spec_yaml = dump_yaml(self.spec_resolved)
        except Exception:  # the YAML is for humans; JSON is the record
            spec_yaml = ""
        _str_dataset(g, "spec_yaml", spec_yaml)
        _str_dataset(g, "spec_json", _json_dumps(self.spec_resolved))
        _str_dataset(g, "provenance_json", _json_dumps(self.provenance))
        versions = {k: self.provenance.get(k) for k in ("python", "numpy", "numba", "h5py",
                                                        "rocklab")}
        versions["plugins"] = [f"{p.get('package')}=={p.get('version')}"
                               for p in self.provenance.get("plugins", [])]
        _str_dataset(g, "versions_json", _json_dumps(versions))

    def add_specimen(self, name: str, info: dict, x, y, radius, bond_pairs, z=None) -> None:
        """Store a specimen's geometry (SI) and its genesis info; ``z`` for a 3D specimen's
        spheres."""
        g = self._file()["specimens"].create_group(_safe_name(name), track_order=True)
        _mark(g, "specimen")
        g.attrs["name"] = str(name)
        _put_attrs(g.create_group("info", track_order=True), dict(info or {}))
        _array_dataset(g, "x", np.asarray(x, dtype=np.float64), "m")
        _array_dataset(g, "y", np.asarray(y, dtype=np.float64), "m")
        if z is not None:
            _array_dataset(g, "z", np.asarray(z, dtype=np.float64), "m")
        _array_dataset(g, "radius", np.asarray(radius, dtype=np.float64), "m")
        bp = np.asarray(bond_pairs, dtype=np.int64).reshape(-1, 2)
        _array_dataset(g, "bond_pairs", bp, "1")
        self._file().flush()

    def add_test(self, result: TestResult) -> str:
        """Write one finished test and flush; returns its group name ``<k>_<test>``."""
        f = self._file()
        k = self._n_tests
        name = f"{k}_{_safe_name(result.test)}"
        g = f["tests"].create_group(name, track_order=True)
        _mark(g, "test")
        g.attrs["test"] = result.test
        g.attrs["index"] = k
        g.attrs["wall_s"] = float(result.wall_s)
        g.attrs["steps"] = int(result.steps)
        g.attrs["specimen_info"] = _json_dumps(result.specimen_info)
        _str_dataset(g, "params", _json_dumps(result.params))
        g.create_dataset("warnings", data=np.asarray([str(w) for w in result.warnings],
                                                     dtype=object),
                         dtype=h5py.string_dtype())
        curves = g.create_group("curves", track_order=True)
        for key, values in result.curves.items():
            _array_dataset(curves, _safe_name(key), values, unit_of(key)).attrs["key"] = key
        _put_attrs(g.create_group("summary", track_order=True), result.summary)
        _put_attrs(g.create_group("checks", track_order=True), result.checks)
        cracks = g.create_group("cracks", track_order=True)
        for col, values in result.cracks.items():
            _array_dataset(cracks, _safe_name(col), values, unit_of(col)).attrs["key"] = col
        frames = g.create_group("frames", track_order=True)
        for j, fr in enumerate(result.frames):
            label = _safe_name(fr.label)
            if label in frames:
                label = f"{label}_{j}"
            fg = frames.create_group(label, track_order=True)
            _mark(fg, "frame")
            fg.attrs["label"] = str(fr.label)
            fg.attrs["index"] = j
            fg.attrs["step"] = int(fr.step)
            fg.attrs["axial_strain"] = float(fr.axial_strain)
            for a in _FRAME_ARRAYS:
                _array_dataset(fg, a, getattr(fr, a), _FRAME_UNITS[a])
        self._n_tests += 1
        f.flush()
        return name

    def set_summary(self, summary: dict) -> None:
        """(Re)write the run macro-properties."""
        f = self._file()
        del f["summary"]
        g = f.create_group("summary", track_order=True)
        _mark(g, "summary")
        _put_attrs(g, dict(summary))
        f.flush()

    # -- finishing ---------------------------------------------------------------------------
    def _finish(self, status: str, error: str | None) -> None:
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
        f = self._file()
        try:
            if self.provenance.get("finished") is None:
                self.provenance["finished"] = _now()
            try:
                self._write_provenance()
            except Exception:
                if status == "complete":
                    raise
                # failing already: keep the status marking below, whatever the provenance did
            f.attrs["error"] = error or ""
            f.attrs["status"] = status  # last write
            f.flush()
        finally:
            self._status = status
            self._f = None
            f.close()

    def close(self, ok: bool = True, error: str | None = None, *,
              status: Status | None = None) -> None:
        """Finish the file: ``complete`` if ``ok`` else ``failed`` (with ``error``).

        ``status`` overrides the choice (``write_run`` uses it to store a record as it is).
        Closing twice is a no-op.
        """
        if self._f is None:
            return
        if status is None:
            status = "complete" if ok else "failed"
        self._finish(status, error)


def write_run(path: str | os.PathLike, run: RunRecord, *, force: bool = False) -> Path:
    """Write a whole :class:`RunRecord` (keeping its status and error); returns the path."""
    w = RunWriter(path, force=force, spec_resolved=run.spec_resolved, spec_hash=run.spec_hash,
                  seed=run.seed, provenance=run.provenance)
    try:
        for name, sp in run.specimens.items():
            w.add_specimen(name, sp.get("info", {}), sp["x"], sp["y"], sp["radius"],
                           sp.get("bond_pairs", np.zeros((0, 2), dtype=np.int64)))
        for t in run.tests:
            w.add_test(t)
        w.set_summary(run.summary)
    except BaseException as exc:
        w._finish("failed" if isinstance(exc, Exception) else "incomplete",
                  f"{type(exc).__name__}: {exc}")
        raise
    w.close(status=run.status, error=run.error)
    return Path(path)


# ---------------------------------------------------------------------------------------------
# reading


def read_status(path: str | os.PathLike) -> tuple[str, str | None]:
    """``(status, error)`` of a run file without reading the rest."""
    with h5py.File(path, "r") as f:
        return str(f.attrs.get("status", "incomplete")), (str(f.attrs.get("error", "")) or None)


def _read_test(g: h5py.Group) -> TestResult:
    curves = {ds.attrs.get("key", n): _read_array(ds) for n, ds in g["curves"].items()}
    cracks = {ds.attrs.get("key", n): _read_array(ds) for n, ds in g["cracks"].items()}
    frames = []
    for fg in sorted(g["frames"].values(), key=lambda h: int(h.attrs["index"])):
        arrays = {a: fg[a][()] for a in _FRAME_ARRAYS}
        frames.append(Frame(label=str(fg.attrs["label"]), step=int(fg.attrs["step"]),
                            axial_strain=float(fg.attrs["axial_strain"]), **arrays))
    return TestResult(
        test=str(g.attrs["test"]),
        params=json.loads(_read_str(g["params"])),
        curves=curves,
        summary=_get_attrs(g["summary"]),
        cracks=cracks,
        checks=_get_attrs(g["checks"]),
        warnings=[str(w) for w in g["warnings"].asstr()[()]],
        frames=frames,
        specimen_info=json.loads(g.attrs["specimen_info"]),
        wall_s=float(g.attrs["wall_s"]),
        steps=int(g.attrs["steps"]),
    )


def read_run(path: str | os.PathLike) -> RunRecord:
    """Read a run file written by :class:`RunWriter` / :func:`write_run` (any status)."""
    with h5py.File(path, "r") as f:
        prov = f["provenance"]
        specimens = {}
        for name, g in f["specimens"].items():
            specimens[str(g.attrs.get("name", name))] = {
                "info": _get_attrs(g["info"]),
                "x": g["x"][()], "y": g["y"][()], "radius": g["radius"][()],
                "bond_pairs": g["bond_pairs"][()],
            }
        tgroups = sorted(f["tests"].values(), key=lambda h: int(h.attrs["index"]))
        error = str(f.attrs.get("error", "")) or None
        return RunRecord(
            spec_resolved=json.loads(_read_str(prov["spec_json"])),
            spec_hash=str(f.attrs["spec_hash"]),
            seed=int(f.attrs["seed"]),
            provenance=json.loads(_read_str(prov["provenance_json"])),
            specimens=specimens,
            tests=[_read_test(g) for g in tgroups],
            summary=_get_attrs(f["summary"]),
            status=str(f.attrs.get("status", "incomplete")),
            error=error,
        )


def _as_run(run: "RunRecord | str | os.PathLike") -> RunRecord:
    return run if isinstance(run, RunRecord) else read_run(run)


# ---------------------------------------------------------------------------------------------
# summaries


def _properties(run: RunRecord) -> dict:
    """Macro-properties: from the run summary, missing ones from the first test that has them."""
    props = {}
    for key in PROPERTY_KEYS:
        if key in run.summary:
            props[key] = run.summary[key]
            continue
        for t in run.tests:
            if key in t.summary:
                props[key] = t.summary[key]
                break
    return props


def summary_json(run: RunRecord | str | os.PathLike, comparison: list[dict] | None = None) -> dict:
    """The ``summary.json`` content of a run (NaN and inf become null).

    The properties under the data-set keys (``ucs_mpa``, ``tensile_strength_mpa``,
    ``young_gpa``, ``poisson``, ``friction_angle_deg``, ``cohesion_mpa``, those present) at the
    top level and again under ``"properties"`` (means over the packing seeds of a replicated
    run, whose sample sds are ``"properties_sd"``, else null; ``"packing_seeds"``: the seeds
    of such a run, else null); ``"tests": [{"test", "params", "summary",
    "checks", "warnings", "wall_s", "steps"}]``; ``"comparison"`` (measured vs simulated rows,
    or null); ``"status"``, ``"error"``, ``"spec_hash"``, ``"seed"``, ``"provenance"``. A
    property missing from the run summary is taken from the first test reporting it.
    """
    run = _as_run(run)
    props = _properties(run)
    sd = {k: run.summary[f"{k}_sd"] for k in PROPERTY_KEYS if f"{k}_sd" in run.summary}
    out = {
        **props,
        "properties": props,
        "properties_sd": sd or None,
        "packing_seeds": (run.spec_resolved.get("run") or {}).get("packing_seeds"),
        "tests": [{"test": t.test, "params": t.params, "summary": t.summary,
                   "checks": t.checks, "warnings": list(t.warnings), "wall_s": t.wall_s,
                   "steps": t.steps} for t in run.tests],
        "comparison": comparison,
        "status": run.status,
        "error": run.error,
        "spec_hash": run.spec_hash,
        "seed": run.seed,
        "provenance": run.provenance,
    }
    return jsonable(out)


def write_summary_json(run: RunRecord | str | os.PathLike, path: str | os.PathLike,
                       comparison: list[dict] | None = None) -> Path:
    """Write :func:`summary_json` to ``path`` (a directory gets ``summary.json``): strict JSON,
    atomically. This is the only writer of ``summary.json``: ``rocklab run`` calls it on the
    result file it has just closed, so the summary says exactly what the HDF5 file holds."""
    path = Path(path)
    if path.is_dir():
        path = path / "summary.json"
    return atomic_write_json(path, summary_json(run, comparison))


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return "-"
        if v != 0 and float(v).is_integer() and abs(v) < 1e9:
            return str(int(v))
        return f"{v:.4g}"
    if v is None:
        return "-"
    return str(v)


def format_summary(run: RunRecord | str | os.PathLike, width: int = 100) -> str:
    """A plain-text report of a run (rich tables rendered to a string) for ``rocklab show``."""
    from rich.console import Console
    from rich.table import Table

    run = _as_run(run)
    buf = io.StringIO()
    console = Console(file=buf, width=width, force_terminal=False, color_system=None,
                      highlight=False, emoji=False, markup=False)
    prov = run.provenance
    head = (f"status: {run.status}" + (f" ({run.error})" if run.error else "")
            + f"   seed: {run.seed}   spec: {run.spec_hash[:12]}"
            + f"   rocklab {prov.get('rocklab', '?')}")
    console.print(head)
    if prov.get("started") or prov.get("finished"):
        console.print(f"host: {prov.get('host', '?')}   started: {prov.get('started')}"
                      f"   finished: {prov.get('finished')}")

    from rocklab.labels import label, unit

    props = _properties(run)
    if props:
        console.print()
        console.print("Properties")
        t = Table()
        t.add_column("property")
        t.add_column("value", justify="right")
        t.add_column("key (summary.json)")
        for k, v in props.items():
            t.add_row(label(k), _fmt(v), k)
        console.print(t)

    for k, res in enumerate(run.tests):
        spec = res.params.get("specimen", "") if isinstance(res.params, dict) else ""
        title = f"[{k}] {res.test}" + (f" on {spec}" if spec else "") \
            + f"   ({res.steps} steps, {res.wall_s:.1f} s)"
        console.print()
        console.print(title)
        t = Table()
        t.add_column("quantity")
        t.add_column("value", justify="right")
        t.add_column("unit")
        for key, v in res.summary.items():
            t.add_row(key, _fmt(v), unit(key))
        if res.checks:
            t.add_section()
            for key, v in res.checks.items():
                t.add_row(f"check: {key}", _fmt(v), unit(key))
        console.print(t)
        for w in res.warnings:
            console.print(f"  warning: {w}")
    if not run.tests:
        console.print("(no tests recorded)")
    return buf.getvalue()
