"""Property-based fuzzing of what users type: run specs, study specs, data sets, analysis tables
and command-line options (issues 15 and 33).

Every generated input is either accepted or refused with a SpecError / DatasetError / exit 2
that names where the problem is; nothing else (no traceback, no other exception). No engine
run; the whole module takes well under a minute.

The examples come from the hypothesis profile of ``tests/conftest.py``: ``ci`` (derandomized,
the same draw on every machine for the pinned hypothesis version) unless ``--hypothesis-profile
explore`` asks for ten times as many random ones. Every counterexample found is pinned below as
an ``@example``, and the bool-as-number class is checked exhaustively, leaf by leaf.
"""
from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import pytest
from unittest import mock

from hypothesis import example, given
from hypothesis import strategies as st

from rocklab.cli import app
from rocklab.data.dataset import DatasetError, load_dataset
from rocklab.spec.loader import SpecError, dump_yaml, load_yaml
from rocklab.spec.models import load_run_spec

RUN = {
    "schema_version": 1,
    "name": "fuzz",
    "specimens": {"rect": {"shape": "rectangle", "length_mm": 20.0, "width_mm": 10.0},
                  "disk": {"shape": "disk", "diameter_mm": 12.0}},
    "material": {"model": "parallel_bond", "emod_gpa": 17.5, "kratio": 2.1, "pb_emod_gpa": 10.5,
                 "pb_kratio": 2.1, "pb_tensile_mpa": 85.0, "strength_ratio": 0.8,
                 "friction": 0.5, "pb_friction_angle_deg": 45.0, "pb_radius_multiplier": 1.0},
    "tests": [{"test": "ucs", "specimen": "rect"},
              {"test": "triaxial", "specimen": "rect", "confining_mpa": [5.0, 10.0]},
              {"test": "brazilian", "specimen": "disk"}],
    "run": {"damping": 0.7, "seed": 1, "fixed_timestep_s": 0.0},
}

DATASET = {
    "name": "fuzz-rock", "rock": "dolomite", "source": "synthetic",
    "properties": {"ucs_mpa": 150.0, "tensile_strength_mpa": 8.0, "young_gpa": 24.0,
                   "poisson": 0.24},
    "specimens": [{"id": "U1", "test": "ucs", "length_mm": 80.0, "width_mm": 40.0,
                   "peak_stress_mpa": 150.0},
                  {"id": "T1", "test": "triaxial", "confining_mpa": 10.0, "peak_stress_mpa": 250.0}],
}

