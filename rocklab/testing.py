"""Conformance kit for rocklab plugins (after scikit-learn's ``check_estimator``).

Every plugin, built-in or third-party, must pass the same checks before a spec may name it::

    from rocklab.testing import check_lab_test, check_contact_model, check_analysis

    check_lab_test(MyTest)                 # static checks, then a small smoke run (~1 s)
    check_contact_model(MY_MODEL)          # params, material, a two-particle model
    check_analysis(MyAnalysis)             # params, a run on a synthetic orthogonal table

A failed check raises :class:`ConformanceError` (an ``AssertionError``, so pytest reports it as
a failure) whose message names the plugin and the check, e.g.
``lab test 'ucs': check 'outputs_in_summary': declared output 'ucs_mpa' missing from summary``.
A passing call returns a :class:`ConformanceReport` listing the checks done (and, for a lab test,
the smoke run's :class:`~rocklab.labtests.base.TestResult`).

For a test suite covering every installed plugin::

    import pytest
    from rocklab.testing import check_plugin, parametrize_plugins

    @pytest.mark.parametrize("kind, name, obj", list(parametrize_plugins()))
    def test_conforms(kind, name, obj):
        check_plugin(kind, obj, registered_as=name)

What is checked
---------------
Lab tests (:func:`check_lab_test`): ``name`` is lowercase snake case, optionally with dotted
prefixes (``acme.point_load``); ``Params`` is a pydantic model with ``extra="forbid"`` and
``frozen=True``, has a ``specimen`` field, rejects an unknown key and assignment, round-trips
through dict and JSON and can be tagged into a run spec (a field without a ``description`` only
gives a :class:`ConformanceWarning`); ``outputs`` is a
non-empty tuple of distinct strings; ``shape`` is ``rectangle`` or ``disk``; ``revision``, where
given (the revision of what the test reads from its curves), an int >= 1. The smoke run
(``smoke=True``) runs the test through a :class:`~rocklab.labtests.base.TestContext` on a tiny
specimen (rectangle 8 x 16 mm or disk 10 mm, R_min 0.3 mm) of the paper's calibrated parallel-bond
material with fast loading (``platen_velocity_m_s=0.2``, ``chunk_steps=100``, ``frames=2``, where
the test has those fields), then checks the returned type, that every declared output is in the
summary and finite, that the curves are 1-D arrays of equal length per stage (stages are the
prefixes of the ``<stage>axial_stress_mpa`` keys), that every stage went past its peak and
stopped before ``max_axial_strain`` (the post-peak stop rule fired), that ``result.params``
round-trips through ``Params``, and that a second run gives an identical summary and identical
curves. Specimens go to a private temporary cache (never ``~/.cache/rocklab``).

Contact models (:func:`check_contact_model`): ``name``; ``Params`` as above (no ``model``
field, the spec's discriminator); ``bonded`` a bool; the Python-side hooks of
:mod:`rocklab.contact.law` exist; ``material(params)`` returns a
:class:`~rocklab.contact.law.ContactMaterial` whose law module imports and defines
``interact``, ``persistent``, ``release`` and ``stiffness`` in the seam's form
(:data:`LAW_SIGNATURES`: ``interact(cf, cs, c, pair, prm, log)``; a law of another form is
named with the form expected), whose field names are distinct, whose law parameters are floats, with a positive wall modulus and floor
stiffness, that passes the plugin's validation and whose ``bonded`` agrees with the plugin's; on a two-particle
:class:`~rocklab.engine.model.Model` built from it the force is zero at zero overlap, the pair
forces obey Newton's third law (equal and opposite, and the moments conserve angular momentum),
compression repels, and a bonded model's bond pulls back in tension. A law module that declares
``DIMENSION = 3`` (:mod:`rocklab.contact.law3d`) is checked in its own form
(:data:`LAW_SIGNATURES_3D`) on two spheres of a :class:`~rocklab.engine.model3d.Model3D`, with
the same physical checks in 3D (forces and torques as vectors).

Analyses (:func:`check_analysis`): ``name``; ``Params`` as above; ``run(table, params)`` on a
small synthetic 3^3 full-factorial (orthogonal) table returns a JSON-serialisable dict with a
non-empty ``"responses"`` mapping keyed by table columns, leaves the table unchanged and is
deterministic.

Hooks for plugin authors: ``params=`` supplies parameters the kit cannot guess (required fields,
or smaller settings for the smoke run); a plugin may instead carry them as a class attribute
``conformance_params`` (a dict). ``specimen=`` and ``material=`` replace the smoke specimen and
material.
"""
from __future__ import annotations

import atexit
import functools
import inspect
import json
import math
import re
import shutil
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np

__all__ = [
    "ConformanceError",
    "ConformanceReport",
    "ConformanceWarning",
    "check_lab_test",
    "check_contact_model",
    "check_analysis",
    "check_plugin",
    "parametrize_plugins",
    "all_checks",
    "smoke_specimen",
    "smoke_material",
    "smoke_context",
    "SMOKE_SPECIMENS",
    "SMOKE_MATERIAL",
    "SMOKE_FAST_PARAMS",
    "NAME_PATTERN",
]

#: plugin names: lowercase snake case, optionally under dotted third-party prefixes
NAME_PATTERN = re.compile(r"^[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*)*$")

#: the tiny specimens of the smoke run (SpecimenSpec keyword arguments, sizes in mm)
SMOKE_SPECIMENS: dict[str, dict[str, Any]] = {
    "rectangle": {"shape": "rectangle", "length_mm": 16.0, "width_mm": 8.0, "r_min_mm": 0.3,
                  "r_ratio": 1.66, "seed": 1},
    "disk": {"shape": "disk", "diameter_mm": 10.0, "r_min_mm": 0.3, "r_ratio": 1.66, "seed": 1},
}

#: the smoke material: Dang et al. 2021, Table 6 step 6 (the calibrated Barun dolomite), a
#: strong bonded material that fails within a few thousand steps on the smoke specimens
SMOKE_MATERIAL: dict[str, float] = {
    "emod_gpa": 17.5, "kratio": 2.1, "pb_emod_gpa": 10.5, "pb_kratio": 2.1,
    "pb_tensile_mpa": 85.0, "strength_ratio": 0.8, "friction": 0.5,
    "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3,
}

