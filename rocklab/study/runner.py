"""Run a study: every planned run on dask.distributed (or in-process), resumably.

:func:`run_study` resolves a study file (:mod:`rocklab.study.spec`), creates its store
(:mod:`rocklab.study.store`) and executes the runs; :func:`resume_study` continues a study from
its folder alone. Runs that already have a record are never executed again; each finished run
is written at once (atomically), so a study killed at any moment loses at most the runs that
were executing.

Execution
---------
* ``workers=None`` (default): a :class:`distributed.LocalCluster` sized to the machine,
  ``n_workers = cores // threads_per_worker`` with ``threads_per_worker=1`` and
  ``processes=True`` (never more workers than pending runs).
* ``workers=N``: a LocalCluster of N worker processes (at most the number of cores).
* ``workers=0``: in this process, one run after another (debugging, tests).
* ``scheduler="tcp://host:8786"``: an existing cluster. Workers must import rocklab; the
  study folder must be on a file system the workers share only when ``options.hdf5`` is on
  (run records are written by this process).

Numba threads times workers never exceed the cores: local workers start with
``NUMBA_NUM_THREADS=1`` (Nanny environment, set before numba is imported), a worker plugin sets
the same for existing clusters, and every task checks ``numba.get_num_threads()`` and lowers it
to 1 if needed (the value seen is kept in the run record as ``numba_threads``).

Failures
--------
A run that raises, or whose worker dies, is retried ``options.retries`` times (once by
default) and then recorded with ``status: failed`` and its error; it never stops the study.
A failed run is finished: :func:`resume_study` re-runs it only with ``retry_failed=True``.
"""
from __future__ import annotations

import logging
import os
import socket
import sys
import time
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import pandas as pd

from rocklab.study.spec import PlannedRun, ResolvedStudy, load_study
from rocklab.study.store import StudyStore, mark_attempt

try:  # a worker plugin must be importable by reference on the workers
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except Exception:  # pragma: no cover - distributed is a dependency
    _WorkerPlugin = object

__all__ = ["StudyReport", "run_study", "resume_study", "study_status", "execute_run",
           "pack_specimen", "distinct_specimens", "available_cores", "cluster_size",
           "NumbaThreadsPlugin"]

log = logging.getLogger(__name__)

Execute = Callable[[dict], dict]


# ---------------------------------------------------------------------------------------------
# the task (runs on a worker)


def available_cores() -> int:
    """Cores this process may use (CPU affinity when the OS tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def cluster_size(workers: int | None = None, threads_per_worker: int = 1) -> int:
    """Number of local worker processes: ``cores // threads_per_worker``, or ``workers`` capped
    to that (so numba threads x workers never exceed the cores)."""
    cap = max(1, available_cores() // max(1, threads_per_worker))
    if workers is None:
        return cap
    if workers > cap:
        log.warning("%d workers requested but only %d cores: using %d", workers, cap, cap)
    return max(1, min(int(workers), cap))


def _limit_numba_threads(n: int | None) -> int:
    """Lower this thread's numba thread count to ``n``; return the count the task runs with."""
    import numba

    if n is not None and numba.get_num_threads() > n:
        numba.set_num_threads(n)
    return int(numba.get_num_threads())


class NumbaThreadsPlugin(_WorkerPlugin):
    """Worker plugin: NUMBA_NUM_THREADS for the worker's children and its own threads."""

    name = "rocklab-numba-threads"

    def __init__(self, n_threads: int = 1):
        self.n_threads = int(n_threads)

    def setup(self, worker=None):  # noqa: D401 - dask hook
        os.environ["NUMBA_NUM_THREADS"] = str(self.n_threads)
        try:
            _limit_numba_threads(self.n_threads)
        except Exception:  # pragma: no cover - best effort
            pass