BAD_VALUES = st.one_of(
    st.sampled_from([math.inf, -math.inf, math.nan, True, False, None, "", "abc", "1e3", [], {},
                     [1.0], {"x": 1}, 2**64, -(2**64), 10**30, 1e300, -1.0, 0, -1, 1e-300]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.text(max_size=8),
)


def _leaves(data, loc=()):
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, loc + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _leaves(v, loc + (i,))
    else:
        yield loc


def _set(data, loc, value):
    out = copy.deepcopy(data)
    cur = out
    for el in loc[:-1]:
        cur = cur[el]
    cur[loc[-1]] = value
    return out


def _write(text: str, name: str = "spec.yaml") -> Path:
    folder = Path(tempfile.mkdtemp(prefix="rocklab-fuzz-"))
    p = folder / name
    p.write_text(text)
    return p


def _non_number(v) -> bool:
    return isinstance(v, bool) or (isinstance(v, float) and not math.isfinite(v)) or \
        (isinstance(v, int) and abs(v) > 2**63 - 1)


RUN_LEAVES = [loc for loc in _leaves(RUN) if loc[-1] not in ("test", "model", "shape")]


@pytest.mark.slow
@given(loc=st.sampled_from(RUN_LEAVES), value=BAD_VALUES)
# found on a fresh clone (issue 33): a bool specimen size was read as 1 mm, then blamed on the size
@example(loc=("specimens", "rect", "length_mm"), value=True)
@example(loc=("specimens", "rect", "width_mm"), value=True)
@example(loc=("specimens", "disk", "diameter_mm"), value=True)
# found by the explore profile (issue 33): a size of 1e300 mm overflowed (** 2) into a traceback
@example(loc=("specimens", "disk", "diameter_mm"), value=1e300)
@example(loc=("specimens", "rect", "length_mm"), value=1e300)
def test_a_bad_value_anywhere_in_a_run_spec_is_a_located_spec_error(loc, value):
    p = _write(dump_yaml(_set(RUN, loc, value)))
    try:
        load_run_spec(p)
    except SpecError as exc:
        for issue in exc.issues:
            assert issue.file == str(p) and issue.line is not None and issue.path, issue
        if _non_number(value) and isinstance(RUN_from(loc), (int, float)):
            from rocklab.spec.loader import format_path

            assert any(i.path.replace(".ucs", "").replace(".triaxial", "")
                       .replace(".brazilian", "").replace(".parallel_bond", "")
                       == format_path(loc) for i in exc.issues), (loc, value, str(exc))
    else:
        assert not _non_number(value) or not isinstance(RUN_from(loc), (int, float)), (loc, value)


def RUN_from(loc):
    cur = RUN
    for el in loc:
        cur = cur[el]
    return cur


@pytest.mark.slow
@given(loc=st.sampled_from(RUN_LEAVES), key=st.text(min_size=1, max_size=12))
# found by the explore profile (issue 33): dump_yaml wrote NEL raw, read back as a space
@example(loc=("schema_version",), key="\x85")
@example(loc=("run", "seed"), key="a\u2028b")
def test_an_unknown_key_is_named(loc, key):
    parent = RUN_from(loc[:-1])
    if not isinstance(parent, dict) or key in parent:
        return
    data = copy.deepcopy(RUN)
    cur = data
    for el in loc[:-1]:
        cur = cur[el]
    cur[key] = 1.0
    p = _write(dump_yaml(data))
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    assert any(repr(key) in i.message and i.line is not None for i in exc.value.issues), str(exc.value)


@given(text=st.text(max_size=300))
def test_any_text_is_yaml_or_a_spec_error(text):
    p = _write(text)
    try:
        load_yaml(p)
    except SpecError as exc:
        assert exc.file == str(p)


@given(text=st.text(alphabet=st.sampled_from(list("ab:-[]{}&*!|>'\"#\n ,.0123456789")),
                    max_size=200))
def test_yaml_punctuation_soup_is_yaml_or_a_spec_error(text):
    p = _write(text)
    try:
        data, _ = load_yaml(p)
    except SpecError:
        return
    try:  # whatever it parsed to, a run spec of it is valid or a SpecError
        load_run_spec(p)
    except SpecError:
        pass


DS_LEAVES = list(_leaves(DATASET))


@given(loc=st.sampled_from(DS_LEAVES), value=BAD_VALUES)
def test_a_bad_value_in_a_data_set_is_a_located_dataset_error(loc, value):
    p = _write(dump_yaml(_set(DATASET, loc, value)), "dataset.yaml")
    try:
        load_dataset(p.parent)
    except DatasetError as exc:
        assert str(p) in str(exc)
        assert exc.line is not None or exc.field is not None or exc.file is not None


CELL = st.one_of(st.sampled_from(["", "nan", "inf", "-inf", "x", "1e400", "0", "-1", "1,5"]),
                 st.floats(allow_nan=True, allow_infinity=True).map(repr))


@given(cells=st.lists(st.tuples(CELL, CELL), min_size=0, max_size=6),
       header=st.sampled_from(["axial_strain,axial_stress_mpa",
                               "axial_strain,axial_stress_mpa,lateral_strain",
                               "axial_strain,axial_strain", "strain,stress", ""]))
def test_a_bad_curve_is_a_dataset_error(cells, header):
    data = copy.deepcopy(DATASET)
    data["specimens"][0]["curve"] = "u1.csv"
    p = _write(dump_yaml(data), "dataset.yaml")
    (p.parent / "u1.csv").write_text(header + "\n" + "\n".join(f"{a},{b}" for a, b in cells) + "\n")
    try:
        load_dataset(p.parent)
    except DatasetError as exc:
        assert "u1.csv" in str(exc) or str(p) in str(exc)


NUM = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32),
                st.sampled_from([0.0, 1.0, 1.0, 2.0]))


