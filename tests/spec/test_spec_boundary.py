"""The spec boundary (issue 15): non-finite, absurd and mistyped values, alias bombs, lines."""
from __future__ import annotations

import time

import pytest

from rocklab.spec import loader
from rocklab.spec.loader import SpecError, load_yaml
from rocklab.spec.models import MAX_PARTICLES, load_material_spec, load_run_spec

def _error(write_spec, text) -> SpecError:
    with pytest.raises(SpecError) as exc:
        load_run_spec(write_spec(text))
    return exc.value


def _line_of(text: str, needle: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), start=1) if needle in ln)


@pytest.mark.parametrize("old,new,field", [
    ("emod_gpa: 17.5", "emod_gpa: .inf", "material.emod_gpa"),
    ("pb_radius_multiplier: 1.0", "pb_radius_multiplier: .inf", "material.pb_radius_multiplier"),
    ("friction: 0.5", "friction: .inf", "material.friction"),
    ("friction: 0.5", "friction: .nan", "material.friction"),
    ("length_mm: 20", "length_mm: .inf", "specimens.rect.length_mm"),
    ("diameter_mm: 12}", "diameter_mm: 12, density_kg_m3: -.inf}", "specimens.disk.density_kg_m3"),
])
def test_non_finite_numbers_are_refused_with_line_and_field(
        old, new, field, base_spec, write_spec):
    text = base_spec.replace(old, new)
    err = _error(write_spec, text)
    assert err.path == field
    assert err.line == _line_of(text, new.split(":")[0] + ":" + new.split(":")[1][:3])
    assert "finite" in err.message and "got" in err.message


def test_non_finite_in_a_list_and_in_run_options(base_spec, write_spec):
    text = base_spec + "  - {test: triaxial, specimen: rect, confining_mpa: [5, .inf]}\n" \
                  "run: {fixed_timestep_s: .inf}\n"
    err = _error(write_spec, text)
    paths = [i.path for i in err.issues]
    assert paths == ["tests[2].confining_mpa[1]", "run.fixed_timestep_s"]
    assert err.issues[1].line == len(text.splitlines())


def test_true_is_not_read_as_a_number(base_spec, write_spec):
    err = _error(write_spec, base_spec.replace("emod_gpa: 17.5", "emod_gpa: true"))
    assert err.path == "material.emod_gpa" and err.line == 8
    assert "not true/false" in err.message and "True" in err.message


def test_bools_stay_allowed_where_a_bool_is_meant(base_spec, write_spec):
    spec = load_run_spec(write_spec(base_spec))
    assert spec.material.emod_gpa == 17.5  # the check does not disturb good specs


def test_seed_must_fit_int64(base_spec, write_spec):
    err = _error(write_spec, base_spec + "run: {seed: 100000000000000000000}\n")
    assert err.path == "run.seed" and "64-bit" in err.message
    err = _error(write_spec, base_spec + f"run: {{seed: {2**63}}}\n")
    assert err.path == "run.seed"
    top = load_run_spec(write_spec(base_spec + f"run: {{seed: {2**63 - 1}}}\n"))
    assert top.run.seed == 2**63 - 1


def test_absurd_specimen_size_is_refused_before_packing(base_spec, write_spec):
    # beyond any lab specimen (10 m): refused by its bound, before any arithmetic on it
    err = _error(write_spec, base_spec.replace("length_mm: 20", "length_mm: 1.0e9"))
    assert err.path == "specimens.rect.length_mm" and err.line == 4
    assert err.message == "must be <= 10000 (got 1000000000.0)"
    # within the bound but too many particles: refused by the particle count
    err = _error(write_spec, base_spec.replace("length_mm: 20, width_mm: 10",
                                        "length_mm: 9000, width_mm: 9000"))
    assert err.path == "specimens.rect.length_mm" and err.line == 4
    assert str(MAX_PARTICLES) in err.message and "9000" in err.message


def test_unknown_specimen_is_reported_at_its_own_line(base_spec, write_spec):
    text = base_spec.replace("    specimen: disk\n", "    specimen: diskx\n")
    err = _error(write_spec, text)
    assert err.path == "tests[1].brazilian.specimen"
    assert err.line == _line_of(text, "specimen: diskx")
    assert "unknown specimen 'diskx'" in err.message


def test_alias_bomb_is_refused_quickly(write_spec):
    bomb = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for k in "bcdefghi":
        prev = chr(ord(k) - 1)
        bomb.append(f"{k}: &{k} [*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev}]")
    p = write_spec("\n".join(bomb) + "\n")
    assert p.stat().st_size < 600
    t0 = time.perf_counter()
    with pytest.raises(SpecError) as exc:
        load_yaml(p)
    assert time.perf_counter() - t0 < 5
    assert "alias" in str(exc.value) and str(loader.MAX_NODES) in str(exc.value)


def test_oversized_file_is_refused(monkeypatch, write_spec):
    monkeypatch.setattr(loader, "MAX_FILE_BYTES", 100)
    p = write_spec("a: " + "x" * 200 + "\n")
    with pytest.raises(SpecError) as exc:
        load_yaml(p)
    assert "at most 100 bytes" in str(exc.value) and str(p) in str(exc.value)


