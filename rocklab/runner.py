"""Run a validated spec: every lab test in order, results to HDF5 and ``summary.json``.

The runner resolves plugins by name, builds the material once, hands each test a
:class:`rocklab.labtests.base.TestContext`, and writes each finished test to the result file at
once, so an interrupted run leaves a file marked incomplete with the tests done so far.
"""
from __future__ import annotations

import getpass
import math
import os
import time

import numpy as np
from dataclasses import dataclass, field
from typing import Any


from rocklab import plugins
from rocklab.data.dataset import PROPERTY_KEYS
from rocklab.engine.state import RunControl
from rocklab.labtests.base import TestContext, TestResult, _NoProgress

@dataclass
class RunOutcome:
    spec: Any
    tests: list[TestResult] = field(default_factory=list)
    properties: dict[str, float] = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    wall_s: float = 0.0
    #: with run.packing_seeds: sample sd of each property, and each seed's properties
    properties_sd: dict[str, float] = field(default_factory=dict)
    properties_per_seed: dict[int, dict[str, float]] = field(default_factory=dict)


def material_from_spec(spec) -> tuple[Any, Any]:
    """(ContactMaterial, PluginInfo) of the spec's contact model."""
    info = plugins.contact_models.info(spec.material.model)
    params = info.obj.Params(**spec.material.model_dump(exclude={"model"}))
    return info.obj.material(params), info


def material3d_from_spec(spec) -> Any:
    """The 3D form of the spec's contact model (:func:`rocklab.contact.law.model3d_of`) on the
    same parameters, for a spec with 3D specimens; None for a 2D spec."""
    from rocklab.contact.law import model3d_of
    from rocklab.spec.models import is_3d

    if not any(is_3d(s) for s in spec.specimens.values()):
        return None
    model3d = model3d_of(plugins.contact_models.get(spec.material.model))
    return model3d.material(model3d.Params(**spec.material.model_dump(exclude={"model"})))


def control_from_spec(spec) -> RunControl:
    r = spec.run
    return RunControl(damping=r.damping, timestep_safety=r.timestep_safety,
                      fixed_timestep_s=r.fixed_timestep_s,
                      velocity_limit_m_s=r.velocity_limit_m_s, threads=r.threads)


def provenance(spec, plugin_infos) -> dict:
    """Provenance of a run of ``spec`` with these plugins (``collect_provenance``, the one
    builder), plus the spec hash, the seed and the user."""
    from rocklab.results.store import collect_provenance
    from rocklab.spec.models import spec_hash

    seen = {}
    for info in plugin_infos:
        seen[(info.group, info.name)] = info
    return collect_provenance(seen.values(), spec_hash=spec_hash(spec), seed=spec.run.seed,
                              user=_user())


def _user() -> str:
    try:
        return getpass.getuser()
    except Exception:  # no passwd entry in some containers
        return "unknown"


def run_provenance(spec) -> dict:
    """Provenance of a run before it starts: versions, host, spec hash and every plugin used."""
    infos = [plugins.contact_models.info(spec.material.model)]
    infos += [plugins.labtests.info(entry.test) for entry in spec.tests]
    return provenance(spec, infos)


def property_sources() -> dict[str, list[tuple[str, str]]]:
    """Which installed lab tests give each macro-property: ``{property: [(test, summary key),
    ...]}`` from the tests' ``produces`` declarations (:class:`rocklab.labtests.base.LabTest`),
    the data-set format's properties (:data:`PROPERTY_KEYS`) first, then the plugins' own."""
    out: dict[str, list[tuple[str, str]]] = {}
    for name in plugins.labtests.names():
        for prop, key in getattr(plugins.labtests.get(name), "produces", {}).items():
            out.setdefault(prop, []).append((name, key))
    order = [k for k in PROPERTY_KEYS if k in out] + [k for k in out if k not in PROPERTY_KEYS]
    return {k: out[k] for k in order}