#: fast loading for the smoke run (applied only to the fields a test's ``Params`` has)
SMOKE_FAST_PARAMS: dict[str, Any] = {"platen_velocity_m_s": 0.2, "chunk_steps": 100, "frames": 2}

SMOKE_SPECIMEN_NAME = "conformance"
_SHAPES = ("rectangle", "disk")
_STRESS_SUFFIX = "axial_stress_mpa"
_STRAIN_SUFFIX = "axial_strain"

Kind = Literal["labtests", "contact_models", "analyses"]
_KIND_LABEL = {"labtests": "lab test", "contact_models": "contact model", "analyses": "analysis"}


# ---------------------------------------------------------------------------------------------
# errors and reports
# ---------------------------------------------------------------------------------------------
class ConformanceError(AssertionError):
    """A plugin failed a conformance check.

    Attributes
    ----------
    kind : str
        ``"lab test"``, ``"contact model"`` or ``"analysis"``.
    plugin : str
        The plugin's name (or its class name when it has none).
    check : str
        The failed check, e.g. ``"params_forbid_extra"``.
    """

    def __init__(self, kind: str, plugin: str, check: str, message: str):
        self.kind = kind
        self.plugin = plugin
        self.check = check
        self.detail = message
        super().__init__(f"{kind} {plugin!r}: check {check!r} failed: {message}")


class ConformanceWarning(UserWarning):
    """A recommendation a plugin does not follow (it still conforms)."""


@dataclass
class ConformanceReport:
    """What a passing check function did."""

    kind: str
    plugin: str
    checks: list[str] = field(default_factory=list)
    result: Any = None  # the smoke run's TestResult (lab tests)
    wall_s: float = 0.0


class _Checker:
    """Collects passed checks and raises a named :class:`ConformanceError` on failure."""

    def __init__(self, kind: str, obj: Any):
        self.kind = kind
        name = getattr(obj, "name", None)
        if not isinstance(name, str) or not name:
            name = getattr(obj, "__name__", None) or type(obj).__name__
        self.plugin = name
        self.report = ConformanceReport(kind, name)
        self._t0 = time.perf_counter()

    def fail(self, check: str, message: str, cause: BaseException | None = None):
        err = ConformanceError(self.kind, self.plugin, check, message)
        if cause is not None:
            raise err from cause
        raise err

    def require(self, check: str, condition: bool, message: str) -> None:
        if not condition:
            self.fail(check, message)
        self.passed(check)

    def passed(self, check: str) -> None:
        if check not in self.report.checks:
            self.report.checks.append(check)

    def done(self) -> ConformanceReport:
        self.report.wall_s = time.perf_counter() - self._t0
        return self.report


# ---------------------------------------------------------------------------------------------
# shared static checks
# ---------------------------------------------------------------------------------------------
def _check_name(ck: _Checker, obj: Any, registered_as: str | None) -> None:
    name = getattr(obj, "name", None)
    ck.require("name", isinstance(name, str) and bool(NAME_PATTERN.fullmatch(name)),
               f"`name` must be a lowercase snake_case string, optionally with dotted prefixes "
               f"(pattern {NAME_PATTERN.pattern}); got {name!r}")
    if registered_as is not None:
        ck.require("name_matches_entry_point", name == registered_as,
                   f"registered under the entry-point name {registered_as!r} but `name` is "
                   f"{name!r}; results would be labelled with a name specs cannot use")


def _check_params_class(ck: _Checker, Params: Any, reserved: str | None) -> None:
    from pydantic import BaseModel

    ck.require("params_is_pydantic", isinstance(Params, type) and issubclass(Params, BaseModel),
               f"`Params` must be a pydantic BaseModel subclass; got {Params!r}")
    cfg = Params.model_config
    ck.require("params_forbid_extra", cfg.get("extra") == "forbid",
               f"`Params.model_config` must set extra='forbid' (got extra={cfg.get('extra')!r}): "
               f"a misspelt key in a spec would otherwise be silently ignored")
    ck.require("params_frozen", cfg.get("frozen") is True,
               f"`Params.model_config` must set frozen=True (got frozen={cfg.get('frozen')!r}): "
               f"validated parameters must not change after the spec is loaded")
    if reserved is not None:
        ck.require("params_no_discriminator_field", reserved not in Params.model_fields,
                   f"`Params` must not define a field {reserved!r}: it is the run spec's "
                   f"discriminator")
    undocumented = [n for n, f in Params.model_fields.items() if not f.description]
    if undocumented:  # recommended (the JSON schema and editors show it), not required
        warnings.warn(f"{ck.kind} {ck.plugin!r}: Params fields without a description (give "
                      f"each one, with its unit): {', '.join(undocumented)}",
                      ConformanceWarning, stacklevel=3)
    else:
        ck.passed("params_documented")


def _check_params_instance(ck: _Checker, Params: Any, values: Mapping[str, Any],
                           discriminator: str | None, name: str) -> Any:
    from pydantic import ValidationError, create_model

    try:
        params = Params(**values)
    except Exception as exc:  # noqa: BLE001 - reported as a conformance failure
        ck.fail("params_minimal", f"Params(**{dict(values)!r}) raised {type(exc).__name__}: "
                f"{exc}; pass the required values with params=", exc)
    ck.passed("params_minimal")
    bogus = "__conformance_unknown_key__"
    try:
        Params(**values, **{bogus: 1})
    except ValidationError:
        ck.passed("params_reject_unknown_key")
    except Exception as exc:  # noqa: BLE001
        ck.fail("params_reject_unknown_key",
                f"an unknown key raised {type(exc).__name__}, not a pydantic ValidationError", exc)
    else:
        ck.fail("params_reject_unknown_key", f"Params accepted the unknown key {bogus!r}")
    field_name = next(iter(Params.model_fields), None)
    if field_name is not None:
        try:
            setattr(params, field_name, getattr(params, field_name))
        except (ValidationError, TypeError, AttributeError):
            ck.passed("params_immutable")
        else:
            ck.fail("params_immutable", f"assigning Params.{field_name} succeeded; it must raise")
    try:
        again = Params.model_validate(params.model_dump())
        again_json = Params.model_validate_json(params.model_dump_json())
    except Exception as exc:  # noqa: BLE001
        ck.fail("params_round_trip", f"re-validating model_dump() raised {type(exc).__name__}: "
                f"{exc}", exc)
    ck.require("params_round_trip", again == params and again_json == params,
               "Params(**p.model_dump()) or the JSON round trip differs from p")
    if discriminator is None:
        return params
    # the run spec tags Params with a Literal discriminator (rocklab.spec.models)
    try:
        tagged = create_model(f"_Tagged_{name}", __base__=Params,
                              **{discriminator: (Literal[name], ...)})
        tagged.model_validate({discriminator: name, **params.model_dump()})
    except Exception as exc:  # noqa: BLE001
        ck.fail("params_spec_tagging",
                f"Params cannot be tagged with `{discriminator}: {name}` for a run spec: "
                f"{type(exc).__name__}: {exc}", exc)
    ck.passed("params_spec_tagging")
    return params