def _hdf5_writer(path: str, spec) -> tuple[Any, str | None]:
    """A RunWriter on ``path`` if rocklab.results.store provides one, else (None, why)."""
    try:
        from rocklab.results.store import RunWriter
    except Exception as exc:  # another module, maybe not there yet
        return None, f"HDF5 not written: rocklab.results.store not importable ({exc})"
    try:
        return RunWriter(path, force=True, spec_resolved=spec.model_dump(mode="json"),
                         seed=spec.run.seed), None
    except Exception as exc:
        return None, f"HDF5 not written: {type(exc).__name__}: {exc}"


def execute_run(payload: dict) -> dict:
    """Execute one planned run (the worker task): build its run spec, run every test.

    Parameters
    ----------
    payload : dict
        ``run_id``, ``attempt``, ``spec`` (run spec data), ``numba_threads`` (cap, or None),
        ``hdf5_path`` (or None), ``attempts_dir`` (markers, or None).

    Returns
    -------
    dict
        ``properties`` (all macro-properties the tests produced), ``tests`` (per-test wall
        time, steps, warnings, checks, summary), ``warnings``, ``provenance``, ``hdf5`` and
        ``numba_threads``. Exceptions propagate (the caller records and retries them).
    """
    from rocklab.jsonio import jsonable
    from rocklab.runner import run_spec
    from rocklab.spec.models import build_run_model

    spec = build_run_model().model_validate(payload["spec"])
    warnings: list[str] = []
    writer, why = (None, None)
    h5 = payload.get("hdf5_path")
    part = f"{h5}.part" if h5 else None
    if h5:
        writer, why = _hdf5_writer(part, spec)
        if why:
            warnings.append(why)
    state = {"writer": writer}

    def on_test_done(result):
        w = state["writer"]
        if w is None:
            return
        try:
            w.add_test(result)
        except Exception as exc:  # the HDF5 file is a by-product: never fail the run for it
            warnings.append(f"HDF5 not written: {type(exc).__name__}: {exc}")
            state["writer"] = None
            try:
                w.close(ok=False, error=str(exc))
            except Exception:
                pass

    try:
        outcome = run_spec(spec, on_test_done=on_test_done)
    except BaseException as exc:
        w = state["writer"]
        if w is not None:
            try:
                w.close(ok=False, error=f"{type(exc).__name__}: {exc}")
            except Exception:
                pass
        if part and os.path.exists(part):
            os.unlink(part)
        raise
    hdf5 = None
    w = state["writer"]
    if w is not None:
        try:
            w.set_summary(outcome.properties)
            w.close(ok=True)
            os.replace(part, h5)
            hdf5 = os.path.basename(h5)
        except Exception as exc:
            warnings.append(f"HDF5 not written: {type(exc).__name__}: {exc}")
    if part and os.path.exists(part):
        os.unlink(part)
    tests = []
    for r in outcome.tests:
        # the test's whole summary: its other readings (tangent E, the gauges' nu, failure
        # pattern ...) stay available to analyses beyond the study's responses
        tests.append({"test": r.test, "wall_s": r.wall_s, "steps": r.steps,
                      "warnings": list(r.warnings), "checks": r.checks,
                      "summary": dict(r.summary)})
        warnings.extend(f"{r.test}: {w}" for w in r.warnings)
    return jsonable({"properties": dict(outcome.properties), "tests": tests,
                     "warnings": warnings, "provenance": outcome.provenance, "hdf5": hdf5,
                     "wall_s": outcome.wall_s})


def pack_specimen(spec: dict) -> str:
    """Generate (or find) one specimen in the specimen cache; returns its cache key.

    Run before the runs on a cluster, once per distinct specimen, so that workers starting
    together do not pack the same specimen side by side.
    """
    from rocklab.genesis.specimen import SpecimenSpec, get_specimen

    _limit_numba_threads(1)
    s = SpecimenSpec.model_validate(spec)
    get_specimen(s)
    return s.key()


def distinct_specimens(runs: list[PlannedRun]) -> list[dict]:
    """The distinct specimen specs of some runs (in first-use order)."""
    import json

    seen: dict[str, dict] = {}
    for run in runs:
        for sp in run.spec["specimens"].values():
            seen.setdefault(json.dumps(sp, sort_keys=True), sp)
    return list(seen.values())


