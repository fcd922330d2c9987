"""The lab programme: the fidelity ladder, and a builder of the run spec that one packing seed of
a data set's lab programme is.

Calibration, the discrepancy analysis and studies all simulate "the lab programme of a data
set" many times, at a chosen specimen size (the fidelity, or the data set's own geometry) and
packing seed. None of them runs a test itself: a :class:`Programme` builds the
:class:`~rocklab.spec.models` run spec of one seed (:meth:`Programme.run_spec`), and
:func:`rocklab.runner.run_spec` runs it, as it runs ``rocklab run``. The contact model comes
from ``rocklab.contact_models`` by name and the tests from ``rocklab.labtests``, each test on
the specimen of its declared shape, so a third-party test (the point-load plugin's direct
tension, say) runs here as a built-in does, and its declared properties
(:class:`rocklab.labtests.base.LabTest` ``produces``) are calibration targets like any other.

Fidelity
--------
A :class:`Fidelity` names the specimen sizes (rectangle width x height, disk diameter, in mm);
the particle size stays the paper's (R_min 0.3 mm, R_max/R_min 1.66, Table 3), so a lower
fidelity is a smaller specimen with fewer particles, not a coarser one. ``paper`` is Dang et al.
2021's geometry (40 x 80 mm rectangles, a 40 mm disk).

Failure pattern
---------------
The UCS test reports its failure pattern (:func:`rocklab.labtests.base.failure_pattern`): crack
counts by mode and the localization index and band angle of all its cracks and of those formed
after the peak; :data:`LOCALIZED_INDEX` says when a failure counts as localized.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rocklab.labtests.base import FAILURE_KEYS, LOCALIZED_INDEX  # noqa: F401 (re-exported)

#: the UCS test's other readings of E and nu, kept in a seed's record (``ucs_measures``; the
#: reported ``young_gpa`` is the paper's secant from the origin at 50 % of the peak): the tangent
#: E between 40 and 60 % of the peak, the secant E to the peak [GPa], and nu from the measurement
#: circle, the side gauges and the tangent (:func:`rocklab.labtests.base.moduli_at_half_peak`)
UCS_MEASURES = ("tangent_young_gpa", "secant_young_gpa", "poisson_circle", "poisson_gauges",
                "tangent_poisson")

#: where a programme's run spec says it came from (in messages of a spec it could not build)
PROGRAMME_SOURCE = "<lab programme>"


@dataclass(frozen=True)
class Fidelity:
    """Specimen sizes of one rung of the ladder, or of a data set's own specimens [mm]."""

    name: str
    rect_width_mm: float
    rect_length_mm: float
    disk_diameter_mm: float


FIDELITIES = {f.name: f for f in (
    Fidelity("tiny", 8.0, 16.0, 10.0),
    Fidelity("fast", 16.0, 32.0, 20.0),
    Fidelity("standard", 24.0, 48.0, 30.0),
    Fidelity("paper", 40.0, 80.0, 40.0),
)}


def fidelity(name: str | Fidelity) -> Fidelity:
    """The fidelity called ``name`` (a ValueError names the allowed ones)."""
    if isinstance(name, Fidelity):
        return name
    if name not in FIDELITIES:
        raise ValueError(f"fidelity: must be one of {', '.join(FIDELITIES)} (got {name!r})")
    return FIDELITIES[name]


def specimens(fid: str | Fidelity, seed: int, genesis: dict[str, Any] | None = None) -> dict:
    """The rectangle and disk :class:`~rocklab.genesis.specimen.SpecimenSpec` of a fidelity;
    ``genesis`` holds SpecimenSpec fields other than the geometry and seed (e.g.
    ``installation_gap_ratio``, ``genesis``) applied to both."""
    from rocklab.genesis.specimen import SpecimenSpec

    return {name: SpecimenSpec(**fields)
            for name, fields in _specimen_fields(fidelity(fid), seed, genesis).items()}