def _instantiate(ck: _Checker, cls: Any) -> Any:
    ck.require("is_class", isinstance(cls, type), f"expected a class, got {cls!r}")
    try:
        return cls()
    except Exception as exc:  # noqa: BLE001
        ck.fail("instantiable", f"{cls.__name__}() raised {type(exc).__name__}: {exc}", exc)


def _conformance_params(obj: Any, params: Mapping[str, Any] | None) -> dict[str, Any]:
    out = dict(getattr(obj, "conformance_params", None) or {})
    out.update(params or {})
    return out


# ---------------------------------------------------------------------------------------------
# smoke-run helpers (public: plugin test suites reuse them)
# ---------------------------------------------------------------------------------------------
_CACHE_DIR: Path | None = None


def _default_cache_dir() -> Path:
    global _CACHE_DIR
    if _CACHE_DIR is None:
        _CACHE_DIR = Path(tempfile.mkdtemp(prefix="rocklab-conformance-"))
        atexit.register(shutil.rmtree, _CACHE_DIR, ignore_errors=True)
    return _CACHE_DIR


def smoke_specimen(shape: str):
    """The :class:`~rocklab.genesis.specimen.SpecimenSpec` of the smoke run for ``shape``."""
    from rocklab.genesis.specimen import SpecimenSpec

    return SpecimenSpec(**SMOKE_SPECIMENS[shape])


def smoke_material(**overrides):
    """The smoke :class:`~rocklab.contact.law.ContactMaterial` (parallel bond), with overrides
    of :data:`SMOKE_MATERIAL` values (paper units, e.g. ``pb_tensile_mpa=170``)."""
    from rocklab.contact.parallel_bond import MODEL

    return MODEL.material(MODEL.Params(**{**SMOKE_MATERIAL, **overrides}))


def _specimen_loader(cache: Path) -> Callable:
    """A specimen loader with its own on-disk cache (never the user's ``ROCKLAB_CACHE_DIR``)."""
    from rocklab.genesis.specimen import Specimen, generate_specimen

    def load(spec):
        path = Path(cache) / "specimens" / f"{spec.key()}.h5"
        if path.exists():
            return Specimen.load(path)
        specimen = generate_specimen(spec)
        specimen.save(path)
        return specimen

    return load


def smoke_context(specimens: Mapping[str, Any] | None = None, material=None, *, seed: int = 1,
                  cache_dir: str | Path | None = None):
    """A :class:`~rocklab.labtests.base.TestContext` for small test runs.

    ``specimens`` maps names to :class:`~rocklab.genesis.specimen.SpecimenSpec` (default: the
    smoke rectangle as ``"rectangle"`` and disk as ``"disk"``); ``material`` defaults to
    :func:`smoke_material`. Specimens are cached in ``cache_dir`` (default: a temporary
    directory removed at exit), so the user's cache is never touched.
    """
    from rocklab.engine.state import RunControl
    from rocklab.labtests.base import TestContext

    if specimens is None:
        specimens = {shape: smoke_specimen(shape) for shape in _SHAPES}
    ctx = TestContext(dict(specimens), material if material is not None else smoke_material(),
                      RunControl(), seed)
    ctx.specimen_loader = _specimen_loader(Path(cache_dir) if cache_dir else _default_cache_dir())
    return ctx


# ---------------------------------------------------------------------------------------------
# lab tests
# ---------------------------------------------------------------------------------------------
def check_lab_test(cls: Any, *, smoke: bool = True, params: Mapping[str, Any] | None = None,
                   specimen=None, material=None, registered_as: str | None = None,
                   cache_dir: str | Path | None = None) -> ConformanceReport:
    """Check a lab-test plugin class; see the module docstring for the list of checks.

    Parameters
    ----------
    cls : type
        The lab-test class (what the ``rocklab.labtests`` entry point loads).
    smoke : bool
        Also run the test (twice) on a tiny specimen.
    params : dict, optional
        Extra ``Params`` values (required fields, or smaller settings for the smoke run, e.g.
        ``{"confining_mpa": [2.0, 5.0]}`` for ``triaxial``); merged over the class attribute
        ``conformance_params`` and :data:`SMOKE_FAST_PARAMS`.
    specimen : SpecimenSpec, optional
        Replaces the smoke specimen (its shape must be the test's ``shape``).
    material : ContactMaterial, optional
        Replaces the smoke material.
    registered_as : str, optional
        The entry-point name; ``cls.name`` must equal it.
    cache_dir : path, optional
        Specimen cache of the smoke run (default: a private temporary directory).

    Raises
    ------
    ConformanceError
    """
    ck = _Checker("lab test", cls)
    _check_name(ck, cls, registered_as)
    test = _instantiate(ck, cls)
    ck.require("run_method", callable(getattr(test, "run", None)),
               "the class needs a method run(ctx, params) -> TestResult")
    try:
        n_args = len(inspect.signature(test.run).parameters)
    except (TypeError, ValueError):
        n_args = 2
    ck.require("run_signature", n_args >= 2,
               f"run must take (ctx, params); its signature takes {n_args} argument(s)")
    Params = getattr(cls, "Params", None)
    _check_params_class(ck, Params, "test")
    ck.require("params_specimen_field", "specimen" in Params.model_fields,
               "`Params` needs a `specimen` field (the name of a spec specimen); subclass "
               "rocklab.labtests.base.LabTestParams")
    outputs = getattr(cls, "outputs", None)
    ck.require("outputs", isinstance(outputs, tuple) and len(outputs) > 0
               and all(isinstance(o, str) and o for o in outputs)
               and len(set(outputs)) == len(outputs),
               f"`outputs` must be a non-empty tuple of distinct non-empty str; got {outputs!r}")
    shape = getattr(cls, "shape", None)
    ck.require("shape", shape in _SHAPES, f"`shape` must be one of {_SHAPES}; got {shape!r}")
    # optional: the macro-properties the test gives (rocklab.labtests.base.LabTest), each a
    # declared output, so that calibration and studies find them by name
    produces = getattr(cls, "produces", {})
    ck.require("produces", isinstance(produces, dict)
               and all(isinstance(k, str) and k and isinstance(v, str) and v in (outputs or ())
                       for k, v in produces.items()),
               f"`produces` must map property names to keys of `outputs`; got {produces!r}")

    # optional: the revision of what the test reads from its curves (stored results of another
    # revision are run again, rocklab.programme.stored_test)
    revision = getattr(cls, "revision", 1)
    ck.require("revision", isinstance(revision, int) and not isinstance(revision, bool)
               and revision >= 1, f"`revision` must be an int >= 1; got {revision!r}")

    extra = _conformance_params(cls, params)
    fields = Params.model_fields
    values = {"specimen": SMOKE_SPECIMEN_NAME}
    values.update({k: v for k, v in SMOKE_FAST_PARAMS.items() if k in fields})
    values.update(extra)
    prm = _check_params_instance(ck, Params, values, "test", cls.name)
    if not smoke:
        return ck.done()

    spec = specimen if specimen is not None else smoke_specimen(shape)
    ck.require("smoke_specimen_shape", spec.shape == shape,
               f"the test needs a {shape} specimen, the smoke specimen is a {spec.shape}")
    ctx = smoke_context({SMOKE_SPECIMEN_NAME: spec}, material, cache_dir=cache_dir)
    first = _smoke_run(ck, test, ctx, prm, "smoke_run")
    _check_result(ck, cls, prm, first)
    second = _smoke_run(ck, cls(), ctx, prm, "reproducible")
    _check_reproducible(ck, first, second)
    ck.report.result = first
    return ck.done()