def properties_of(tests: list[TestResult], envelope_fit: str = "with_ucs") -> dict[str, float]:
    """Macro-properties of a run, each from the first test that declares it (``produces``);
    theta and C from the rock's envelope (:func:`rocklab.mechanics.rock_envelope`: the UCS
    with the confined peaks of a test with ``envelope_points``, or those peaks alone)."""
    from rocklab.mechanics import rock_envelope

    out: dict[str, float] = {}
    for prop in property_sources():
        for res in tests:
            key = getattr(plugins.labtests.get(res.test), "produces", {}).get(prop)
            if key is not None and key in res.summary:
                out[prop] = float(res.summary[key])
                break
    tri = next((r for r in tests if getattr(plugins.labtests.get(r.test), "envelope_points", False)
                and "envelope_sigma3_mpa" in r.curves), None)
    if tri is not None and len(tri.curves["envelope_sigma3_mpa"]) >= 2:
        env = rock_envelope(out.get("ucs_mpa"), tri.curves["envelope_sigma3_mpa"],
                            tri.curves["envelope_sigma1_mpa"], envelope_fit)
        out["friction_angle_deg"] = float(env["friction_angle_deg"])
        out["cohesion_mpa"] = float(env["cohesion_mpa"])
    return out


def envelope_points(tests: list[TestResult]) -> dict[float, float]:
    """The confined peaks of a run, ``{sigma_3: sigma_1 peak}`` [MPa], from the tests that
    declare ``envelope_points``."""
    out: dict[float, float] = {}
    for res in tests:
        if getattr(plugins.labtests.get(res.test), "envelope_points", False) and \
                "envelope_sigma3_mpa" in res.curves:
            for s3, s1 in zip(res.curves["envelope_sigma3_mpa"], res.curves["envelope_sigma1_mpa"]):
                out[float(s3)] = float(s1)
    return out