def _specimen_fields(f: Fidelity, seed: int, genesis: dict[str, Any] | None) -> dict:
    extra = dict(genesis or {})
    return {"rect": {"shape": "rectangle", "width_mm": f.rect_width_mm,
                     "length_mm": f.rect_length_mm, "seed": int(seed), **extra},
            "disk": {"shape": "disk", "diameter_mm": f.disk_diameter_mm, "seed": int(seed),
                     **extra}}


@dataclass(frozen=True)
class Programme:
    """Which tests a seed runs (lab-test registry names; each on the rectangle or the disk, by
    the test's declared ``shape``); the confinements [MPa] of a test that takes
    ``confining_mpa``; the platen speed [m/s]; how theta and C are fitted
    (:data:`rocklab.mechanics.ENVELOPE_FITS`)."""

    tests: tuple[str, ...] = ("ucs", "brazilian", "triaxial")
    confining_mpa: tuple[float, ...] = (5.0, 10.0, 20.0)
    platen_velocity_m_s: float = 0.05
    envelope_fit: str = "with_ucs"

    @property
    def n_tests(self) -> int:
        """Lab tests per seed (a confined test counts once per confinement)."""
        return sum(len(self.confining_mpa) if _confined(t) else 1 for t in self._run_tests())

    def _run_tests(self) -> list[str]:
        # a confined test without confinements is not run (a programme of the unconfined tests)
        return [t for t in self.tests if not (_confined(t) and not self.confining_mpa)]

    def spec_data(self, model: str, params: dict[str, Any], seed: int,
                  geometry: str | Fidelity, genesis: dict[str, Any] | None = None) -> dict:
        """The run spec of one packing seed, as plain data (what a spec file would hold):
        contact model ``model`` with ``params``, specimens of ``geometry`` (a fidelity's name or
        a :class:`Fidelity`, e.g. a data set's specimen sizes) made with the ``genesis``
        options, packing and bond-draw seed ``seed``; no frames."""
        f = fidelity(geometry)
        from rocklab import plugins

        tests, used = [], set()
        for name in self._run_tests():
            specimen = "disk" if plugins.labtests.get(name).shape == "disk" else "rect"
            entry: dict[str, Any] = {"test": name, "specimen": specimen,
                                     "platen_velocity_m_s": float(self.platen_velocity_m_s),
                                     "frames": 0}
            if _confined(name):
                entry["confining_mpa"] = [float(s) for s in self.confining_mpa]
            tests.append(entry)
            used.add(specimen)
        fields = _specimen_fields(f, seed, genesis)
        return {"schema_version": 1, "name": f"programme-{f.name}-seed{int(seed)}",
                "specimens": {k: v for k, v in fields.items() if k in used},
                "material": {"model": model, **params}, "tests": tests,
                "run": {"seed": int(seed), "envelope_fit": self.envelope_fit}}

    def run_spec(self, model: str, params: dict[str, Any], seed: int,
                 geometry: str | Fidelity, genesis: dict[str, Any] | None = None):
        """The validated run spec of :meth:`spec_data` (a SpecError names the field at fault,
        in :data:`PROGRAMME_SOURCE`)."""
        return validated_spec(self.spec_data(model, params, seed, geometry, genesis))


def _confined(test: str) -> bool:
    """Whether a lab test takes confining stresses (its Params have ``confining_mpa``)."""
    from rocklab import plugins

    return "confining_mpa" in plugins.labtests.get(test).Params.model_fields


def validated_spec(data: dict):
    """A run spec from plain data, validated as a spec file is (:data:`PROGRAMME_SOURCE`)."""
    from rocklab.spec.loader import validate
    from rocklab.spec.models import build_run_model

    return validate(build_run_model(), data, PROGRAMME_SOURCE)