def _smoke_run(ck: _Checker, test: Any, ctx, prm, check: str):
    try:
        return test.run(ctx, prm)
    except Exception as exc:  # noqa: BLE001
        ck.fail(check, f"run(ctx, params) raised {type(exc).__name__}: {exc}", exc)


def _stage_groups(curves: Mapping[str, Any]) -> dict[str, list[str]]:
    """Curve keys grouped by stage (the prefix of ``<stage>axial_stress_mpa``); keys under no
    stage form the group ``None`` (e.g. a triaxial envelope)."""
    prefixes = sorted((k[: -len(_STRESS_SUFFIX)] for k in curves if k.endswith(_STRESS_SUFFIX)),
                      key=len, reverse=True)
    groups: dict[Any, list[str]] = {}
    for key in curves:
        stage = next((p for p in prefixes if key.startswith(p)), None)
        groups.setdefault(stage, []).append(key)
    return groups


def _check_result(ck: _Checker, cls: Any, prm, res) -> None:
    from rocklab.labtests.base import Frame, TestResult

    ck.require("returns_test_result", isinstance(res, TestResult),
               f"run must return rocklab.labtests.base.TestResult; got {type(res).__name__}")
    ck.require("result_test_name", res.test == cls.name,
               f"TestResult.test is {res.test!r}, expected the plugin name {cls.name!r}")
    # summary
    missing = [o for o in cls.outputs if o not in res.summary]
    ck.require("outputs_in_summary", not missing,
               f"declared output(s) missing from the summary: {', '.join(missing)}")
    not_numbers = [k for k, v in res.summary.items()
                   if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating))]
    ck.require("summary_numbers", not not_numbers,
               f"summary values must be numbers (units in the keys); not numbers: "
               f"{', '.join(not_numbers)}")
    bad = {o: res.summary[o] for o in cls.outputs if not math.isfinite(float(res.summary[o]))}
    ck.require("outputs_finite", not bad, f"declared outputs are not finite: {bad}")
    # curves
    ck.require("curves_present", isinstance(res.curves, dict) and len(res.curves) > 0,
               "the result has no curves")
    not_1d = [k for k, v in res.curves.items()
              if not isinstance(v, np.ndarray) or v.ndim != 1 or not np.issubdtype(v.dtype, np.number)]
    ck.require("curves_1d", not not_1d,
               f"curves must be 1-D numeric numpy arrays; not so: {', '.join(not_1d)}")
    groups = _stage_groups(res.curves)
    for stage, keys in groups.items():
        lengths = {k: len(res.curves[k]) for k in keys}
        label = "unstaged curves" if stage is None else (f"stage {stage!r}" if stage else "curves")
        ck.require("curves_equal_length", len(set(lengths.values())) == 1,
                   f"{label} differ in length: {lengths}")
    stages = [s for s in groups if s is not None]
    ck.require("loading_curves", len(stages) > 0,
               f"no loading curve: expected '<stage>{_STRESS_SUFFIX}' with "
               f"'<stage>{_STRAIN_SUFFIX}' (stage '' for a single-stage test)")
    max_strain = getattr(prm, "max_axial_strain", None)
    for stage in stages:
        stress = res.curves[stage + _STRESS_SUFFIX]
        strain = res.curves.get(stage + _STRAIN_SUFFIX)
        label = f"stage {stage!r}" if stage else "the test"
        ck.require("loading_curves", strain is not None and len(stress) >= 3,
                   f"{label}: needs '{stage}{_STRAIN_SUFFIX}' and at least 3 measurements")
        k = int(np.argmax(stress))
        ck.require("post_peak", k < len(stress) - 1 and stress[-1] < stress[k],
                   f"{label}: the run ended at its peak stress ({stress[k]:.4g} MPa), not after "
                   f"it; the post-peak stop rule did not fire")
        if max_strain is not None:
            ck.require("stopped_before_max_strain", float(strain[-1]) < max_strain,
                       f"{label}: the run reached max_axial_strain {max_strain:g} (final strain "
                       f"{float(strain[-1]):.4g}) instead of stopping post-peak")
    # the rest of the record
    ck.require("cracks", isinstance(res.cracks, dict)
               and len({len(v) for v in res.cracks.values()}) <= 1,
               "cracks must be a dict of equal-length arrays (rocklab.engine.state.CrackLog)")
    ck.require("checks_numbers", isinstance(res.checks, dict)
               and all(isinstance(v, (int, float, np.number)) for v in res.checks.values()),
               "checks must be a dict of numbers")
    ck.require("warnings_str", isinstance(res.warnings, list)
               and all(isinstance(w, str) for w in res.warnings), "warnings must be a list of str")
    ck.require("frames", isinstance(res.frames, list) and all(isinstance(f, Frame) for f in res.frames),
               "frames must be a list of rocklab.labtests.base.Frame")
    ck.require("steps", isinstance(res.steps, (int, np.integer)) and res.steps > 0,
               f"steps must be a positive int (got {res.steps!r})")
    try:
        json.dumps(res.params)
        back = type(prm).model_validate(res.params)
    except Exception as exc:  # noqa: BLE001
        ck.fail("result_params_round_trip",
                f"TestResult.params does not validate back into Params: {type(exc).__name__}: "
                f"{exc}", exc)
    ck.require("result_params_round_trip", back == prm,
               "TestResult.params does not reproduce the params the test ran with "
               "(return params.model_dump())")