def portable_traceback(text: str) -> str:
    """``text`` with this machine's paths made portable: files of the rocklab checkout relative
    to it, files of the Python installation under ``<python>``. Run records are committed
    (``validation/*/study``), and a traceback must not carry one machine's folders."""
    root = str(Path(__file__).resolve().parents[2]) + os.sep
    # the installation first: a virtual environment may live inside the checkout (.venv)
    for prefix in sorted({sys.base_prefix, sys.prefix}, key=len, reverse=True):
        text = text.replace(prefix + os.sep, "<python>" + os.sep)
    return text.replace(root, "")


def _task(execute: Execute, payload: dict) -> dict:
    """Wrap one execution: marker, numba threads, timing; an exception becomes a result."""
    t0 = time.perf_counter()
    threads = _limit_numba_threads(payload.get("numba_threads"))
    where = {"host": socket.gethostname(), "pid": os.getpid(), "numba_threads": threads}
    mark_attempt(payload.get("attempts_dir"), payload["run_id"], payload["attempt"], **where)
    try:
        result = dict(execute(payload))
    except Exception as exc:
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}",
                "traceback": portable_traceback(traceback.format_exc(limit=20)),
                "wall_s": time.perf_counter() - t0, **where}
    return {"ok": True, **result, **where, "wall_s": time.perf_counter() - t0}


# ---------------------------------------------------------------------------------------------
# the driver (runs in the process that owns the study folder)


@dataclass
class StudyReport:
    """What a call to :func:`run_study` / :func:`resume_study` did, and where the study stands."""

    root: Path
    planned: int
    ok: int
    failed: int
    pending: int
    executed: list[str] = field(default_factory=list)   # run ids recorded by this call
    table: pd.DataFrame | None = None
    n_workers: int = 0
    wall_s: float = 0.0

    @property
    def complete(self) -> bool:
        return self.pending == 0


class _Progress:
    """Rich progress bar over runs (or nothing)."""

    def __init__(self, quiet: bool, total: int, done: int, title: str, console=None):
        self.bar = None
        self.ok = self.failed = 0
        if quiet:
            return
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn, TimeRemainingColumn)

        self.bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TimeRemainingColumn(),
                            console=console or Console(stderr=True))
        self.task = self.bar.add_task(title, total=total, completed=done)
        self.title = title

    def __enter__(self):
        if self.bar is not None:
            self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False

    def record(self, run_id: str, ok: bool, error: str | None = None) -> None:
        if ok:
            self.ok += 1
        else:
            self.failed += 1
        if self.bar is None:
            return
        tail = f" [red]{self.failed} failed[/]" if self.failed else ""
        self.bar.update(self.task, advance=1,
                        description=f"{self.title} (last {run_id}){tail}")
        if not ok:
            self.bar.console.print(f"[red]run {run_id} failed:[/] {error}", highlight=False)

    def note(self, text: str) -> None:
        if self.bar is not None:
            self.bar.console.print(text, highlight=False)


