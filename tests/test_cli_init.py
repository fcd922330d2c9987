"""``rocklab init`` and the first commands a new user meets (issue 29): the data-set template
loads once its placeholders are filled (and names each one left), the run spec loads, nothing
is overwritten without --force; a study file given to ``run`` and a modulus that overflows in SI
units are exit 2 naming what is wrong."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocklab.cli import app
from rocklab.data.dataset import PLACEHOLDER, DatasetError, load_dataset
from rocklab.spec.models import load_run_spec

ROOT = Path(__file__).resolve().parents[1]

#: what a user of the template fills in (Barun dolomite's Table 1, sizes of its Table 3)
FILLED = {
    "rock:": "dolomite", "source:": "my lab, 2026", "density_kg_m3:": "2950",
    "ucs_mpa:": "159.65", "tensile_strength_mpa:": "7.84", "young_gpa:": "24.16",
    "poisson:": "0.238", "friction_angle_deg:": "53.77", "cohesion_mpa:": "21.52",
    "length_mm:": "80", "width_mm:": "40", "confining_mpa:": "10", "diameter_mm:": "40",
    "thickness_mm:": "20", "peak_load_kn:": "9.85",
}


def _fill(text: str, peaks: list[str]) -> str:
    out = []
    for line in text.splitlines():
        if PLACEHOLDER in line and not line.lstrip().startswith("#"):
            key = line.split()[0] if not line.lstrip().startswith("-") else line.split()[1]
            value = peaks.pop(0) if key == "peak_stress_mpa:" else FILLED[key]
            line = line.replace(PLACEHOLDER, value, 1)
        out.append(line)
    return "\n".join(out) + "\n"


def _curve(peak: float) -> str:
    strain = np.linspace(0, 0.008, 9)
    stress = peak * np.sin(np.pi / 2 * strain / 0.008)
    rows = "\n".join(f"{e:.6g},{s:.6g},{-0.25 * e:.6g}" for e, s in zip(strain, stress))
    return "axial_strain,axial_stress_mpa,lateral_strain\n" + rows + "\n"


def test_init_writes_a_template_that_names_its_placeholders_then_loads(tmp_path, cli):
    folder = tmp_path / "My Rock"
    res = cli.invoke(app, ["init", str(folder)])
    assert res.exit_code == 0, res.output
    for name in ("dataset.yaml", "ucs_U1.csv", "spec.yaml"):
        assert (folder / name).is_file() and name in res.output
    manifest = (folder / "dataset.yaml").read_text()
    assert "name: my-rock" in manifest and "rocklab/data/dataset_format.md" in manifest
    for key in ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson",
                "friction_angle_deg", "cohesion_mpa", "length_mm", "diameter_mm",
                "thickness_mm", "confining_mpa", "peak_load_kn", "curve: ucs_U1.csv"):
        assert key in manifest, key
    # the spec loads as written, and is measured against the folder
    spec = load_run_spec(folder / "spec.yaml")
    assert spec.name == "my-rock" and spec.measured.dataset == "."
    assert {t.test for t in spec.tests} == {"ucs", "brazilian", "triaxial"}
    # as written: every placeholder is named, with its line and field
    with pytest.raises(DatasetError) as exc:
        load_dataset(folder)
    text = str(exc.value)
    lines = manifest.splitlines()
    for field, needle in (("properties.ucs_mpa", "ucs_mpa:"), ("specimens[0].length_mm", "length_mm:"),
                          ("specimens[2].peak_load_kn", "peak_load_kn:"), ("rock", "rock:")):
        line = next(i for i, ln in enumerate(lines, 1) if ln.lstrip().startswith(needle))
        assert f"dataset.yaml:{line}: {field}: still the placeholder {PLACEHOLDER}" in text, text
    assert text.count(PLACEHOLDER) == manifest.count(f": {PLACEHOLDER}")
    # the manifest filled in: the curve template's placeholder is named next
    (folder / "dataset.yaml").write_text(_fill(manifest, ["158.2", "251.0"]))
    with pytest.raises(DatasetError) as exc:
        load_dataset(folder)
    assert "ucs_U1.csv" in str(exc.value) and PLACEHOLDER in str(exc.value)
    assert "row 1" in str(exc.value)
    # and the curve too: it loads
    (folder / "ucs_U1.csv").write_text(_curve(158.2))
    ds = load_dataset(folder)
    assert ds.name == "my-rock" and ds.properties.ucs_mpa == 159.65
    assert [s.id for s in ds.specimens] == ["U1", "T10a", "B1"]
    assert ds.curve("U1").peak_stress_mpa == pytest.approx(158.2)


def test_init_refuses_to_overwrite_without_force(tmp_path, cli):
    assert cli.invoke(app, ["init", str(tmp_path / "r")]).exit_code == 0
    (tmp_path / "r" / "dataset.yaml").write_text("mine\n")
    res = cli.invoke(app, ["init", str(tmp_path / "r")])
    assert res.exit_code == 2 and "--force" in res.output and "dataset.yaml" in res.output
    assert (tmp_path / "r" / "dataset.yaml").read_text() == "mine\n"
    res = cli.invoke(app, ["init", str(tmp_path / "r"), "--force", "--name", "granite-1"])
    assert res.exit_code == 0
    assert "name: granite-1" in (tmp_path / "r" / "dataset.yaml").read_text()
    assert cli.invoke(app, ["init", str(tmp_path / "s"), "--name", "Bad Name"]).exit_code == 2
    (tmp_path / "file").write_text("x")
    assert cli.invoke(app, ["init", str(tmp_path / "file")]).exit_code == 2


def test_the_cli_placeholder_is_the_data_sets():
    from rocklab.cli import init

    assert init.PLACEHOLDER == PLACEHOLDER


def test_run_given_a_study_file_says_use_study_run(tmp_path, cli):
    res = cli.invoke(app, ["run", str(ROOT / "specs" / "study_smoke.yaml"),
                           "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "this is a study file" in res.output and "rocklab study run" in res.output
    assert res.output.count("error:") == 1  # one line, not one per key
    assert not (tmp_path / "o").exists()


def test_run_with_a_modulus_overflowing_in_si_units_is_exit_2_naming_the_field(tmp_path, cli):
    spec = tmp_path / "spec.yaml"
    text = (ROOT / "specs" / "quick_demo.yaml").read_text().replace("emod_gpa: 17.5",
                                                                     "emod_gpa: 1e300")
    spec.write_text(text)
    res = cli.invoke(app, ["run", str(spec), "--out", str(tmp_path / "o"), "--quiet"])
    assert res.exit_code == 2
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "emod_gpa: 1e300" in ln)
    assert f"spec.yaml:{line}: material.parallel_bond.emod_gpa" in res.output
    assert "Traceback" not in res.output and not (tmp_path / "o" / "result.h5").exists()