def _same(a, b) -> bool:
    a = np.asarray(a)
    b = np.asarray(b)
    if a.shape != b.shape:
        return False
    if np.issubdtype(a.dtype, np.floating):
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def _check_reproducible(ck: _Checker, first, second) -> None:
    diff = sorted(set(first.summary) ^ set(second.summary))
    diff += [k for k in first.summary if k in second.summary
             and not _same(first.summary[k], second.summary[k])]
    ck.require("reproducible", not diff,
               f"a second run with the same seed gave a different summary for: "
               f"{', '.join(map(str, diff))}")
    cdiff = sorted(set(first.curves) ^ set(second.curves))
    cdiff += [k for k in first.curves if k in second.curves
              and not _same(first.curves[k], second.curves[k])]
    ck.require("reproducible", not cdiff,
               f"a second run with the same seed gave different curves: {', '.join(cdiff)}")


# ---------------------------------------------------------------------------------------------
# contact models
# ---------------------------------------------------------------------------------------------
def check_contact_model(model: Any, *, params: Mapping[str, Any] | None = None,
                        registered_as: str | None = None) -> ConformanceReport:
    """Check a contact-model plugin object; see the module docstring for the list of checks.

    ``params`` supplies ``Params`` values; by default the fields of :data:`SMOKE_MATERIAL` that
    ``Params`` has are used (together with a ``conformance_params`` attribute, if any).
    """
    import importlib

    from rocklab.contact.law import ContactMaterial
    from rocklab.engine.model import ParameterError, validate_material

    ck = _Checker("contact model", model)
    _check_name(ck, model, registered_as)
    Params = getattr(model, "Params", None)
    _check_params_class(ck, Params, "model")
    bonded = getattr(model, "bonded", None)
    ck.require("bonded_flag", isinstance(bonded, bool), f"`bonded` must be a bool; got {bonded!r}")
    ck.require("material_method", callable(getattr(model, "material", None)),
               "the plugin needs a method material(params) -> ContactMaterial")
    for hook in LAW_HOOKS:
        ck.require("python_hooks", callable(getattr(model, hook, None)),
                   f"the plugin needs a method {hook}(...) (rocklab.contact.law)")
    values = {k: v for k, v in SMOKE_MATERIAL.items() if k in Params.model_fields}
    values.update(_conformance_params(model, params))
    prm = _check_params_instance(ck, Params, values, "model", model.name)
    try:
        mat = model.material(prm)
    except Exception as exc:  # noqa: BLE001
        ck.fail("material", f"material(params) raised {type(exc).__name__}: {exc}", exc)
    ck.require("material_type", isinstance(mat, ContactMaterial),
               f"material(params) must return rocklab.contact.law.ContactMaterial; got "
               f"{type(mat).__name__}")
    try:
        law = importlib.import_module(mat.law_module)
    except Exception as exc:  # noqa: BLE001
        ck.fail("law_module", f"law module {mat.law_module!r} does not import: {exc}", exc)
    for fn in LAW_FUNCTIONS:
        ck.require("law_functions", callable(getattr(law, fn, None)),
                   f"law module {mat.law_module!r} lacks the jitted function {fn} "
                   f"(rocklab.contact.law)")
    dim = getattr(law, "DIMENSION", 2)
    ck.require("law_dimension", dim in (2, 3),
               f"law module {mat.law_module!r}: DIMENSION must be 2 or 3; got {dim!r}")
    _check_law_signatures(ck, law, mat.law_module,
                          LAW_SIGNATURES_3D if dim == 3 else LAW_SIGNATURES)
    names = tuple(mat.float_fields) + tuple(mat.state_fields)
    ck.require("state_layout", len(set(names)) == len(names) and all(isinstance(n, str) for n in names),
               f"per-contact field names must be distinct strings; got {names!r}")
    ck.require("law_params_float", all(isinstance(v, float) for v in mat.law),
               f"the law's NamedTuple must hold floats only (numba compiles one signature); "
               f"got {mat.law!r}")
    ck.require("material_moduli_positive",
               mat.wall_emod_pa > 0 and math.isfinite(mat.wall_emod_pa)
               and mat.floor_stiffness_n_m > 0 and math.isfinite(mat.floor_stiffness_n_m),
               f"wall modulus and floor stiffness must be positive and finite "
               f"(wall_emod_pa={mat.wall_emod_pa!r}, floor_stiffness_n_m={mat.floor_stiffness_n_m!r})")
    ck.require("bonded_consistent", mat.bonded == bonded,
               f"the plugin says bonded={bonded} but its material has bonded={mat.bonded}")
    try:
        validate_material(mat)
    except ParameterError as exc:
        ck.fail("material_valid", f"the engine rejects the material: {exc}", exc)
    ck.passed("material_valid")
    _check_pair_model(ck, mat, _SPHERES if dim == 3 else _DISKS)
    return ck.done()


#: the jitted functions of a law module and the Python-side hooks of its plugin
LAW_FUNCTIONS = ("interact", "persistent", "release", "stiffness")
#: the seam's form of each law function (rocklab.contact.law): its parameters and results
LAW_SIGNATURES = {
    "interact": ("interact(cf, cs, c, pair, prm, log) -> (fn, fs, moment, nev)", 6),
    "persistent": ("persistent(cf, cs, c) -> bool", 3),
    "release": ("release(cf, cs, c)", 3),
    "stiffness": ("stiffness(cf, cs, c, ri, rj, prm, t) -> (k_translation, k_rotation_i, "
                  "k_rotation_j)", 7),
}