@pytest.mark.slow
def test_deep_nesting_is_a_spec_error(write_spec):
    p = write_spec("a: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(SpecError):
        load_yaml(p)


def test_material_spec_errors_carry_file_line_and_field(base_spec, write_spec):
    p = write_spec(base_spec.replace("kratio: 2.1\n  pb_emod", "kratio: -2\n  pb_emod"), "m.yaml")
    with pytest.raises(SpecError) as exc:
        load_material_spec(p, "parallel_bond")
    assert str(exc.value).startswith(f"{p}:9: material.kratio: ")
    none = write_spec("name: x\n", "none.yaml")
    with pytest.raises(SpecError) as exc:
        load_material_spec(none, "parallel_bond")
    assert exc.value.path == "material" and exc.value.line == 1
    other = write_spec("material: {model: linear}\n", "lin.yaml")
    with pytest.raises(SpecError) as exc:
        load_material_spec(other, "parallel_bond")
    assert exc.value.path == "material.model" and "'linear'" in exc.value.message
    good = load_material_spec(write_spec(base_spec, "ok.yaml"), "parallel_bond")
    assert good["emod_gpa"] == 17.5 and "model" not in good


# ---- issue 29: values that overflow in SI units are refused at the boundary -----------------
def _material_of(name: str) -> dict:
    from rocklab import plugins
    from rocklab.testing import SMOKE_MATERIAL

    model = plugins.contact_models.get(name)
    values = {k: v for k, v in SMOKE_MATERIAL.items() if k in model.Params.model_fields}
    values.update(getattr(model, "conformance_params", None) or {})
    return {"model": name, **values}


def _unit_fields():
    """(model, field) of every registered contact model's field named in a unit that grows in
    SI (GPa, MPa, kPa, kN): those a huge value overflows."""
    from rocklab import plugins

    out = []
    for name in plugins.contact_models.names():
        for field in _material_of(name):
            if field.endswith(("_gpa", "_mpa", "_kpa", "_kn")):
                out.append((name, field))
    return out


@pytest.mark.parametrize("model,field", _unit_fields())
def test_a_value_overflowing_in_si_units_is_a_spec_error_naming_the_field(
        model, field, base_spec, write_spec):
    from rocklab.spec.loader import dump_yaml

    base = load_yaml(write_spec(base_spec))[0]
    base["material"] = {**_material_of(model), field: 1e300}
    text = dump_yaml(base)
    err = _error(write_spec, text)
    issue = next(i for i in err.issues if i.path.endswith(field))
    assert issue.path == f"material.{model}.{field}"
    assert issue.line == _line_of(text, f"{field}:")


def test_every_contact_model_derives_from_the_shared_material_base():
    from rocklab import plugins
    from rocklab.contact.law import MaterialParams

    for name in plugins.contact_models.names():
        assert issubclass(plugins.contact_models.get(name).Params, MaterialParams), name


def test_the_material_base_refuses_an_si_overflow_without_a_bound():
    import pydantic

    from rocklab.contact.law import MaterialParams, si_problem

    class Toy(MaterialParams):
        stiffness_gpa: float
        size_mm: float = 1.0
        ratio: float = 1.0

    assert Toy(stiffness_gpa=1e299).stiffness_gpa == 1e299
    with pytest.raises(pydantic.ValidationError) as exc:
        Toy(stiffness_gpa=1e300)
    assert exc.value.errors()[0]["loc"] == ("stiffness_gpa",)
    assert "SI units" in str(exc.value)
    assert Toy(stiffness_gpa=1.0, ratio=1e300).ratio == 1e300  # no unit, nothing to convert
    assert si_problem("emod_gpa", 1e300) and not si_problem("emod_gpa", 17.5)


def test_a_third_party_material_not_on_the_base_is_checked_by_the_spec(
        monkeypatch, base_spec, write_spec):
    from pydantic import BaseModel, ConfigDict

    from rocklab import plugins
    from rocklab.contact.linear import MODEL

    class LooseParams(BaseModel):
        model_config = ConfigDict(extra="forbid", frozen=True)
        emod_gpa: float
        kratio: float
        friction: float

    class Loose(type(MODEL)):
        name = "loose"
        Params = LooseParams

    real_get, real_names = plugins.contact_models.get, plugins.contact_models.names
    monkeypatch.setattr(plugins.contact_models, "get",
                        lambda n: Loose() if n == "loose" else real_get(n))
    monkeypatch.setattr(plugins.contact_models, "names", lambda: [*real_names(), "loose"])
    text = base_spec.split("material:")[0] + ("material: {model: loose, emod_gpa: 1.0e+300, "
                                         "kratio: 2, friction: 0.5}\n"
                                         "tests:\n  - {test: ucs, specimen: rect}\n")
    err = _error(write_spec, text)
    assert "material.loose.emod_gpa" in str(err) and "SI units" in str(err)


def test_a_study_file_given_as_a_run_spec_says_so():
    from pathlib import Path

    study = Path(__file__).resolve().parents[2] / "specs" / "study_smoke.yaml"
    with pytest.raises(SpecError) as exc:
        load_run_spec(study)
    assert len(exc.value.issues) == 1
    assert "this is a study file" in str(exc.value) and "rocklab study run" in str(exc.value)
