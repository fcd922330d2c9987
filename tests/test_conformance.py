"""Every registered plugin passes rocklab's conformance kit; the kit catches broken plugins; the
registry warns on a broken entry point, refuses a duplicate name and lists what is available."""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import pytest
from pydantic import BaseModel, ConfigDict, Field

from rocklab import plugins
from rocklab.contact.linear import LinearModel
from rocklab.analysis.anova import AnovaAnalysis
from rocklab.labtests.ucs import UCSParams, UCSTest
from rocklab.testing import (
    ConformanceError,
    ConformanceWarning,
    all_checks,
    check_analysis,
    check_contact_model,
    check_lab_test,
    check_plugin,
    parametrize_plugins,
)

#: smaller smoke settings for slow built-ins (two short confinement stages, not three)
SMOKE_OVERRIDES: dict[str, dict[str, Any]] = {
    "triaxial": {"params": {"confining_mpa": [2.0, 5.0]}},
}

PLUGINS = list(parametrize_plugins())


@pytest.mark.slow
@pytest.mark.parametrize("kind, name, obj", PLUGINS, ids=[f"{k}:{n}" for k, n, _ in PLUGINS])
def test_registered_plugin_conforms(kind, name, obj):
    with warnings.catch_warnings():
        # a missing field description is a recommendation, reported but not a failure
        warnings.simplefilter("ignore", ConformanceWarning)
        report = check_plugin(kind, obj, registered_as=name, **SMOKE_OVERRIDES.get(name, {}))
    assert report.plugin == name
    assert len(report.checks) >= 15
    if kind == "labtests":
        assert report.result is not None and report.result.test == name


def test_builtins_are_registered_through_entry_points():
    names = {kind: plugins.REGISTRIES[kind].names() for kind in plugins.REGISTRIES}
    assert {"ucs", "brazilian", "triaxial"} <= set(names["labtests"])
    assert {"linear", "parallel_bond"} <= set(names["contact_models"])
    assert {"anova", "regression"} <= set(names["analyses"])
    for kind, builtin in (("labtests", "ucs"), ("contact_models", "parallel_bond"),
                          ("analyses", "anova")):
        info = plugins.REGISTRIES[kind].info(builtin)
        assert info.dist == "rocklab" and info.version


def test_all_checks_covers_every_plugin_with_readable_ids():
    ids = [cid for cid, _ in all_checks(overrides=SMOKE_OVERRIDES)]
    assert ids == [f"{k}:{n}" for k, n, _ in PLUGINS]
    assert "labtests:ucs" in ids and "contact_models:linear" in ids and "analyses:anova" in ids


# ---------------------------------------------------------------------------------------------
# the kit catches broken plugins, naming the plugin and the check


class _LooseParams(BaseModel):
    model_config = ConfigDict(frozen=True)  # extra keys not forbidden
    specimen: str = Field(description="specimen name")


class _LooseTest(UCSTest):
    name: ClassVar[str] = "loose"
    Params: ClassVar = _LooseParams


class _MissingOutputTest(UCSTest):
    name: ClassVar[str] = "acme.missing_output"
    outputs: ClassVar[tuple[str, ...]] = UCSTest.outputs + ("fracture_toughness_mpa_m05",)


class _NeverFailsTest(UCSTest):
    name: ClassVar[str] = "never_fails"
    # stops at a strain well before the peak: no post-peak part
    conformance_params: ClassVar[dict] = {"max_axial_strain": 0.001}


class _NoisyTest(UCSTest):
    name: ClassVar[str] = "noisy"
    _calls = 0

    def run(self, ctx, params):
        res = super().run(ctx, params)
        type(self)._calls += 1
        res.summary["ucs_mpa"] += 1e-9 * type(self)._calls
        return res


def _fails(check: str, plugin: str, fn, *args, **kwargs) -> ConformanceError:
    with pytest.raises(ConformanceError) as err:
        fn(*args, **kwargs)
    assert err.value.check == check, str(err.value)
    assert err.value.plugin == plugin
    assert repr(plugin) in str(err.value) and repr(check) in str(err.value)
    assert isinstance(err.value, AssertionError)
    return err.value


def test_kit_rejects_bad_names():
    class BadName(UCSTest):
        name: ClassVar[str] = "Point-Load"

    _fails("name", "Point-Load", check_lab_test, BadName, smoke=False)
    _fails("name_matches_entry_point", "ucs", check_lab_test, UCSTest, smoke=False,
           registered_as="uniaxial")


def test_kit_rejects_params_that_accept_unknown_keys():
    err = _fails("params_forbid_extra", "loose", check_lab_test, _LooseTest, smoke=False)
    assert "extra='forbid'" in str(err)


def test_kit_rejects_mutable_params():
    class MutableParams(UCSParams):
        model_config = ConfigDict(extra="forbid", frozen=False)

    class MutableTest(UCSTest):
        name: ClassVar[str] = "mutable"
        Params: ClassVar = MutableParams

    _fails("params_frozen", "mutable", check_lab_test, MutableTest, smoke=False)


def test_kit_rejects_a_bad_shape_and_outputs():
    class Sphere(UCSTest):
        name: ClassVar[str] = "sphere"
        shape: ClassVar[str] = "sphere"

    class ListOutputs(UCSTest):
        name: ClassVar[str] = "list_outputs"
        outputs: ClassVar = ["ucs_mpa"]

    _fails("shape", "sphere", check_lab_test, Sphere, smoke=False)
    _fails("outputs", "list_outputs", check_lab_test, ListOutputs, smoke=False)