@given(rows=st.lists(st.tuples(st.sampled_from([1, 2, 3]), st.sampled_from([1, 2]), NUM),
                     min_size=0, max_size=12),
       cmd=st.sampled_from(["anova", "regression"]),
       header=st.sampled_from(["a,b,y", "a,b,a", "a,b,y"]))
def test_analyze_on_any_table_exits_0_or_2_without_traceback(rows, cmd, header, cli):
    p = _write(header + "\n" + "".join(f"{a},{b},{y!r}\n" for a, b, y in rows), "t.csv")
    args = ["analyze", cmd, str(p), "--factors", "a,b"]
    if header == "a,b,y":
        args += ["--responses", "y"]
    res = cli.invoke(app, args)
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code in (0, 2), res.output
    if res.exit_code == 2:
        assert str(p) in res.stderr and "Traceback" not in res.output


# ---- bools where numbers are meant: every numeric leaf, exhaustively (issue 33) -------------
STUDY = {
    "schema_version": 1, "name": "fuzz-study",
    "base": copy.deepcopy(RUN),
    "design": {"kind": "full_factorial",
               "factors": {"pb_tensile_mpa": [45.0, 85.0], "emod_gpa": [10.0, 25.0]}},
    "replicates": 1,
    "responses": ["ucs_mpa"],
    "options": {"retries": 1, "hdf5": False},
}


def _numeric_leaves(data):
    out = []
    for loc in _leaves(data):
        cur = data
        for el in loc:
            cur = cur[el]
        if isinstance(cur, (int, float)) and not isinstance(cur, bool):
            out.append(loc)
    return out


def _spec_path(text_path) -> str:
    """A SpecIssue path without the discriminated unions' tags (``tests[0].ucs.x``)."""
    return (text_path.replace(".ucs", "").replace(".triaxial", "").replace(".brazilian", "")
            .replace(".parallel_bond", ""))


@pytest.mark.parametrize("flag", [True, False])
@pytest.mark.parametrize("loc", _numeric_leaves(RUN), ids=lambda loc: ".".join(map(str, loc)))
def test_a_bool_for_any_number_of_a_run_spec_names_that_field(loc, flag):
    from rocklab.spec.loader import format_path

    p = _write(dump_yaml(_set(RUN, loc, flag)))
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    assert [_spec_path(i.path) for i in exc.value.issues] == [format_path(loc)], str(exc.value)
    assert f"(got {flag!r})" in str(exc.value), str(exc.value)  # says what was given


@pytest.mark.parametrize("loc", _numeric_leaves(STUDY), ids=lambda loc: ".".join(map(str, loc)))
def test_a_bool_for_any_number_of_a_study_names_that_field(loc):
    from rocklab.spec.loader import format_path
    from rocklab.study.spec import load_study

    p = _write(dump_yaml(_set(STUDY, loc, True)), "study.yaml")
    with pytest.raises(SpecError) as exc:
        load_study(p)
    assert format_path(loc) in {_spec_path(i.path) for i in exc.value.issues} or \
        format_path(loc[1:]) in {_spec_path(i.path) for i in exc.value.issues}, str(exc.value)
    assert "(got True)" in str(exc.value), str(exc.value)


def test_the_study_template_itself_loads():
    from rocklab.study.spec import load_study

    load_study(_write(dump_yaml(STUDY), "study.yaml"))  # the fuzzed values start from a valid study