def run_programme(spec_data: dict, curves: bool = False,
                  store: str | None = None) -> dict[str, Any]:
    """Run one seed's programme spec (:meth:`Programme.spec_data`) with
    :func:`rocklab.runner.run_spec`, and return its :func:`seed_record`. Top level and fed plain
    data, so that process pools and dask executors can ship it (the run-spec model is built
    from the installed plugins, in the worker).

    ``store``: a folder that keeps every finished lab test (:func:`stored_test`), so that a
    killed calibration resumes without losing one: each test runs as its own one-test spec
    (the same numbers: every test builds its model from the specimen afresh), and a test found
    there is read, not run.
    """
    from rocklab.runner import RunOutcome, properties_of, run_spec

    t0 = time.perf_counter()
    spec = validated_spec(spec_data)
    if store is None:
        outcome = run_spec(spec)
    else:
        tests = [stored_test(dict(spec_data, tests=[entry]), Path(store))
                 for entry in spec_data["tests"]]
        outcome = RunOutcome(spec, tests, properties_of(tests, spec.run.envelope_fit))
    record = seed_record(outcome, curves=curves)
    record["wall_s"] = time.perf_counter() - t0
    return record


#: the curves of a lab test that a stored test keeps: the confined peaks, which give theta and C
#: (:func:`rocklab.runner.properties_of`, :func:`rocklab.runner.envelope_points`)
STORED_CURVE_PREFIX = "envelope_"


def stored_test(spec_data: dict, store: Path):
    """The :class:`~rocklab.labtests.base.TestResult` of a one-test spec: read from ``store``
    when a run of the same spec (the canonical hash of :func:`store_identity`: the spec,
    rocklab's version and the test's revision) finished before,
    else run and written there atomically.

    The store is a folder of small JSON files, ``<hash>.json``, one per finished test (about
    2 kB: the spec, and the result's summary, parameters, checks, warnings, wall time, steps
    and confined peaks; not the stress-strain curves, crack log or frames, which a calibration
    does not read), so that a calibration's store can be committed with its record and a run
    resumed on another machine (issue 28 item 5). Floats are written with ``repr``, which reads
    back to the same bits. A store of older builds' pickles (``<hash>.pkl``) is still read.
    """
    import json
    import pickle

    from rocklab.jsonio import atomic_write_text, spec_sha256
    from rocklab.runner import run_spec

    key = spec_sha256(store_identity(spec_data))
    path = store / f"{key}.json"
    if path.is_file():
        try:
            return stored_result(json.loads(path.read_text(encoding="utf-8")))
        except (OSError, ValueError, KeyError, TypeError):
            pass  # a torn or foreign file: run the test again
    pkl = store / f"{key}.pkl"
    if pkl.is_file():
        try:
            with open(pkl, "rb") as fh:
                return pickle.load(fh)
        except (OSError, EOFError, pickle.UnpicklingError):
            pass
    result = run_spec(validated_spec(spec_data)).tests[0]
    store.mkdir(parents=True, exist_ok=True)
    text = json.dumps(stored_record(result, spec_data), sort_keys=True, separators=(",", ":"))
    atomic_write_text(path, text + "\n")
    # what was written, read back: a test run now and one read on a resume are the same object
    return stored_result(json.loads(text))


def revision_of(test: str) -> int:
    """The ``revision`` of the lab test named ``test`` (1 where the plugin declares none:
    :attr:`rocklab.labtests.brazilian.BrazilianTest.revision`)."""
    from rocklab import plugins

    return int(getattr(plugins.labtests.get(test), "revision", 1))


def store_identity(spec_data: dict) -> dict[str, Any]:
    """What a stored test's key hashes (:func:`stored_test`): rocklab's version and the one-test
    spec, and the test's revision where it is not 1, so that a test whose reading of its curves
    changed runs again while the others' records stay valid (their numbers are the same)."""
    from rocklab import __version__

    identity: dict[str, Any] = {"rocklab": __version__, "spec": spec_data}
    revision = revision_of(spec_data["tests"][0]["test"])
    if revision != 1:
        identity["revision"] = revision
    return identity