def default_workers(threads: int = 1) -> int:
    """Worker processes for the tests of one run: one per usable core, or with ``threads``
    engine threads per test, one per ``threads`` cores (at least one), so that threads x
    workers never exceed the cores."""
    try:
        cores = max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        cores = max(1, os.cpu_count() or 1)
    return max(1, cores // max(1, int(threads)))


def run_spec(spec, progress=None, on_test_done=None, specimen_loader=None,
             workers: int = 1) -> RunOutcome:
    """Execute every test of ``spec``; ``on_test_done(result)`` is called after each.

    ``workers > 1`` runs the tests (and the stages of a test that declares them, such as the
    confinements of a triaxial test) in that many worker processes. Every specimen is generated
    (or read from the cache) once, here, before any test starts, and handed to the workers, so
    genesis never runs twice. The results are the same numbers as with ``workers=1``; they are
    reported in spec order (``on_test_done`` is called in spec order too, as soon as a test and
    all the tests before it are done).

    With ``run.packing_seeds`` the whole programme runs once per packing seed (each specimen's
    ``seed`` and the bond-draw seed replaced by it; each test's ``params["packing_seed"]`` says
    which); ``properties`` are then the means over the seeds and ``properties_sd`` the sample
    standard deviations.
    """
    t0 = time.perf_counter()
    seeds = spec.run.packing_seeds
    if not seeds:
        outcome = _run_once(spec, progress, on_test_done, specimen_loader, workers)
    else:
        outcome = RunOutcome(spec)
        per_seed = []
        for seed in seeds:
            one = spec.model_copy(update={
                "specimens": {k: v.model_copy(update={"seed": int(seed)})
                              for k, v in spec.specimens.items()},
                "run": spec.run.model_copy(update={"seed": int(seed), "packing_seeds": None})})

            def done(result, seed=seed):
                result.params["packing_seed"] = int(seed)
                if on_test_done is not None:
                    on_test_done(result)

            run = _run_once(one, progress, done, specimen_loader, workers)
            outcome.tests += run.tests
            per_seed.append(run.properties)
        keys = [k for k in PROPERTY_KEYS if all(k in p for p in per_seed)]
        outcome.properties = {k: float(np.mean([p[k] for p in per_seed])) for k in keys}
        outcome.properties_sd = {k: float(np.std([p[k] for p in per_seed], ddof=1))
                                 if len(per_seed) > 1 else 0.0 for k in keys}
        outcome.properties_per_seed = {int(s): p for s, p in zip(seeds, per_seed)}
    outcome.provenance = run_provenance(spec)
    outcome.wall_s = time.perf_counter() - t0
    outcome.provenance["wall_s"] = outcome.wall_s
    outcome.provenance["workers"] = int(workers)
    return outcome


def _run_once(spec, progress, on_test_done, specimen_loader, workers: int) -> RunOutcome:
    """One pass of the spec's tests (one packing seed)."""
    t0 = time.perf_counter()
    material, _ = material_from_spec(spec)
    ctx = TestContext(dict(spec.specimens), material, control_from_spec(spec), spec.run.seed,
                      progress or _NoProgress(), material3d=material3d_from_spec(spec))
    if specimen_loader is not None:
        ctx.specimen_loader = specimen_loader
    outcome = RunOutcome(spec)
    outcome.provenance = run_provenance(spec)
    jobs = []
    for entry in spec.tests:
        info = plugins.labtests.info(entry.test)
        test = info.obj()
        params = test.Params(**entry.model_dump(exclude={"test"}))
        jobs.append((info, test, params))
    if workers > 1 and len(_units(jobs)) > 1:
        results = _run_parallel(ctx, jobs, workers, on_test_done)
    else:
        results = []
        for info, test, params in jobs:
            result = test.run(ctx, params)
            result.params["plugin"] = info.provenance()
            results.append(result)
            if on_test_done is not None:
                on_test_done(result)
    outcome.tests = results
    outcome.properties = properties_of(outcome.tests, spec.run.envelope_fit)
    outcome.wall_s = time.perf_counter() - t0
    outcome.provenance["wall_s"] = outcome.wall_s
    outcome.provenance["workers"] = int(workers)
    return outcome


# ---------------------------------------------------------------------------------------------
# parallel execution: one task per test, or per stage of a test with ``stages``/``run_stage``/
# ``combine`` (see rocklab.labtests.triaxial); an optional ``stage_cost(params, stage)`` orders
# the stages, longest first (_unit_order)


def _stages(test, params) -> list | None:
    stages = getattr(test, "stages", None)
    return list(stages(params)) if stages is not None else None


def _unit_order(jobs, units) -> list[int]:
    """The order in which the units (``(job index, stage or None)``) go to the pool: longest
    first, as far as it can be told. Multi-stage tests' stages first, by descending
    ``stage_cost(params, stage)`` where the test declares it (the triaxial: by confinement),
    then the whole tests in spec order. Longest first (Graham's LPT rule) keeps a long stage
    from starting last on a worker while the other idles: in spec order the main job took
    885 s on 2 workers for 1,441 s of CPU, its 5 and 20 MPa stages (1,334,500 of its 2.24 M
    steps) one after the other on one worker; longest first, 790 s for 1,560 s
    (benchmarks/results/session9/main_job_*.json). Results do not depend on the order."""
    def key(u):
        j, stage = units[u]
        if stage is None:
            return (1, 0.0, u)
        _, test, params = jobs[j]
        cost = getattr(test, "stage_cost", None)
        return (0, -float(cost(params, stage)) if cost is not None else 0.0, u)

    return sorted(range(len(units)), key=key)


def _units(jobs) -> list[tuple[int, object]]:
    """The pool's tasks: ``(job index, stage)`` per stage of a multi-stage test, ``(job index,
    None)`` per whole test."""
    units = []
    for j, (_, test, params) in enumerate(jobs):
        stages = _stages(test, params)
        units += [(j, s) for s in stages] if stages is not None else [(j, None)]
    return units


class _QueueProgress:
    """Progress of a worker's test, sent to the parent through a queue."""

    def __init__(self, queue):
        self.queue = queue

    def update(self, test: str, axial_strain: float, stress_mpa: float) -> None:
        try:
            self.queue.put_nowait((test, float(axial_strain), float(stress_mpa)))
        except Exception:  # progress is a display: never fail a test for it
            pass


def _handed_over(by_key: dict, sspec):
    """The specimen the parent generated for ``sspec``, found by its cache key. A key the
    parent did not hand over means the worker hashes other genesis code than the parent did
    (the key covers the code on disk: rocklab was edited while the run went on)."""
    key = sspec.key()
    if key not in by_key:
        raise RuntimeError(
            f"worker: no specimen with cache key {key} (the parent handed over "
            f"{', '.join(sorted(by_key)) or 'none'}): rocklab's genesis code changed on disk "
            "while the run was going; run it again")
    return by_key[key]


def _run_unit(payload: dict):
    """Worker task: one test (``stage`` None) or one stage of a test, on given specimens."""
    from rocklab.genesis.specimen import Specimen  # noqa: F401  (unpickling)

    by_key = payload["specimens"]
    ctx = TestContext(payload["specimen_specs"], payload["material"], payload["control"],
                      payload["seed"], _QueueProgress(payload["queue"])
                      if payload["queue"] is not None else _NoProgress(),
                      specimen_loader=lambda sspec: _handed_over(by_key, sspec),
                      material3d=payload["material3d"])
    test = plugins.labtests.info(payload["test"]).obj()
    params = payload["params"]
    if payload["stage"] is None:
        return test.run(ctx, params)
    return test.run_stage(ctx, params, payload["stage"])


def _run_parallel(ctx: TestContext, jobs, workers: int, on_test_done) -> list[TestResult]:
    import multiprocessing as mp
    import queue as queue_mod
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # every specimen once, in the order the serial run would first ask for it
    specimens = {}
    for _, _, params in jobs:
        name = params.specimen
        sspec = ctx.specimens[name]
        if sspec.key() not in specimens:
            specimens[sspec.key()] = ctx.specimen(name)
    units = _units(jobs)
    show = not isinstance(ctx.progress, _NoProgress)
    mpctx = mp.get_context("spawn")  # no fork: the parent may run threads (progress display)
    manager = mpctx.Manager() if show else None
    q = manager.Queue() if manager is not None else None
    n = min(int(workers), len(units))
    env_threads = os.environ.get("NUMBA_NUM_THREADS")
    # one single-threaded worker per core, or run.threads engine threads per worker
    os.environ["NUMBA_NUM_THREADS"] = str(max(1, int(ctx.control.threads)))
    started: dict[int, float] = {}
    try:
        pool = ProcessPoolExecutor(max_workers=n, mp_context=mpctx)
    finally:
        if env_threads is None:
            os.environ.pop("NUMBA_NUM_THREADS", None)
        else:
            os.environ["NUMBA_NUM_THREADS"] = env_threads
    results: list[TestResult | None] = [None] * len(jobs)
    parts: dict[int, dict] = {}
    emitted = 0
    try:
        futures = {}
        for u in _unit_order(jobs, units):
            j, stage = units[u]
            info, test, params = jobs[j]
            started.setdefault(j, time.perf_counter())
            payload = {"specimens": specimens, "specimen_specs": ctx.specimens,
                       "material": ctx.material, "material3d": ctx.material3d,
                       "control": ctx.control, "seed": ctx.seed,
                       "queue": q, "test": info.name, "params": params, "stage": stage}
            futures[pool.submit(_run_unit, payload)] = u
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
            if q is not None:
                while True:
                    try:
                        ctx.progress.update(*q.get_nowait())
                    except queue_mod.Empty:
                        break
            for fut in done:
                u = futures[fut]
                j, stage = units[u]
                res = fut.result()  # a worker's exception propagates from here
                info, test, params = jobs[j]
                if stage is None:
                    results[j] = res
                else:
                    parts.setdefault(j, {})[stage] = res
                    stages = _stages(test, params)
                    if len(parts[j]) == len(stages):
                        results[j] = test.combine(params, [parts[j][s] for s in stages],
                                                  started[j])
                if results[j] is not None:
                    results[j].params["plugin"] = info.provenance()
            while emitted < len(jobs) and results[emitted] is not None:
                if on_test_done is not None:
                    on_test_done(results[emitted])
                emitted += 1
    except BaseException:
        # a test failed or the run was interrupted: stop the other workers now rather than
        # let them finish tests whose results nobody will write
        for proc in list(getattr(pool, "_processes", {}).values()):
            if proc.is_alive():
                proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        if manager is not None:
            manager.shutdown()
    return results


def comparison_table(measured: dict[str, float], simulated: dict[str, float]) -> list[dict]:
    """Rows of the paper's Table 7: measured, simulated and error % per property."""
    rows = []
    for key in property_sources():
        m = measured.get(key)
        s = simulated.get(key)
        if m is None and s is None:
            continue
        err = (100.0 * abs(s - m) / abs(m)) if (m not in (None, 0) and s is not None
                                                 and math.isfinite(s)) else None
        rows.append({"property": key, "measured": m, "simulated": s, "error_percent": err})
    return rows
