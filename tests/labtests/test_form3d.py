"""Specs select 3D by the specimen's shape (issue 31 item 3): ``shape: cylinder`` and ``shape:
disk3d`` under the ``ucs``, ``brazilian`` and ``triaxial`` plugins run the 3D procedures of
rocklab.labtests.ucs3d on the material's 3D form (rocklab.labtests.form3d); errors name the
file, field and value as for a 2D spec."""
from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import pytest

from rocklab.cli import app

MATERIAL = """material:
  model: {model}
  emod_gpa: 20
  kratio: 2
  pb_emod_gpa: 20
  pb_kratio: 2
  pb_tensile_mpa: 30
  strength_ratio: 1.5
  friction: 0.5
  pb_friction_angle_deg: 30
  pb_radius_multiplier: 1
"""

SPEC = """schema_version: 1
name: core3d
specimens:
  core: {{shape: cylinder, diameter_mm: 6, length_mm: 12, installation_gap_ratio: 0.1}}
  disk: {{shape: disk3d, diameter_mm: 8, installation_gap_ratio: 0.1}}
{material}tests:
  - {{test: ucs, specimen: core}}
  - {{test: brazilian, specimen: disk}}
  - {{test: triaxial, specimen: core, confining_mpa: [1, 2]}}
run: {{seed: 1}}
"""