#: the 3D seam's form (rocklab.contact.law3d): no thickness, forces and couples as vectors
LAW_SIGNATURES_3D = {
    "interact": ("interact(cf, cs, c, pair, prm, log) -> (fn, fsx, fsy, fsz, mx, my, mz, nev)",
                 6),
    "persistent": ("persistent(cf, cs, c) -> bool", 3),
    "release": ("release(cf, cs, c)", 3),
    "stiffness": ("stiffness(cf, cs, c, ri, rj, prm) -> (k_translation, k_rotation_i, "
                  "k_rotation_j)", 6),
}


def _check_law_signatures(ck: _Checker, law, module: str,
                          signatures: Mapping[str, tuple[str, int]] = LAW_SIGNATURES) -> None:
    """Each law function takes the seam's arguments (counted on the Python function numba
    compiles, so a law written for another form is named here, not in a numba typing error
    from inside the generated loop)."""
    for fn, (form, n_expected) in signatures.items():
        py = getattr(getattr(law, fn), "py_func", getattr(law, fn))
        try:
            params = list(inspect.signature(py).parameters.values())
        except (TypeError, ValueError) as exc:
            ck.fail("law_signatures", f"law module {module!r}: the signature of {fn} cannot be "
                    f"read ({exc}); expected {form}", exc)
        fixed = all(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params)
        if not fixed or len(params) != n_expected:
            got = ", ".join(p.name for p in params)
            hint = (" (the pair's kinematics go in one rocklab.contact.law.Pair, the crack log in "
                    "one EventLog; the 23-argument form of earlier rocklab versions is gone)"
                    if fn == "interact" else "")
            ck.fail("law_signatures", f"law module {module!r}: {fn}({got}) takes {len(params)} "
                    f"argument(s); rocklab's contact-law seam calls {form}{hint}")
    ck.passed("law_signatures")
LAW_HOOKS = ("install", "bond_summary", "max_breaks", "normal_forces", "strain_energy_j")


def _prepared(m, gap_ratio: float, radius: float, bond: bool):
    """A two-particle model ``m`` at ``gap_ratio`` R, its pair bonded (``bond`` and a bonded
    material) or its contacts built."""
    if bond and m.material.bonded:
        m.install_bonds(max(gap_ratio, 0.0) * radius + 1e-12, np.random.default_rng(0))
    else:
        m.prepare()
    return m


def _pair(mat, gap_ratio: float, radius: float = 0.4e-3, bond: bool = False):
    """Two fixed disks along x with the given gap (negative: overlap) / radius."""
    from rocklab.engine.model import Model
    from rocklab.engine.state import Particles, RunControl, Walls

    p = Particles.create([0.0, 2 * radius + gap_ratio * radius], [0.0, 0.0], [radius, radius], 2950.0)
    p.fixed[:] = 7  # velocities prescribed: the forces are measured, not integrated
    return _prepared(Model(p, Walls.empty(), mat, RunControl(damping=0.0)), gap_ratio, radius,
                     bond)


def _balance(m) -> tuple[float, float, float]:
    """(|F_0 + F_1|, |F|, |total torque about the origin|) of a two-particle model.

    The forces of the last step were computed before that step moved the particles, so the
    torque uses the positions of that moment, ``x - v dt`` (velocities are prescribed)."""
    p = m.particles
    dt = m.timestep_s
    x = p.x - p.vx * dt
    y = p.y - p.vy * dt
    fsum = math.hypot(p.fx[0] + p.fx[1], p.fy[0] + p.fy[1])
    fmag = max(math.hypot(p.fx[0], p.fy[0]), math.hypot(p.fx[1], p.fy[1]))
    torque = (p.moment[0] + p.moment[1]
              + x[0] * p.fy[0] - y[0] * p.fx[0] + x[1] * p.fy[1] - y[1] * p.fx[1])
    return fsum, fmag, abs(torque)


def _check_hooks(ck: _Checker, m) -> None:
    """Call every Python-side hook on a compressed two-particle model and check what it gives."""
    c = m.contacts
    n = c.count
    state, fn_bond = m.material.plugin.bond_summary(c.cf[:n], c.cs[:n])
    ck.require("hook_bond_summary", len(state) == n and len(fn_bond) == n
               and set(np.unique(np.asarray(state)).tolist()) <= {0, 1, 2, 3},
               f"bond_summary must give one state in 0..3 and one force per contact row; got "
               f"{len(state)} states {np.unique(np.asarray(state)).tolist()}, {len(fn_bond)} forces")
    breaks = m.material.plugin.max_breaks(c.cf[:n], c.cs[:n])
    ck.require("hook_max_breaks", isinstance(breaks, (int, np.integer)) and breaks >= 0,
               f"max_breaks must be a non-negative int; got {breaks!r}")
    fn = np.asarray(m.material.plugin.normal_forces(m))
    ck.require("hook_normal_forces", fn.shape == (n,) and np.all(np.isfinite(fn))
               and float(fn.max(initial=0.0)) > 0,
               f"normal_forces must give one finite force per live contact, compression "
               f"positive (a compressed pair has one > 0); got {fn!r}")
    e = m.strain_energy_j()
    ck.require("hook_strain_energy", math.isfinite(e) and e > 0,
               f"strain_energy_j of a compressed pair must be finite and > 0; got {e!r}")


#: the axis of the two-sphere checks, oblique to x, y and z (every vector component is used)
_AXIS_3D = np.array([1.0, 2.0, 2.0]) / 3.0


def _pair3(mat, gap_ratio: float, radius: float = 0.4e-3, bond: bool = False):
    """Two fixed spheres along :data:`_AXIS_3D` with the given gap (negative: overlap) /
    radius (the 3D counterpart of :func:`_pair`)."""
    from rocklab.engine.model3d import Model3D
    from rocklab.engine.state import RunControl
    from rocklab.engine.state3d import FIX_ALL, Particles3, Walls3

    xj = (2 * radius + gap_ratio * radius) * _AXIS_3D
    p = Particles3.create([0.0, xj[0]], [0.0, xj[1]], [0.0, xj[2]], [radius, radius], 2950.0)
    p.fixed[:] = FIX_ALL  # velocities prescribed: the forces are measured, not integrated
    return _prepared(Model3D(p, Walls3.empty(), mat, RunControl(damping=0.0)), gap_ratio,
                     radius, bond)


