"""Tests of rocklab.spec.loader: YAML with line numbers, pydantic errors as file:line: path messages."""
from __future__ import annotations

import math
import textwrap
from pathlib import Path
from typing import Annotated, Literal, Optional, Union

import pytest
from pydantic import BaseModel, ConfigDict, Field

from rocklab.spec.loader import LineMap, SpecError, dump_yaml, format_path, load_spec, load_yaml, validate


# ---- small models of a spec -----------------------------------------------------------------
class UCS(BaseModel):
    model_config = ConfigDict(extra="forbid")
    test: Literal["ucs"]
    strain_rate_1_s: float = Field(gt=0)


class Brazilian(BaseModel):
    model_config = ConfigDict(extra="forbid")
    test: Literal["brazilian"]
    platen_velocity_m_s: float = Field(gt=0)
    diameter_m: float = Field(gt=0)


class Specimen(BaseModel):
    model_config = ConfigDict(extra="forbid")
    width_m: float = Field(gt=0)
    height_m: float = Field(gt=0)
    seed: int = 0


class Study(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    specimen: Specimen
    tests: list[Annotated[Union[UCS, Brazilian], Field(discriminator="test")]]
    note: Optional[str] = None


GOOD = """\
# a study
name: demo
specimen:
  width_m: 0.04
  height_m: 0.08
tests:
  - test: ucs
    strain_rate_1_s: 0.02
  - test: brazilian
    platen_velocity_m_s: 0.1
    diameter_m: 0.04
"""


def write(tmp_path: Path, text: str, name: str = "specs/x.yaml") -> str:
    """Write ``text`` under tmp_path and return the relative name (cwd is tmp_path)."""
    p = tmp_path / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(textwrap.dedent(text))
    return name


@pytest.fixture(autouse=True)
def _cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)


def spec_error(model, name) -> SpecError:
    with pytest.raises(SpecError) as info:
        load_spec(model, name)
    return info.value


# ---- load_yaml ------------------------------------------------------------------------------
def test_load_yaml_returns_plain_data_and_lines(tmp_path):
    name = write(tmp_path, GOOD)
    data, lines = load_yaml(name)
    assert data["specimen"] == {"width_m": 0.04, "height_m": 0.08}
    assert type(data) is dict and type(data["tests"]) is list and type(data["tests"][0]) is dict
    assert type(data["specimen"]["width_m"]) is float and type(data["name"]) is str
    assert lines.get(("name",)) == 2
    assert lines.get(("specimen", "height_m")) == 5
    assert lines.get(("tests", 1)) == 9
    assert lines.get(("tests", 1, "platen_velocity_m_s")) == 10
    assert isinstance(lines, LineMap)


def test_yaml_1_2_scalars(tmp_path):
    name = write(tmp_path, "kn: 1e9\nflag: no\ncount: 1_000\n")
    data, _ = load_yaml(name)
    assert data["kn"] == 1e9 and type(data["kn"]) is float
    assert data["flag"] == "no"


def test_validate_success(tmp_path):
    name = write(tmp_path, GOOD)
    study = load_spec(Study, name)
    assert isinstance(study.tests[1], Brazilian)
    assert study.tests[1].platen_velocity_m_s == 0.1


def test_nearest_line_skips_union_tags():
    lines = LineMap({(): 1, ("tests",): 3, ("tests", 1): 7, ("tests", 1, "v"): 8})
    assert lines.nearest(("tests", 1, "brazilian", "v")) == 8
    assert lines.nearest(("tests", 1, "brazilian", "missing_key")) == 7
    assert lines.nearest(("nope",)) == 1


def test_format_path():
    assert format_path(("tests", 1, "brazilian", "platen_velocity_m_s")) == "tests[1].brazilian.platen_velocity_m_s"
    assert format_path(("a", 0, 2, "b")) == "a[0][2].b"
    assert format_path(()) == ""


# ---- validation errors ----------------------------------------------------------------------
def test_bound_error_names_file_line_path_and_value(tmp_path):
    name = write(tmp_path, GOOD.replace("platen_velocity_m_s: 0.1", "platen_velocity_m_s: -0.1"))
    err = spec_error(Study, name)
    assert str(err) == "specs/x.yaml:10: tests[1].brazilian.platen_velocity_m_s: must be > 0 (got -0.1)"
    assert (err.file, err.line, err.path) == ("specs/x.yaml", 10, "tests[1].brazilian.platen_velocity_m_s")
    assert err.message == "must be > 0 (got -0.1)"
    assert err.issues[0].value == -0.1


def test_several_errors_are_all_listed_one_per_line(tmp_path):
    text = GOOD.replace("height_m: 0.08", "height_m: -1").replace("platen_velocity_m_s: 0.1", "platen_velocity_m_s: 0")
    text = text.replace("strain_rate_1_s: 0.02", "strain_rate_1_s: fast")
    err = spec_error(Study, write(tmp_path, text))
    assert str(err).splitlines() == [
        "specs/x.yaml:5: specimen.height_m: must be > 0 (got -1)",
        "specs/x.yaml:8: tests[0].ucs.strain_rate_1_s: must be a number (got 'fast')",
        "specs/x.yaml:10: tests[1].brazilian.platen_velocity_m_s: must be > 0 (got 0)",
    ]
    assert len(err.issues) == 3
    assert err.line == 5  # the first issue


def test_unknown_key(tmp_path):
    text = GOOD.replace("    diameter_m: 0.04\n", "    diameter_m: 0.04\n    foo: 1\n")
    err = spec_error(Study, write(tmp_path, text))
    assert str(err) == "specs/x.yaml:12: tests[1].brazilian: unknown key 'foo'"