class _Driver:
    def __init__(self, store: StudyStore, execute: Execute, progress: _Progress,
                 retries: int, hdf5: bool, numba_threads: int | None):
        self.store = store
        self.execute = execute
        self.progress = progress
        self.max_attempts = 1 + int(retries)
        self.hdf5 = hdf5
        self.numba_threads = numba_threads
        self.errors: dict[str, list[str]] = {}
        self.executed: list[str] = []

    def payload(self, run: PlannedRun, attempt: int) -> dict:
        return {"run_id": run.run_id, "attempt": attempt, "spec": run.spec,
                "numba_threads": self.numba_threads,
                "attempts_dir": str(self.store.attempts_dir.resolve()),
                "hdf5_path": (str(self.store.hdf5_path(run.run_id).resolve())
                              if self.hdf5 else None)}

    def handle(self, run: PlannedRun, attempt: int, res: dict) -> bool:
        """Record a result; returns True when the run must be executed again."""
        if not res.get("ok"):
            self.errors.setdefault(run.run_id, []).append(str(res.get("error")))
            if attempt < self.max_attempts:
                self.progress.note(f"[yellow]run {run.run_id} attempt {attempt} failed "
                                   f"({res.get('error')}); retrying[/]")
                return True
        props = dict(res.get("properties") or {}) if res.get("ok") else {}
        responses = {r: props.get(r) for r in self.store.responses}
        warnings = list(res.get("warnings") or [])
        if res.get("ok"):
            missing = [r for r, v in responses.items() if v is None]
            if missing:
                warnings.append(f"responses not produced (recorded as empty): "
                                f"{', '.join(missing)}")
        record = {
            "run_id": run.run_id, "design_row": run.design_row, "replicate": run.replicate,
            "seed": run.seed, "factors": run.factors, "material": run.material,
            "status": "ok" if res.get("ok") else "failed",
            "error": None if res.get("ok") else str(res.get("error")),
            "wall_s": res.get("wall_s"), "attempts": attempt,
            "attempt_errors": self.errors.get(run.run_id, []),
            "responses": responses, "properties": props, "warnings": warnings,
            "tests": res.get("tests") or [], "hdf5": res.get("hdf5"),
            "worker": {"host": res.get("host"), "pid": res.get("pid")},
            "numba_threads": res.get("numba_threads"),
            "traceback": res.get("traceback"),
            "provenance": res.get("provenance") or {},
            "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        self.store.write_run(record)
        self.store.rebuild_table()
        self.executed.append(run.run_id)
        self.progress.record(run.run_id, res.get("ok", False), record["error"])
        return False

    # -- backends ----------------------------------------------------------------------------
    def run_inprocess(self, pending: list[PlannedRun]) -> None:
        for run in pending:
            attempt = 1
            while True:
                res = _task(self.execute, self.payload(run, attempt))
                if not self.handle(run, attempt, res):
                    break
                attempt += 1

    def run_dask(self, pending: list[PlannedRun], client) -> None:
        from distributed import as_completed

        if self.execute is execute_run and len(pending) > 1:
            # pack each distinct specimen once, in parallel, before the runs need it
            specs = distinct_specimens(pending)
            self.progress.note(f"packing {len(specs)} distinct specimen(s) (cached)")
            futs = [client.submit(pack_specimen, sp, pure=False, retries=0) for sp in specs]
            for f in as_completed(futs):
                try:
                    f.result()
                except Exception as exc:  # the runs themselves will report it
                    log.warning("specimen packing failed: %s", exc)

        live: dict[str, tuple[PlannedRun, int]] = {}
        ac = as_completed()

        def submit(run: PlannedRun, attempt: int) -> None:
            key = f"rocklab-study-{run.run_id}-a{attempt}-{uuid.uuid4().hex[:8]}"
            fut = client.submit(_task, self.execute, self.payload(run, attempt), key=key,
                                pure=False, retries=0)
            live[fut.key] = (run, attempt)
            ac.add(fut)

        try:
            for run in pending:
                submit(run, 1)
            for fut in ac:
                run, attempt = live.pop(fut.key)
                try:
                    res = fut.result()
                except Exception as exc:  # the worker died, or the task could not be sent
                    res = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
                fut.release()
                if self.handle(run, attempt, res):
                    submit(run, attempt + 1)
        finally:
            if live:
                try:
                    client.cancel(list(live))
                except Exception:
                    pass


def _open_client(scheduler: str | None, workers: int | None):
    """(client, cluster or None, number of workers, numba thread cap)."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        n = len(client.scheduler_info().get("workers", {}))
        try:
            client.register_plugin(NumbaThreadsPlugin(1))
        except Exception as exc:  # old servers / no permission: the task still checks
            log.warning("could not register the numba-threads plugin: %s", exc)
        return client, None, n, 1
    n = workers
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or {})
    environ.update({"NUMBA_NUM_THREADS": 1, "OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1,
                    "OPENBLAS_NUM_THREADS": 1})
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ,
                          "distributed.scheduler.allowed-failures": 0}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.ERROR,
                               env={"NUMBA_NUM_THREADS": "1"})
    client = Client(cluster)
    try:
        client.register_plugin(NumbaThreadsPlugin(1))
    except Exception as exc:  # pragma: no cover
        log.warning("could not register the numba-threads plugin: %s", exc)
    return client, cluster, n, 1


def _drive(store: StudyStore, *, scheduler: str | None, workers: int | None, quiet: bool,
           retry_failed: bool, execute: Execute | None, console=None) -> StudyReport:
    t0 = time.perf_counter()
    with store.locked():
        store.clean_temporaries()
        spec = store.study_spec()
        pending = store.pending(retry_failed=retry_failed)
        planned = len(store.plan()["runs"])
        n_workers = 0
        title = f"study {store.plan().get('study')}"
        progress = _Progress(quiet, planned, planned - len(pending), title, console)
        driver = _Driver(store, execute or execute_run, progress, spec.options.retries,
                         spec.options.hdf5, None)
        client = cluster = None
        try:
            if pending and (scheduler or workers != 0):
                local = None if scheduler else cluster_size(workers)
                if local is not None:
                    local = min(local, len(pending))
                client, cluster, n_workers, driver.numba_threads = _open_client(scheduler, local)
            with progress:
                if pending and client is None:
                    n_workers = 0
                    driver.run_inprocess(pending)
                elif pending:
                    driver.run_dask(pending, client)
        finally:
            for obj in (client, cluster):
                if obj is not None:
                    try:
                        obj.close()
                    except Exception:
                        pass
            table = store.rebuild_table()
        st = store.status()
    return StudyReport(store.root, planned, st["ok"], st["failed"], st["pending"],
                       driver.executed, table, n_workers, time.perf_counter() - t0)


def run_study(study: str | os.PathLike | ResolvedStudy, out: str | os.PathLike, *,
              scheduler: str | None = None, workers: int | None = None, quiet: bool = True,
              execute: Execute | None = None, console=None) -> StudyReport:
    """Resolve a study, create its folder ``out`` and execute every run.

    Parameters
    ----------
    study : path or ResolvedStudy
        The study file (checked completely before anything runs) or an already resolved one.
    out : path
        A new (or empty) folder for the study store.
    scheduler : str, optional
        Address of an existing dask scheduler.
    workers : int, optional
        Local worker processes (default: one per core); 0 runs in this process.
    quiet : bool
        No progress bar.
    execute : callable, optional
        Replaces :func:`execute_run` (``payload -> result dict``); for tests and tooling. Must
        be picklable by reference when workers are processes.

    Returns
    -------
    StudyReport

    Raises
    ------
    SpecError
        Bad study file (nothing has run, no folder was created).
    StudyStoreError
        ``out`` already holds a study or is not empty.
    """
    resolved = study if isinstance(study, ResolvedStudy) else load_study(study)
    store = StudyStore.create(out, resolved)
    return _drive(store, scheduler=scheduler, workers=workers, quiet=quiet, retry_failed=False,
                  execute=execute, console=console)


def resume_study(out: str | os.PathLike, *, scheduler: str | None = None,
                 workers: int | None = None, quiet: bool = True, retry_failed: bool = False,
                 execute: Execute | None = None, console=None) -> StudyReport:
    """Continue the study in folder ``out``: execute only the runs without a record.

    ``retry_failed`` also re-executes runs recorded as failed. See :func:`run_study`.

    Raises
    ------
    StudyStoreError
        ``out`` is not a study folder, or another process is running it.
    """
    store = StudyStore.open(out)
    return _drive(store, scheduler=scheduler, workers=workers, quiet=quiet,
                  retry_failed=retry_failed, execute=execute, console=console)


def study_status(out: str | os.PathLike, rebuild: bool = True) -> dict:
    """Counts of the study in ``out`` (planned, ok, failed, pending, failed runs).

    With ``rebuild`` (default) results.csv is rebuilt from the run files first, unless another
    process is running the study (which rebuilds it itself).
    """
    store = StudyStore.open(out)
    st = store.status()
    if rebuild and not st["running"]:
        store.rebuild_table()
    return st