def _balance3(m) -> tuple[float, float, float]:
    """(|F_0 + F_1|, |F|, |total torque about the origin|) of a two-sphere model, at the
    positions the forces were computed at (``x - v dt``; velocities are prescribed)."""
    p = m.particles
    dt = m.timestep_s
    x = np.stack([p.x - p.vx * dt, p.y - p.vy * dt, p.z - p.vz * dt], axis=1)
    f = np.stack([p.fx, p.fy, p.fz], axis=1)
    mom = np.stack([p.mx, p.my, p.mz], axis=1)
    fsum = float(np.linalg.norm(f[0] + f[1]))
    fmag = float(np.linalg.norm(f, axis=1).max())
    torque = float(np.linalg.norm(mom.sum(axis=0) + np.cross(x, f).sum(axis=0)))
    return fsum, fmag, torque


def _sliding(p) -> None:
    """A compressed disk pair's relative motion: the second slides, the first rolls."""
    p.vy[1] = 1e-3
    p.omega[0] = 2.0


def _opening(p) -> None:
    """A bonded disk pair opened a little (well below the bond's strength), with some shear."""
    p.vx[1] = 1e-3
    p.vy[1] = 2e-4


def _sliding3(p) -> None:
    """A compressed sphere pair's relative motion: sliding, rolling and twisting."""
    p.vy[1], p.vz[1] = 1e-3, -5e-4
    p.wx[0], p.wz[0], p.wy[1] = 2.0, -1.0, 1.5


def _opening3(p) -> None:
    """A bonded sphere pair opened a little (well below its strength), with some shear and
    bending."""
    p.vx[1], p.vy[1], p.vz[1] = 1e-3 * _AXIS_3D + np.array([2e-4, 0.0, -1e-4])
    p.wy[1] = 0.5


class _PairCase(NamedTuple):
    """What the two-particle checks (:func:`_check_pair_model`) do differently in 2D and 3D."""

    build: Callable
    """``build(mat, gap_ratio, radius, bond=...)``: the prepared two-particle model"""
    largest_load: Callable
    """``largest_load(p, radius)``: the largest force component or moment / radius [N]"""
    sliding: Callable
    """``sliding(p)``: a compressed pair's relative velocities set"""
    opening: Callable
    """``opening(p)``: a bonded pair's opening velocities set"""
    balance: Callable
    """``balance(m)``: ``(|F_0 + F_1|, |F|, |total torque|)``"""
    push: Callable
    """``push(p)``: the force on the second particle along the pair's axis [N] (> 0: away)"""
    stiffness_scale: Callable
    """``stiffness_scale(mat, radius)``: the order of a pair's normal stiffness [N/m]"""
    pair: str
    """what the messages call the pair"""
    second: str
    """what the messages call its second particle"""


_DISKS = _PairCase(
    build=_pair,
    largest_load=lambda p, radius: max(abs(p.fx).max(), abs(p.fy).max(),
                                       abs(p.moment).max() / radius),
    sliding=_sliding, opening=_opening, balance=_balance,
    push=lambda p: float(p.fx[1] * np.sign(p.x[1] - p.x[0])),
    # 2 t E R/(2R), t = 1 m
    stiffness_scale=lambda mat, radius: mat.wall_emod_pa,
    pair="pair", second="particle")
_SPHERES = _PairCase(
    build=_pair3,
    largest_load=lambda p, radius: max(np.abs(np.stack([p.fx, p.fy, p.fz])).max(),
                                       np.abs(np.stack([p.mx, p.my, p.mz])).max() / radius),
    sliding=_sliding3, opening=_opening3, balance=_balance3,
    push=lambda p: float(np.array([p.fx[1], p.fy[1], p.fz[1]]) @ _AXIS_3D),
    # pi E R^2/(2R)
    stiffness_scale=lambda mat, radius: mat.wall_emod_pa * radius,
    pair="sphere pair", second="sphere")


def _check_balance(ck: _Checker, balance: tuple[float, float, float], radius: float,
                   what: str) -> None:
    """Newton's third law and the balance of moments of a two-particle model, from its
    ``balance`` ``(|F_0 + F_1|, |F|, |total torque|)`` [N, N, N m] (``what``: the case, for the
    messages); the particles' radius ``radius`` [m] sets the torque's scale."""
    fsum, fmag, torque = balance
    ck.require("newton_third_law", fmag > 0 and fsum <= 1e-9 * fmag,
               f"{what}: F_0 + F_1 = {fsum:.3e} N for |F| = {fmag:.3e} N")
    ck.require("angular_momentum", torque <= 1e-9 * fmag * 2 * radius,
               f"{what}: total torque {torque:.3e} N m about the origin "
               f"(|F| = {fmag:.3e} N): the moments do not balance the force couple")


def _check_pair_model(ck: _Checker, mat, case: _PairCase) -> None:
    """The physics of a law on two particles (disks or spheres, ``case``): no force at zero
    overlap, Newton's third law and the balance of moments under compression with relative
    motion, repulsion, the hooks, and for a bonded law a bond that pulls an opened pair back."""
    from rocklab.engine.model import EngineInstability

    radius = 0.4e-3
    scale = case.stiffness_scale(mat, radius) * 0.01 * radius  # the force at 1 % overlap
    try:
        # zero overlap (touching, and slightly apart): no force, with or without a bond
        for gap in (0.0, 1e-3):
            for bond in (False, True):
                m = case.build(mat, gap, radius, bond=bond)
                m.advance(3)
                f = case.largest_load(m.particles, radius)
                what = f"{'bonded ' if bond and mat.bonded else ''}{case.pair} at gap {gap:g} R"
                ck.require("zero_force_at_zero_overlap", f <= 1e-9 * scale,
                           f"a {what} at rest carries a force of {f:.3e} N (expected 0)")
        # compression with a relative motion: third law, repulsion, moments
        m = case.build(mat, -0.01, radius)
        case.sliding(m.particles)
        m.advance(20)
        _check_balance(ck, case.balance(m), radius, f"compressed {case.pair}")
        push = case.push(m.particles)
        ck.require("compression_repels", push > 0,
                   f"an overlapping {case.pair} attracts: force on the second {case.second} "
                   f"{push:.3e} N along the pair's axis")
        _check_hooks(ck, m)
        if mat.bonded:
            m = case.build(mat, 0.0, radius, bond=True)
            ck.require("bond_installed", m.n_bonds_intact() == 1,
                       f"install_bonds made {m.n_bonds_intact()} bonds on a touching pair")
            case.opening(m.particles)
            m.advance(10)
            _check_balance(ck, case.balance(m), radius, "bond in tension")
            push = case.push(m.particles)
            ck.require("bond_pulls_back", push < 0 and len(m.cracks) == 0,
                       f"an opened bond must pull the {case.pair} together: force on the second "
                       f"{case.second} {push:.3e} N along the pair's axis, "
                       f"{len(m.cracks)} break(s)")
    except EngineInstability as exc:
        ck.fail("two_particle_model", f"the two-{case.second} model blew up: {exc}", exc)