def test_unknown_key_suggests_close_match(tmp_path):
    text = GOOD.replace("platen_velocity_m_s", "platen_velocty_m_s")
    err = spec_error(Study, write(tmp_path, text))
    lines = str(err).splitlines()
    assert "specs/x.yaml:10: tests[1].brazilian: unknown key 'platen_velocty_m_s' (did you mean 'platen_velocity_m_s'?)" in lines
    assert "specs/x.yaml:9: tests[1].brazilian.platen_velocity_m_s: missing required key" in lines


def test_unknown_top_level_key(tmp_path):
    err = spec_error(Study, write(tmp_path, GOOD + "colour: red\n"))
    assert str(err) == "specs/x.yaml:12: unknown key 'colour'"
    assert err.path == ""


def test_missing_key_points_at_its_parent(tmp_path):
    text = GOOD.replace("  width_m: 0.04\n", "")
    err = spec_error(Study, write(tmp_path, text))
    assert str(err) == "specs/x.yaml:3: specimen.width_m: missing required key"


def test_unknown_discriminator_value(tmp_path):
    text = GOOD.replace("test: brazilian", "test: shear")
    err = spec_error(Study, write(tmp_path, text))
    assert str(err) == "specs/x.yaml:9: tests[1].test: unknown value 'shear'; expected one of 'ucs', 'brazilian'"


def test_missing_discriminator(tmp_path):
    text = GOOD.replace("  - test: ucs\n    strain_rate_1_s", "  - strain_rate_1_s")
    err = spec_error(Study, write(tmp_path, text))
    assert str(err).startswith("specs/x.yaml:7: tests[0]: missing required key 'test'")


def test_wrong_container_type(tmp_path):
    err = spec_error(Study, write(tmp_path, GOOD.replace("name: demo", "name: [a, b]")))
    assert str(err) == "specs/x.yaml:2: name: must be a string (got a list)"


def test_validate_without_linemap_has_no_line():
    with pytest.raises(SpecError) as info:
        validate(Specimen, {"width_m": 1, "height_m": -2}, "inline")
    assert str(info.value) == "inline: height_m: must be > 0 (got -2)"


def test_validate_plain_types_through_typeadapter():
    assert validate(list[int], [1, 2], "x.yaml") == [1, 2]
    with pytest.raises(SpecError, match=r"x\.yaml: \[1\]: must be an integer \(got 'a'\)"):
        validate(list[int], [1, "a"], "x.yaml")


# ---- file problems --------------------------------------------------------------------------
def test_missing_file():
    with pytest.raises(SpecError) as info:
        load_yaml("specs/nope.yaml")
    assert str(info.value) == "specs/nope.yaml: file not found"
    assert info.value.file == "specs/nope.yaml" and info.value.line is None


def test_malformed_yaml_reports_line(tmp_path):
    name = write(tmp_path, "name: demo\ntests: [1, 2\nother: 3\n")
    with pytest.raises(SpecError) as info:
        load_yaml(name)
    err = info.value
    assert err.file == "specs/x.yaml"
    assert err.line == 3
    assert str(err).startswith("specs/x.yaml:3: invalid YAML")


def test_bad_indentation_reports_line(tmp_path):
    name = write(tmp_path, "a:\n  b: 1\n c: 2\n")
    with pytest.raises(SpecError) as info:
        load_yaml(name)
    assert info.value.line == 3


def test_duplicate_key_is_an_error(tmp_path):
    name = write(tmp_path, "name: a\nrock: b\nname: c\n")
    with pytest.raises(SpecError) as info:
        load_yaml(name)
    assert info.value.line == 3 and "specs/x.yaml:3:" in str(info.value)


def test_explicit_tags_are_refused(tmp_path):
    name = write(tmp_path, "name: demo\nobj: !!python/object:os.system ls\n")
    with pytest.raises(SpecError, match=r"specs/x\.yaml:2: obj: unsupported YAML tag"):
        load_yaml(name)


def test_empty_file_is_none(tmp_path):
    data, lines = load_yaml(write(tmp_path, "# nothing\n"))
    assert data is None
    with pytest.raises(SpecError, match="must be a mapping"):
        validate(Study, data, "specs/x.yaml", lines)


# ---- dumping --------------------------------------------------------------------------------
def test_dump_yaml_round_trips_exactly(tmp_path):
    data = {
        "zeta": 1,
        "alpha": [0.1, 1e-05, 1e16, 2.0 / 3.0, -0.0, 1e9],
        "strings": ["no", "1e9", "null", "yes", "", "a: b"],
        "nested": {"b": None, "a": True, "list": [{"x": 1.5}]},
        "tuple": (1, 2),
    }
    text = dump_yaml(data)
    assert text.index("zeta") < text.index("alpha")  # order kept, not sorted
    assert "{" not in text.split("strings")[0]  # block style
    p = tmp_path / "out.yaml"
    p.write_text(text)
    back, _ = load_yaml(p)
    expected = dict(data, tuple=[1, 2])
    assert back == expected
    assert math.copysign(1.0, back["alpha"][4]) == -1.0
    assert all(type(v) is float for v in back["alpha"])


def test_dump_yaml_numpy_values():
    np = pytest.importorskip("numpy")
    text = dump_yaml({"a": np.float64(0.25), "b": np.arange(3), "c": np.int64(4)})
    assert text == "a: 0.25\nb:\n- 0\n- 1\n- 2\nc: 4\n"