@pytest.mark.parametrize("loc", _numeric_leaves(DATASET), ids=lambda loc: ".".join(map(str, loc)))
def test_a_bool_for_any_number_of_a_data_set_is_refused_at_that_field(loc):
    p = _write(dump_yaml(_set(DATASET, loc, True)), "dataset.yaml")
    with pytest.raises(DatasetError) as exc:
        load_dataset(p.parent)
    assert str(loc[-1]) in str(exc.value) and "number" in str(exc.value), str(exc.value)


# ---- study specs --------------------------------------------------------------------------
STUDY_LEAVES = [loc for loc in _leaves(STUDY) if loc[-1] not in ("test", "model", "shape", "kind")]


@given(loc=st.sampled_from(STUDY_LEAVES), value=BAD_VALUES)
def test_a_bad_value_anywhere_in_a_study_is_a_located_spec_error(loc, value):
    from rocklab.study.spec import load_study

    p = _write(dump_yaml(_set(STUDY, loc, value)), "study.yaml")
    try:
        load_study(p)
    except SpecError as exc:
        for issue in exc.issues:
            assert issue.file and issue.path is not None, issue
        assert str(p) in str(exc) or "<inline>" in str(exc) or exc.issues, str(exc)


# ---- command-line options ------------------------------------------------------------------
class _Accepted(Exception):
    """Raised where a command would start its real work: every option was accepted."""


def _accept(*args, **kwargs):
    raise _Accepted


OPTION_TEXT = st.one_of(
    st.sampled_from(["true", "false", "nan", "inf", "-inf", "-1", "0", "1e400", "", "x", "3",
                     "0.5", "2.0", "1e-300", str(2**64), "paper", "tiny", "none", "auto"]),
    st.text(max_size=8),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
CALIBRATE_OPTIONS = ["--model", "--seeds", "--fidelity", "--verify", "--max-iterations",
                     "--verify-iterations", "--tolerance", "--workers"]
DIAGNOSE_OPTIONS = ["--fidelity", "--seeds", "--alpha"]
RUN_OPTIONS = ["--workers", "--threads"]


def _invoke_until_work(cli, args, targets):
    with mock.patch.multiple("rocklab.cli.commands", _executor=_accept), \
            mock.patch("rocklab.analysis.diagnosis.diagnose", _accept), \
            mock.patch("rocklab.runner.run_spec", _accept):
        return cli.invoke(app, args)


@given(option=st.sampled_from(CALIBRATE_OPTIONS), value=OPTION_TEXT)
# found by this property (issue 33): --seeds 2**64 overflowed range() into a traceback
@example(option="--seeds", value=str(2**64))
@example(option="--max-iterations", value=str(10**12))
def test_any_calibrate_option_value_is_accepted_or_a_named_refusal(option, value, cli):
    from rocklab.data.reference import barun_dataset_path

    res = _invoke_until_work(cli, ["calibrate", str(barun_dataset_path()), option, value], ())
    _accepted_or_named(res, option)


@given(option=st.sampled_from(DIAGNOSE_OPTIONS), value=OPTION_TEXT)
def test_any_diagnose_option_value_is_accepted_or_a_named_refusal(option, value, cli):
    from rocklab.data.reference import barun_dataset_path

    res = _invoke_until_work(cli, ["diagnose", str(barun_dataset_path()), option, value], ())
    _accepted_or_named(res, option)


@given(option=st.sampled_from(RUN_OPTIONS), value=OPTION_TEXT)
def test_any_run_option_value_is_accepted_or_a_named_refusal(option, value, cli):
    folder = Path(tempfile.mkdtemp(prefix="rocklab-fuzz-"))
    spec = folder / "spec.yaml"
    spec.write_text(dump_yaml(RUN))
    res = _invoke_until_work(cli, ["run", str(spec), "--out", str(folder / "out"), "--quiet",
                                   option, value], ())
    _accepted_or_named(res, option)


def _accepted_or_named(res, option):
    if isinstance(res.exception, _Accepted):
        return
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code == 2, (res.exit_code, res.output)
    assert "Traceback" not in res.output
    assert option in res.output or option.lstrip("-") in res.output, res.output