def stored_record(result, spec_data: dict) -> dict[str, Any]:
    """The JSON record of one finished lab test in a store (:func:`stored_test`): rocklab's
    version, the test's revision (:func:`revision_of`), the one-test spec it ran, and the parts
    of its :class:`~rocklab.labtests.base.TestResult` a calibration reads (NaN kept as ``NaN``)."""
    from rocklab import __version__
    from rocklab.jsonio import plain

    return plain({
        "rocklab": __version__, "revision": revision_of(result.test), "spec": spec_data,
        "result": {"test": result.test, "params": result.params, "summary": result.summary,
                   "checks": result.checks, "warnings": list(result.warnings),
                   "specimen_info": result.specimen_info, "wall_s": float(result.wall_s),
                   "steps": int(result.steps),
                   "curves": {k: np.asarray(v) for k, v in result.curves.items()
                              if k.startswith(STORED_CURVE_PREFIX)}}})


def stored_result(record: dict[str, Any]):
    """The :class:`~rocklab.labtests.base.TestResult` of a :func:`stored_record`."""
    from rocklab.labtests.base import TestResult

    res = record["result"]
    return TestResult(test=res["test"], params=res["params"], summary=res["summary"],
                      curves={k: np.asarray(v, dtype=float) for k, v in res["curves"].items()},
                      checks=res["checks"], warnings=list(res["warnings"]),
                      specimen_info=res["specimen_info"], wall_s=float(res["wall_s"]),
                      steps=int(res["steps"]))


def seed_record(outcome, curves: bool = False) -> dict[str, Any]:
    """What calibration and diagnosis keep of one seed's run (a
    :class:`rocklab.runner.RunOutcome` of a programme's spec).

    Returns
    -------
    dict
        ``seed``, ``model``; ``properties``: the
        run's properties (:func:`rocklab.runner.properties_of`) and ``sigma1_at_<s3>_mpa`` per
        confinement [MPa]; ``ucs_failure``: crack counts by mode, localization index and band
        angle of the UCS test; ``ucs_measures``: the UCS test's :data:`UCS_MEASURES`;
        ``triaxial``: {sigma3: sigma1 peak} [MPa]; with ``curves`` the UCS curve
        (``ucs_curve``: axial strain, axial stress [MPa], lateral strain); ``n_tests`` (a
        confined test once per confinement); ``wall_s``; ``tests_wall_s``: each lab test's own
        wall time, ``[{"test", "n_tests", "wall_s"}]`` (a confined test's over its
        confinements).
    """
    from rocklab.runner import envelope_points

    spec = outcome.spec
    props = dict(outcome.properties)
    peaks = envelope_points(outcome.tests)
    for s3, s1 in peaks.items():
        props[f"sigma1_at_{s3:g}_mpa"] = s1
    out: dict[str, Any] = {"seed": int(spec.run.seed), "model": spec.material.model,
                           "properties": props}
    ucs = next((r for r in outcome.tests if r.test == "ucs"), None)
    if ucs is not None:
        out["ucs_failure"] = {k: float(ucs.summary[k]) for k in FAILURE_KEYS}
        # the other readings of E and nu, for studies of how the way a property is measured
        # changes the offsets to another code
        out["ucs_measures"] = {k: float(ucs.summary[k]) for k in UCS_MEASURES}
        if curves:
            out["ucs_curve"] = {k: np.asarray(ucs.curves[k]).tolist()
                                for k in ("axial_strain", "axial_stress_mpa", "lateral_strain")
                                if k in ucs.curves}
    if peaks:
        out["triaxial"] = dict(peaks)
    out["tests_wall_s"] = [{"test": r.test, "n_tests": len(r.params["confining_mpa"])
                            if "confining_mpa" in r.params else 1, "wall_s": float(r.wall_s)}
                           for r in outcome.tests]
    out["n_tests"] = sum(t["n_tests"] for t in out["tests_wall_s"])
    out["wall_s"] = float(outcome.wall_s)
    return out