# ---------------------------------------------------------------------------------------------
# analyses
# ---------------------------------------------------------------------------------------------
def _synthetic_table():
    """A 3^3 full factorial (strength-2 orthogonal) with two smooth responses and a ``run``
    column; factors x1, x2, x3 with numeric levels, responses y1, y2 (27 distinct values each)."""
    import itertools

    import pandas as pd

    rng = np.random.default_rng(12345)
    rows = list(itertools.product([1.0, 2.0, 3.0], [10.0, 20.0, 30.0], [0.1, 0.2, 0.3]))
    a, b, c = (np.array(col) for col in zip(*rows))
    n = len(rows)
    return pd.DataFrame({
        "run": np.arange(1, n + 1),
        "x1": a, "x2": b, "x3": c,
        "y1": 5.0 + 3.0 * a + 0.05 * b + rng.normal(0, 0.2, n),
        "y2": 1.0 + 2.0 * np.log(b) - 4.0 * c + rng.normal(0, 0.05, n),
    })


def check_analysis(cls: Any, *, params: Mapping[str, Any] | None = None,
                   registered_as: str | None = None) -> ConformanceReport:
    """Check an analysis plugin class; see the module docstring for the list of checks.

    ``params`` supplies ``Params`` values for the run on the synthetic table (default: none).
    """
    import pandas as pd

    ck = _Checker("analysis", cls)
    _check_name(ck, cls, registered_as)
    analysis = _instantiate(ck, cls)
    ck.require("run_method", callable(getattr(analysis, "run", None)),
               "the class needs a method run(table, params) -> dict")
    Params = getattr(cls, "Params", None)
    _check_params_class(ck, Params, None)
    prm = _check_params_instance(ck, Params, _conformance_params(cls, params), None, cls.name)
    table = _synthetic_table()
    before = table.copy(deep=True)
    try:
        out = analysis.run(table, prm)
    except Exception as exc:  # noqa: BLE001
        ck.fail("run", f"run(table, params) on a 27-run orthogonal table raised "
                f"{type(exc).__name__}: {exc}", exc)
    ck.require("returns_dict", isinstance(out, dict), f"run must return a dict; got {type(out).__name__}")
    resp = out.get("responses")
    ck.require("responses", isinstance(resp, dict) and len(resp) > 0,
               f"the result needs a non-empty dict under 'responses'; got {resp!r:.200}")
    unknown = [r for r in resp if r not in table.columns]
    ck.require("responses_are_columns", not unknown,
               f"'responses' keys must be table columns; unknown: {unknown}")
    try:
        blob = json.dumps(out, sort_keys=True)
    except (TypeError, ValueError) as exc:
        ck.fail("json_serialisable", f"the result is not JSON-serialisable (results files store "
                f"it as JSON): {exc}", exc)
    ck.passed("json_serialisable")
    try:
        pd.testing.assert_frame_equal(table, before)
    except AssertionError as exc:
        ck.fail("table_unchanged", "run modified its input table", exc)
    ck.passed("table_unchanged")
    try:
        again = json.dumps(cls().run(table.copy(deep=True), prm), sort_keys=True)
    except Exception as exc:  # noqa: BLE001
        ck.fail("deterministic", f"a second run raised {type(exc).__name__}: {exc}", exc)
    ck.require("deterministic", again == blob,
               "a second run on the same table gave a different result")
    return ck.done()


# ---------------------------------------------------------------------------------------------
# every registered plugin
# ---------------------------------------------------------------------------------------------
_CHECKS: dict[str, Callable[..., ConformanceReport]] = {
    "labtests": check_lab_test,
    "contact_models": check_contact_model,
    "analyses": check_analysis,
}


def check_plugin(kind: Kind, obj: Any, **kwargs) -> ConformanceReport:
    """Run the checks of ``kind`` (``"labtests"``, ``"contact_models"``, ``"analyses"``) on
    ``obj``; keyword arguments go to that check function."""
    if kind not in _CHECKS:
        raise ValueError(f"unknown plugin kind {kind!r}; one of {', '.join(_CHECKS)}")
    return _CHECKS[kind](obj, **kwargs)


def parametrize_plugins(kinds: tuple[str, ...] | None = None) -> Iterator[tuple[str, str, Any]]:
    """Yield ``(kind, name, obj)`` for every registered plugin (kinds as in
    :data:`rocklab.plugins.REGISTRIES`), for ``pytest.mark.parametrize``."""
    from rocklab import plugins

    for kind, registry in plugins.REGISTRIES.items():
        if kinds is not None and kind not in kinds:
            continue
        for name in registry.names():
            yield kind, name, registry.get(name)


def all_checks(*, smoke: bool = True, overrides: Mapping[str, Mapping[str, Any]] | None = None,
               kinds: tuple[str, ...] | None = None) -> Iterator[tuple[str, Callable[[], ConformanceReport]]]:
    """Yield ``(id, check)`` for every registered plugin; ``check()`` runs its checks.

    ``id`` reads ``"labtests:ucs"``. ``overrides`` maps a plugin name to keyword arguments of
    its check function, e.g. ``{"triaxial": {"params": {"confining_mpa": [2.0, 5.0]}}}``.
    ``smoke`` applies to lab tests.
    """
    overrides = overrides or {}
    for kind, name, obj in parametrize_plugins(kinds):
        kw = dict(overrides.get(name, {}))
        kw.setdefault("registered_as", name)
        if kind == "labtests":
            kw.setdefault("smoke", smoke)
        yield f"{kind}:{name}", functools.partial(check_plugin, kind, obj, **kw)