def _spec(tmp_path: Path, text: str, name: str = "spec3d.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _good(tmp_path: Path) -> Path:
    return _spec(tmp_path, SPEC.format(material=MATERIAL.format(model="parallel_bond")))


def _refused(cli, path: Path, *needles: str) -> str:
    """``rocklab run`` refuses the spec at load (exit 2, nothing written)."""
    out = path.parent / "out"
    res = cli.invoke(app, ["run", str(path), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert not (out / "result.h5").exists()
    for needle in needles:
        assert needle in res.stderr, (needle, res.stderr)
    return res.stderr


def test_a_3d_spec_loads_with_its_3d_specimens(tmp_path):
    from rocklab.genesis.specimen3d import Specimen3Spec
    from rocklab.spec.models import load_run_spec

    spec = load_run_spec(_good(tmp_path))
    assert isinstance(spec.specimens["core"], Specimen3Spec)
    assert spec.specimens["core"].sizes_mm() == (6.0, 12.0)
    assert spec.specimens["disk"].sizes_mm() == (8.0, 4.0)  # thickness D/2 by default


def test_a_test_on_the_wrong_3d_shape_is_refused(tmp_path, cli):
    text = SPEC.format(material=MATERIAL.format(model="parallel_bond")).replace(
        "{test: brazilian, specimen: disk}", "{test: brazilian, specimen: core}")
    _refused(cli, _spec(tmp_path, text), "tests[1].brazilian.specimen",
             "needs a disk3d specimen in 3D", "'core' is a cylinder")


def test_a_2d_only_parameter_on_a_3d_specimen_is_refused(tmp_path, cli):
    text = SPEC.format(material=MATERIAL.format(model="parallel_bond")).replace(
        "{test: ucs, specimen: core}", "{test: ucs, specimen: core, loading: adaptive}")
    _refused(cli, _spec(tmp_path, text), "tests[0].ucs.loading",
             "not available on a 3D specimen", "'adaptive'")


def test_a_model_without_a_3d_form_is_refused(tmp_path, cli):
    text = SPEC.format(material="""material:
  model: flat_joint
  emod_gpa: 20
  kratio: 2
  fj_tensile_mpa: 10
  fj_cohesion_mpa: 40
  friction: 0.5
  fj_friction_angle_deg: 30
  fj_radius_multiplier: 1
  fj_elements: 2
""")
    _refused(cli, _spec(tmp_path, text), "material.model", "'flat_joint' has no 3D form",
             "parallel_bond")


def test_2d_and_3d_specimens_in_one_spec_are_refused(tmp_path, cli):
    text = SPEC.format(material=MATERIAL.format(model="parallel_bond")).replace(
        "  disk: {shape: disk3d, diameter_mm: 8, installation_gap_ratio: 0.1}",
        "  disk: {shape: disk, diameter_mm: 8}")
    _refused(cli, _spec(tmp_path, text), "specimens.disk", "one engine")


def test_a_bad_3d_size_names_its_field_without_the_union_tag(tmp_path, cli):
    text = SPEC.format(material=MATERIAL.format(model="parallel_bond")).replace(
        "diameter_mm: 6, length_mm: 12", "diameter_mm: -6, length_mm: 12")
    err = _refused(cli, _spec(tmp_path, text), "specimens.core.diameter_mm", "-6")
    assert "<3d>" not in err and "<2d>" not in err


@pytest.mark.slow
def test_rocklab_run_of_a_3d_spec_is_the_library_procedures_numbers(tmp_path, cli):
    """``rocklab run`` on cylinders and a disk3d: exit 0, summary.json's properties, the
    spheres' z in the result file, and the numbers of run_ucs3 / run_brazilian3 /
    run_triaxial3 on the same specimens, material and seed to the last bit (one path): the run's
    tests and the triaxial's confinements in two workers, the library calls serial here."""
    from rocklab.contact.parallel_bond3d import MODEL as PB3
    from rocklab.genesis.specimen3d import get_specimen3
    from rocklab.labtests.ucs3d import (Triaxial3Params, UCS3Params, run_brazilian3,
                                        run_triaxial3, run_ucs3)
    from rocklab.mechanics import rock_envelope
    from rocklab.runner import control_from_spec
    from rocklab.spec.models import load_run_spec

    path = _good(tmp_path)
    res = cli.invoke(app, ["run", str(path), "--out", str(tmp_path / "out"), "--workers", "2"])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    props = summary["properties"]
    spec = load_run_spec(path)
    material = PB3.material(PB3.Params(**spec.material.model_dump(exclude={"model"})))
    control = control_from_spec(spec)
    core = get_specimen3(spec.specimens["core"])
    ucs = run_ucs3(core, material, UCS3Params(), control, seed=1)
    ts = run_brazilian3(get_specimen3(spec.specimens["disk"]), material, UCS3Params(), control,
                        seed=1)
    tri = run_triaxial3(core, material, Triaxial3Params(confining_mpa=(1.0, 2.0)), control,
                        seed=1)
    assert props["ucs_mpa"] == ucs["ucs_mpa"] and props["young_gpa"] == ucs["young_gpa"]
    assert props["poisson"] == ucs["poisson"]
    assert props["tensile_strength_mpa"] == ts["tensile_strength_mpa"]
    env = rock_envelope(ucs["ucs_mpa"], [1.0, 2.0], tri["sigma1_peak_mpa"], "with_ucs")
    assert props["friction_angle_deg"] == env["friction_angle_deg"]
    assert props["cohesion_mpa"] == env["cohesion_mpa"]
    # a bonded sphere model's nu stays under its 3D ceiling of 1/4 (Zhao et al. 2018)
    assert 0.0 < props["poisson"] < 0.25 and all(math.isfinite(v) for v in props.values())
    with h5py.File(tmp_path / "out" / "result.h5", "r") as f:
        groups = list(f["specimens"])
        assert any("z" in f["specimens"][g] for g in groups)
        params = [json.loads(f["tests"][t]["params"][()]) for t in f["tests"]]
    assert [p["dimension"] for p in params] == [3, 3, 3]
    assert {p["contact_model_3d"] for p in params} == {"parallel_bond3d"}


def test_the_3d_quick_demo_spec_loads():
    from rocklab.spec.models import estimated_particles, load_run_spec

    spec = load_run_spec(Path(__file__).resolve().parents[2] / "specs" / "quick_demo_3d.yaml")
    assert {s.shape for s in spec.specimens.values()} == {"cylinder", "disk3d"}
    # solid volume over the mean sphere's: pi 5^2 20 mm^3 x 0.62 / (4/3 pi 0.399^3) = 3,660
    assert estimated_particles(spec.specimens["core"]) == pytest.approx(3_660, rel=0.01)


def test_a_3d_spec_as_a_calibration_start_is_refused_by_name(tmp_path, cli):
    dataset = Path(__file__).resolve().parents[2] / "rocklab" / "data" / "datasets" / "barun_dolomite"
    res = cli.invoke(app, ["calibrate", str(dataset), "--out",
                           str(tmp_path / "cal"), "--start", str(_good(tmp_path)),
                           "--workers", "1"])
    assert res.exit_code == 2, res.output
    assert "specimens.core.shape" in res.stderr and "a 3D specimen" in res.stderr
    assert not (tmp_path / "cal").exists()