def test_kit_smoke_run_catches_a_missing_output():
    err = _fails("outputs_in_summary", "acme.missing_output", check_lab_test, _MissingOutputTest)
    assert "fracture_toughness_mpa_m05" in str(err)


def test_kit_smoke_run_catches_a_test_that_never_passes_its_peak():
    err = _fails("post_peak", "never_fails", check_lab_test, _NeverFailsTest)
    assert "stop rule" in str(err)


def test_kit_smoke_run_catches_irreproducible_results():
    err = _fails("reproducible", "noisy", check_lab_test, _NoisyTest)
    assert "ucs_mpa" in str(err)


def test_kit_rejects_an_inconsistent_contact_model():
    class Confused(LinearModel):
        name = "confused"
        bonded = True  # but its material has no bond

    _fails("bonded_consistent", "confused", check_contact_model, Confused())


def test_kit_names_a_law_of_the_old_23_argument_form(monkeypatch):
    """A third party's law written for the seam before issue 30 (23 positional arguments) is
    refused by name, with the form the engine calls, before any kernel is compiled."""
    import dataclasses
    import sys
    import types

    from rocklab.contact import linear

    def interact(cf, cs, c, ri, rj, nx, ny, overlap, li, lj, dun, dus, dtheta, prm, t, ev, nev,
                 step, time, px, py, i, j):
        return 0.0, 0.0, 0.0, nev

    old = types.ModuleType("old_form_law")
    old.interact = interact
    old.persistent, old.release, old.stiffness = linear.persistent, linear.release, linear.stiffness
    monkeypatch.setitem(sys.modules, "old_form_law", old)

    class OldForm(LinearModel):
        name = "old_form"

        def material(self, params):
            return dataclasses.replace(super().material(params), model=self.name,
                                       law_module="old_form_law")

    err = _fails("law_signatures", "old_form", check_contact_model, OldForm())
    assert "'old_form_law'" in str(err) and "takes 23 argument(s)" in str(err)
    assert "interact(cf, cs, c, pair, prm, log) -> (fn, fs, moment, nev)" in str(err)


def test_kit_rejects_an_analysis_without_responses():
    class Summary(AnovaAnalysis):
        name: ClassVar[str] = "summary_only"

        def run(self, table, params=None):
            return {"mean": float(table["y1"].mean())}

    _fails("responses", "summary_only", check_analysis, Summary)


# ---------------------------------------------------------------------------------------------
# the registry


@dataclass
class _Dist:
    name: str
    version: str


class _EntryPoint:
    def __init__(self, name: str, value: str, dist: _Dist, obj: Any = None,
                 error: Exception | None = None):
        self.name, self.value, self.dist = name, value, dist
        self._obj, self._error = obj, error

    def load(self):
        if self._error is not None:
            raise self._error
        return self._obj


def _fake_entry_points(monkeypatch, group: str, eps: list[_EntryPoint]) -> None:
    def entry_points(group=None, **_):
        return list(eps) if group == want else []

    want = group
    monkeypatch.setattr(plugins.md, "entry_points", entry_points)


def test_registry_warns_on_a_broken_entry_point_and_skips_it(monkeypatch):
    group = plugins.GROUPS["labtests"]
    _fake_entry_points(monkeypatch, group, [
        _EntryPoint("ucs", "rocklab.labtests.ucs:UCSTest", _Dist("rocklab", "0.1.0"), UCSTest),
        _EntryPoint("point_load", "rocklab_broken.test:PointLoadTest",
                    _Dist("rocklab-broken", "0.3.1"), error=ImportError("No module named 'scipyy'")),
    ])
    registry = plugins.Registry(group, "lab test")
    with pytest.warns(plugins.PluginWarning) as record:
        names = registry.names()
    assert names == ["ucs"]
    msg = str(record[0].message)
    assert "point_load" in msg and "rocklab-broken" in msg and "scipyy" in msg


def test_registry_refuses_one_name_from_two_distributions(monkeypatch):
    group = plugins.GROUPS["contact_models"]
    _fake_entry_points(monkeypatch, group, [
        _EntryPoint("parallel_bond", "rocklab.contact.parallel_bond:MODEL",
                    _Dist("rocklab", "0.1.0"), object()),
        _EntryPoint("parallel_bond", "rocklab_fastbond:MODEL",
                    _Dist("rocklab-fastbond", "2.0.0"), object()),
    ])
    registry = plugins.Registry(group, "contact model")
    with pytest.raises(plugins.PluginConflictError) as err:
        registry.names()
    msg = str(err.value)
    assert "'parallel_bond'" in msg
    assert "rocklab 0.1.0" in msg and "rocklab-fastbond 2.0.0" in msg


def test_registry_ignores_the_same_distribution_seen_twice(monkeypatch):
    group = plugins.GROUPS["labtests"]
    ep = _EntryPoint("ucs", "rocklab.labtests.ucs:UCSTest", _Dist("rocklab", "0.1.0"), UCSTest)
    _fake_entry_points(monkeypatch, group, [ep, ep])
    assert plugins.Registry(group, "lab test").names() == ["ucs"]


@pytest.mark.parametrize("kind", list(plugins.REGISTRIES))
def test_registry_info_on_an_unknown_name_lists_the_available_ones(kind):
    registry = plugins.REGISTRIES[kind]
    with pytest.raises(plugins.UnknownPluginError) as err:
        registry.info("no_such_plugin")
    msg = str(err.value)
    assert "'no_such_plugin'" in msg and registry.kind in msg
    assert "available: " + ", ".join(registry.names()) in msg
    assert isinstance(err.value, KeyError)
