"""Tests of rocklab.data.dataset: the measured data-set format (design/lab-dataset-format.md)."""
from __future__ import annotations

from rocklab.data.reference import barun_dataset_path
import ast
import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rocklab.data.dataset import (
    Curve,
    DatasetError,
    LabDataset,
    MeasuredProperties,
    MeasuredSpecimen,
    brazilian_tensile_strength_mpa,
    load_dataset,
    read_curve,
    write_dataset,
)

BARUN = barun_dataset_path()


# ---- helpers --------------------------------------------------------------------------------
HEAD = """\
name: test-rock
rock: dolomite
source: "synthetic"
"""


def make(tmp_path: Path, body: str, files: dict[str, str] | None = None) -> Path:
    """A data-set folder with a manifest ``HEAD + body`` and the given curve files."""
    folder = tmp_path / "ds"
    folder.mkdir(exist_ok=True)
    (folder / "dataset.yaml").write_text(HEAD + textwrap.dedent(body))
    for name, text in (files or {}).items():
        (folder / name).write_text(textwrap.dedent(text))
    return folder


def load_error(folder: Path) -> DatasetError:
    with pytest.raises(DatasetError) as info:
        load_dataset(folder)
    assert isinstance(info.value, ValueError)
    return info.value


GOOD_CURVE = """\
axial_strain,axial_stress_mpa,lateral_strain
0.0,0.0,0.0
0.001,40.0,-0.0002
0.002,80.0,-0.0005
0.003,100.0,-0.0010
0.0035,60.0,-0.0020
"""


def synthetic_curve(rng: np.random.Generator, peak_mpa: float, sigma3_mpa: float = 0.0, n: int = 60) -> pd.DataFrame:
    """A curve with random (full-precision) values, strain increasing, peak ``peak_mpa``."""
    strain = np.cumsum(rng.uniform(1e-5, 2e-4, n))
    shape = np.sin(np.linspace(0.0, 0.75 * np.pi, n))  # rises to 1, then post-peak softening
    stress = sigma3_mpa + (peak_mpa - sigma3_mpa) * shape / shape.max()
    lateral = -rng.uniform(0.2, 0.3) * strain * (1.0 + shape)
    return pd.DataFrame({"axial_strain": strain, "axial_stress_mpa": stress, "lateral_strain": lateral})


# ---- the Barun data set ---------------------------------------------------------------------
def test_load_barun_dataset_folder_and_manifest():
    ds = load_dataset(BARUN)
    assert ds.name == "barun-dolomite" and ds.rock == "dolomite"
    assert ds.density_kg_m3 == 2950
    assert ds.property_values() == {
        "ucs_mpa": 159.65,
        "tensile_strength_mpa": 7.84,
        "young_gpa": 24.16,
        "poisson": 0.238,
        "friction_angle_deg": 53.77,
        "cohesion_mpa": 21.52,
    }
    assert ds.properties.poisson == 0.238
    assert ds.specimens == []
    assert ds.replicate_groups() == {}
    assert list(ds.peaks_by_confinement().columns) == ["sigma3_mpa", "sigma1_mpa", "id"]
    assert ds.tensile_strengths_mpa().empty
    assert ds.manifest_path == BARUN / "dataset.yaml"
    assert load_dataset(BARUN / "dataset.yaml") == ds
    summary = ds.to_summary()
    assert summary["name"] == "barun-dolomite" and summary["n_specimens"] == 0
    assert summary["properties"]["ucs_mpa"] == 159.65


def test_brazilian_tensile_strength_is_eq4_in_si():
    # TS = 2P/(pi D t): P = 9.85 kN = 9850 N, D = 0.040 m, t = 0.020 m -> Pa -> MPa
    expected_pa = 2 * 9850.0 / (math.pi * 0.040 * 0.020)
    assert brazilian_tensile_strength_mpa(9.85, 40.0, 20.0) == pytest.approx(expected_pa / 1e6, rel=1e-12)
    assert brazilian_tensile_strength_mpa(9.85, 40.0, 20.0) == pytest.approx(7.84, abs=0.005)


# ---- a full data set with curves ------------------------------------------------------------
def test_load_specimens_curves_and_helpers(tmp_path):
    folder = make(
        tmp_path,
        """\
        properties:
          ucs_mpa: 100
        specimens:
          - id: U1
            test: ucs
            length_mm: 80
            width_mm: 40
            curve: ucs_U1.csv
          - id: U2
            test: ucs
            peak_stress_mpa: 104.0
          - id: T10a
            test: triaxial
            confining_mpa: 10
            peak_stress_mpa: 251.0
          - id: T10b
            test: triaxial
            confining_mpa: 10
            peak_stress_mpa: 240.0
          - id: B1
            test: brazilian
            diameter_mm: 40
            thickness_mm: 20
            peak_load_kn: 9.85
          - id: B2
            test: brazilian
            tensile_strength_mpa: 8.1
          - id: 7
            test: ucs
        """,
        {"ucs_U1.csv": GOOD_CURVE},
    )
    ds = load_dataset(folder)
    c = ds.curve("U1")
    assert isinstance(c, Curve) and len(c) == 5
    np.testing.assert_array_equal(c.axial_stress_mpa, [0, 40, 80, 100, 60])
    assert c.lateral_strain is not None and c.lateral_strain[2] == -0.0005
    assert c.peak_index == 3 and c.peak_stress_mpa == 100.0 and c.peak_axial_strain == 0.003
    assert ds.specimen("7").id == "7"  # integer ids read as strings

    groups = ds.replicate_groups()
    assert list(groups) == [("ucs", 0.0), ("triaxial", 10.0), ("brazilian", 0.0)]
    assert [s.id for s in groups[("ucs", 0.0)]] == ["U1", "U2", "7"]
    assert [s.id for s in groups[("triaxial", 10.0)]] == ["T10a", "T10b"]

    peaks = ds.peaks_by_confinement()
    assert list(peaks.columns) == ["sigma3_mpa", "sigma1_mpa", "id"]
    assert peaks.to_dict("list") == {
        "sigma3_mpa": [0.0, 0.0, 10.0, 10.0],
        "sigma1_mpa": [100.0, 104.0, 251.0, 240.0],  # U1's peak comes from its curve
        "id": ["U1", "U2", "T10a", "T10b"],
    }

    ts = ds.tensile_strengths_mpa()
    assert ts.name == "tensile_strength_mpa"
    assert ts["B1"] == pytest.approx(2 * 9.85e3 / (math.pi * 0.04 * 0.02) / 1e6)
    assert ts["B2"] == 8.1
    summary = ds.to_summary()
    tri = [g for g in summary["groups"] if g["test"] == "triaxial"][0]
    assert tri["n"] == 2 and tri["mean"] == pytest.approx(245.5) and tri["std"] == pytest.approx(np.std([251, 240], ddof=1))
    with pytest.raises(DatasetError, match="has no curve"):
        ds.curve("U2")


def test_round_trip_with_curves_and_replicates(tmp_path):
    rng = np.random.default_rng(7)
    specimens = []
    curves = {}
    for k in range(3):  # ucs replicates, curve only (peak from the curve)
        sid = f"U{k + 1}"
        specimens.append(MeasuredSpecimen(id=sid, test="ucs", length_mm=80, width_mm=40, curve=f"curves/{sid}.csv"))
        curves[sid] = synthetic_curve(rng, 150.0 + rng.normal(0, 8))
    for sigma3 in (5.0, 10.0):  # triaxial replicates with a stated peak matching the curve
        for k in range(2):
            sid = f"T{int(sigma3)}{'ab'[k]}"
            df = synthetic_curve(rng, 200.0 + 4 * sigma3 + rng.normal(0, 5), sigma3)
            peak = float(df["axial_stress_mpa"].max())
            specimens.append(MeasuredSpecimen(id=sid, test="triaxial", confining_mpa=sigma3, peak_stress_mpa=peak))
            curves[sid] = df[["axial_strain", "axial_stress_mpa"]]  # no lateral strain
    for k in range(3):  # Brazilian replicates, load only
        specimens.append(
            MeasuredSpecimen(
                id=f"B{k + 1}", test="brazilian", diameter_mm=40, thickness_mm=20,
                peak_load_kn=float(rng.uniform(9, 11)),
            )
        )
    ds = LabDataset(
        name="synthetic-rock", rock="dolomite", source="generated", density_kg_m3=2950,
        properties=MeasuredProperties(ucs_mpa=150.0, poisson=0.25), specimens=specimens,
    )
    back = write_dataset(ds, tmp_path / "out", curves)

    # curve names were filled in for the triaxial specimens; everything else is identical
    expected = ds.model_copy(
        update={
            "specimens": [
                s.model_copy(update={"curve": f"{s.test}_{s.id}.csv"}) if s.id in curves and not s.curve else s
                for s in specimens
            ]
        }
    )
    assert back == expected
    assert back.model_dump() == expected.model_dump()
    again = load_dataset(tmp_path / "out")
    assert again == back
    for sid, df in curves.items():
        got = again.curve(sid).to_frame()
        pd.testing.assert_frame_equal(got, df.reset_index(drop=True), check_exact=True)
    assert (tmp_path / "out" / "curves" / "U1.csv").is_file()
    assert (tmp_path / "out" / "triaxial_T5a.csv").is_file()

    groups = again.replicate_groups()
    assert {k: len(v) for k, v in groups.items()} == {
        ("ucs", 0.0): 3, ("triaxial", 5.0): 2, ("triaxial", 10.0): 2, ("brazilian", 0.0): 3,
    }
    peaks = again.peaks_by_confinement()
    assert list(peaks["sigma3_mpa"]) == [0, 0, 0, 5, 5, 10, 10]
    assert peaks.set_index("id").loc["U2", "sigma1_mpa"] == curves["U2"]["axial_stress_mpa"].max()
    ts = again.tensile_strengths_mpa()
    for s in specimens[-3:]:
        assert ts[s.id] == brazilian_tensile_strength_mpa(s.peak_load_kn, 40.0, 20.0)

    # a loaded data set can be copied without passing its curves again
    copy = write_dataset(again, tmp_path / "copy")
    assert copy == again
    assert copy.curve("U3") == again.curve("U3")

    with pytest.raises(FileExistsError):
        write_dataset(ds, tmp_path / "out", curves)
    assert write_dataset(ds, tmp_path / "out", curves, overwrite=True) == back


def test_write_rejects_bad_curves_and_unknown_ids(tmp_path):
    ds = LabDataset(name="w", rock="r", source="s", specimens=[MeasuredSpecimen(id="U1", test="ucs")])
    with pytest.raises(DatasetError, match=r"unknown specimen id\(s\) \['X9'\]"):
        write_dataset(ds, tmp_path / "a", {"X9": pd.DataFrame({"axial_strain": [0, 1e-3], "axial_stress_mpa": [0, 9]})})
    bad = pd.DataFrame({"axial_strain": [0.0, 0.001, 0.002], "axial_stress_mpa": [0.0, "x", 5.0]})
    with pytest.raises(DatasetError) as info:
        write_dataset(ds, tmp_path / "b", {"U1": bad})
    msg = str(info.value)
    assert "ucs_U1.csv" in msg and "row 2" in msg and "'axial_stress_mpa'" in msg and "'x'" in msg
    assert not (tmp_path / "b" / "dataset.yaml").exists()  # nothing written
    named = LabDataset(name="w", rock="r", source="s", specimens=[MeasuredSpecimen(id="U1", test="ucs", curve="u.csv")])
    with pytest.raises(DatasetError, match="no curve data"):
        write_dataset(named, tmp_path / "c")


# ---- manifest errors ------------------------------------------------------------------------
def test_missing_manifest(tmp_path):
    (tmp_path / "empty").mkdir()
    err = load_error(tmp_path / "empty")
    assert str(tmp_path / "empty" / "dataset.yaml") in str(err) and "not found" in str(err)


def test_unknown_top_level_key(tmp_path):
    folder = make(tmp_path, "colour: red\n")
    err = load_error(folder)
    assert str(err) == f"{folder / 'dataset.yaml'}:4: unknown key 'colour'"
    assert err.line == 4


def test_unknown_specimen_key(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: U1\n    test: ucs\n    lenght_mm: 80\n")
    err = load_error(folder)
    assert f"{folder / 'dataset.yaml'}:7: specimens[0]: unknown key 'lenght_mm' (did you mean 'length_mm'?)" == str(err)


def test_unknown_property_key(tmp_path):
    folder = make(tmp_path, "properties:\n  ucs_mpa: 100\n  ucs_psi: 14500\n")
    err = load_error(folder)
    assert str(err) == f"{folder / 'dataset.yaml'}:6: properties: unknown key 'ucs_psi' (did you mean 'ucs_mpa'?)"


def test_negative_size(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: U1\n    test: ucs\n    length_mm: -80\n")
    err = load_error(folder)
    assert str(err) == f"{folder / 'dataset.yaml'}:7: specimens[0].length_mm: must be > 0 (got -80)"
    assert err.field == "specimens[0].length_mm" and err.value == -80 and err.line == 7


def test_size_in_metres(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: U1\n    test: ucs\n    width_mm: 0.04\n")
    err = load_error(folder)
    assert "specimens[0].width_mm" in str(err) and "m (= 40 mm)" in str(err) and "(got 0.04)" in str(err)


def test_quoted_number_is_not_a_number(tmp_path):
    folder = make(tmp_path, 'properties:\n  ucs_mpa: "159.65"\n')
    err = load_error(folder)
    assert str(err) == f"{folder / 'dataset.yaml'}:5: properties.ucs_mpa: must be a number (got '159.65')"


@pytest.mark.parametrize(
    "key, value, words",
    [
        ("ucs_mpa", "1.5e8", ["Pa (= 150 MPa)", "inconsistent units"]),
        ("ucs_mpa", "159650", ["kPa (= 159.65 MPa)"]),
        ("young_gpa", "24160", ["MPa (= 24.16 GPa)", "inconsistent units"]),
        ("young_gpa", "2.416e10", ["Pa (= 24.16 GPa)"]),
        ("young_gpa", "1500", ["0 < young_gpa <= 1000"]),
        ("poisson", "0.6", ["0 < poisson < 0.5"]),
        ("poisson", "23.8", ["percent (= 0.238)"]),
        ("poisson", "-0.2", ["0 < poisson < 0.5"]),
        ("tensile_strength_mpa", "7.84e6", ["Pa (= 7.84 MPa)"]),
        ("friction_angle_deg", "95", ["0 <= friction_angle_deg < 90"]),
        ("cohesion_mpa", "-1", ["must be >= 0"]),
    ],
)
def test_implausible_units_in_properties(tmp_path, key, value, words):
    folder = make(tmp_path, f"properties:\n  {key}: {value}\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'dataset.yaml'}:5: properties.{key}: ")
    assert f"(got {ast.literal_eval(value)!r})" in msg  # the value as written
    for w in words:
        assert w in msg
    assert err.field == f"properties.{key}" and err.value == float(value)


def test_density_in_g_cm3(tmp_path):
    folder = make(tmp_path, "density_kg_m3: 2.95\n")
    err = load_error(folder)
    assert "density_kg_m3" in str(err) and "g/cm^3 (= 2950 kg/m^3)" in str(err)


def test_several_manifest_errors_are_all_listed(tmp_path):
    folder = make(tmp_path, "properties:\n  ucs_mpa: 1.5e8\n  poisson: 0.7\nspecimens:\n  - id: U1\n    test: ucs\n    length_mm: -1\n")
    lines = str(load_error(folder)).splitlines()
    assert len(lines) == 3
    assert [ln.split(": ")[1] for ln in lines] == ["properties.ucs_mpa", "properties.poisson", "specimens[0].length_mm"]
    assert [int(ln.split(":")[1]) for ln in lines] == [5, 6, 10]


def test_triaxial_without_confining(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: T1\n    test: triaxial\n    peak_stress_mpa: 250\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'dataset.yaml'}:5: specimens[0].confining_mpa: required for a triaxial test")
    assert err.field == "specimens[0].confining_mpa"


def test_triaxial_peak_must_exceed_confinement(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: T1\n    test: triaxial\n    confining_mpa: 20\n    peak_stress_mpa: 15\n")
    msg = str(load_error(folder))
    assert ":8: specimens[0].peak_stress_mpa:" in msg and "sigma1 must exceed confining_mpa" in msg and "(got 15)" in msg


def test_ucs_with_confinement(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: U1\n    test: ucs\n    confining_mpa: 10\n")
    msg = str(load_error(folder))
    assert ":7: specimens[0].confining_mpa:" in msg and "unconfined" in msg


def test_brazilian_load_without_sizes(tmp_path):
    folder = make(tmp_path, "specimens:\n  - id: B1\n    test: brazilian\n    diameter_mm: 40\n    peak_load_kn: 9.85\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'dataset.yaml'}:8: specimens[0].peak_load_kn: ")
    assert "missing: thickness_mm" in msg and "(got 9.85)" in msg


def test_brazilian_load_in_newtons(tmp_path):
    folder = make(
        tmp_path, "specimens:\n  - id: B1\n    test: brazilian\n    diameter_mm: 40\n    thickness_mm: 20\n    peak_load_kn: 9850\n"
    )
    msg = str(load_error(folder))
    assert "specimens[0].peak_load_kn" in msg and "is the load in N" in msg and "7.83838 MPa" in msg


def test_brazilian_records_disagree(tmp_path):
    folder = make(
        tmp_path,
        "specimens:\n  - id: B1\n    test: brazilian\n    diameter_mm: 40\n    thickness_mm: 20\n"
        "    peak_load_kn: 9.85\n    tensile_strength_mpa: 12.0\n",
    )
    msg = str(load_error(folder))
    assert ":10: specimens[0].tensile_strength_mpa: disagrees" in msg and "(got 12.0)" in msg


def test_duplicate_ids(tmp_path):
    folder = make(tmp_path, "specimens:\n  - {id: U1, test: ucs}\n  - {id: U1, test: ucs}\n")
    msg = str(load_error(folder))
    assert ":4: specimens: duplicate specimen id 'U1' (specimens[0] and specimens[1])" in msg


def test_absolute_curve_path(tmp_path):
    folder = make(tmp_path, "specimens:\n  - {id: U1, test: ucs, curve: /tmp/u.csv}\n")
    assert "specimens[0].curve: must be a path relative to the manifest" in str(load_error(folder))


def test_malformed_yaml(tmp_path):
    folder = make(tmp_path, "properties: {ucs_mpa: 1\nspecimens: []\n")
    err = load_error(folder)
    assert err.file == str(folder / "dataset.yaml") and err.line == 5
    assert str(err).startswith(f"{folder / 'dataset.yaml'}:5: invalid YAML")


# ---- curve errors ---------------------------------------------------------------------------
def curve_set(tmp_path: Path, curve_text: str | None, extra: str = "") -> Path:
    files = {"u1.csv": curve_text} if curve_text is not None else {}
    return make(tmp_path, f"specimens:\n  - id: U1\n    test: ucs\n    curve: u1.csv\n{extra}", files)


def test_missing_curve_file(tmp_path):
    folder = curve_set(tmp_path, None)
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'u1.csv'}: curve file not found")
    assert f"curve of specimen 'U1', {folder / 'dataset.yaml'}:7: specimens[0].curve" in msg
    assert err.file == str(folder / "u1.csv")


def test_non_numeric_cell(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.001,abc\n0.002,50\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(
        f"{folder / 'u1.csv'}, row 2 (1-based data row, header excluded; file line 3), "
        "column 'axial_stress_mpa': not a number (got 'abc')"
    )
    assert (err.row, err.line, err.column, err.value) == (2, 3, "axial_stress_mpa", "abc")


def test_empty_cell(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa,lateral_strain\n0.0,0.0,0.0\n0.001,10,\n0.002,20,-0.001\n")
    err = load_error(folder)
    assert "row 2" in str(err) and "column 'lateral_strain': empty cell (got '')" in str(err)


def test_row_with_wrong_number_of_cells(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.001,10,5\n")
    err = load_error(folder)
    assert "row 2 (1-based data row, header excluded; file line 3): has 3 cells, the header has 2" in str(err)


def test_strain_not_increasing_up_to_peak(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.002,40\n0.0015,80\n0.003,100\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(
        f"{folder / 'u1.csv'}, row 3 (1-based data row, header excluded; file line 4), column 'axial_strain': "
        "strain must increase up to the peak"
    )
    assert "0.0015 after 0.002" in msg
    assert (err.row, err.column, err.value) == (3, "axial_strain", 0.0015)


def test_strain_may_decrease_after_the_peak(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.002,100\n0.0019,60\n")
    assert load_dataset(folder).curve("U1").peak_index == 1


def test_blank_lines_are_skipped_and_lines_reported(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n\n0.0,0.0\n\n0.001,x\n")
    err = load_error(folder)
    assert "row 2 (1-based data row, header excluded; file line 5)" in str(err)


def test_curve_lacking_required_column(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,lateral_strain\n0.0,0.0\n0.001,-0.0002\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'u1.csv'}, line 1 (header): missing required column 'axial_stress_mpa'")
    assert err.column == "axial_stress_mpa"


def test_curve_with_unknown_column(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_pa\n0.0,0.0\n0.001,1e6\n")
    msg = str(load_error(folder))
    assert "line 1 (header): column 'axial_stress_pa': unknown column" in msg


def test_curve_stress_in_pa(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.001,5e7\n0.002,1e8\n")
    err = load_error(folder)
    msg = str(err)
    assert "row 3" in msg and "column 'axial_stress_mpa'" in msg and "Pa (= 100 MPa)" in msg and "(got 100000000.0)" in msg


def test_curve_strain_in_percent(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa\n0.0,0.0\n0.25,50\n0.5,100\n")
    msg = str(load_error(folder))
    assert "column 'axial_strain'" in msg and "percent (= 0.005)" in msg


def test_lateral_strain_sign_convention(tmp_path):
    folder = curve_set(tmp_path, "axial_strain,axial_stress_mpa,lateral_strain\n0.0,0.0,0.0\n0.001,50,0.0002\n0.002,100,0.0005\n")
    msg = str(load_error(folder))
    assert "row 3" in msg and "column 'lateral_strain'" in msg and "negative when the specimen expands" in msg


def test_stated_peak_disagrees_with_curve(tmp_path):
    folder = curve_set(tmp_path, GOOD_CURVE, extra="    peak_stress_mpa: 158.2\n")
    err = load_error(folder)
    msg = str(err)
    assert msg.startswith(f"{folder / 'dataset.yaml'}:8: specimens[0].peak_stress_mpa: 158.2 MPa disagrees")
    assert "u1.csv" in msg and "row 4" in msg


def test_triaxial_curve_peak_below_confinement(tmp_path):
    folder = make(
        tmp_path, "specimens:\n  - {id: T1, test: triaxial, confining_mpa: 200, curve: t.csv}\n", {"t.csv": GOOD_CURVE}
    )
    msg = str(load_error(folder))
    assert "t.csv, row 4" in msg and "must exceed confining_mpa (200 MPa)" in msg


def test_read_curve_directly(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text(GOOD_CURVE)
    c = read_curve(p)
    assert c.columns == ("axial_strain", "axial_stress_mpa", "lateral_strain")
    assert c.to_frame().shape == (5, 3)
    with pytest.raises(ValueError):
        c.axial_strain[0] = 1.0  # read-only


@pytest.mark.parametrize("curve", ["../../../../etc/hostname", "sub/../../secret.csv",
                                   "..\\\\outside.csv"])
def test_curve_path_escaping_the_folder_is_refused_unread(tmp_path, curve):
    secret = tmp_path / "secret.csv"
    secret.write_text("TOP-SECRET-CONTENT\n")
    folder = make(tmp_path, f"""\
        specimens:
          - {{id: U1, test: ucs, length_mm: 80, width_mm: 40, curve: '{curve}'}}
        """)
    err = load_error(folder)
    assert err.field == "specimens[0].curve" and err.line == 5
    assert "inside the data set's folder" in str(err)
    assert "TOP-SECRET" not in str(err)


def test_curve_link_out_of_the_folder_is_refused_unread(tmp_path):
    secret = tmp_path / "secret.csv"
    secret.write_text("TOP-SECRET-CONTENT\n")
    folder = make(tmp_path, """\
        specimens:
          - {id: U1, test: ucs, length_mm: 80, width_mm: 40, curve: link.csv}
        """)
    (folder / "link.csv").symlink_to(secret)
    err = load_error(folder)
    assert "outside the data set's folder" in str(err) and "TOP-SECRET" not in str(err)


def test_a_data_set_states_its_specimen_sizes_or_they_come_from_its_specimens(tmp_path):
    """The geometry calibration verifies at (issue 28): ``specimen_sizes``, else the median of
    the listed specimens' sizes, the missing shape after ISRM (disk of the core's diameter;
    UCS specimen of 2.5 diameters)."""
    from rocklab.data.dataset import load_dataset
    from rocklab.data.reference import barun_dataset_path

    # Dang et al. 2021 Table 3: 40 x 80 mm rectangles, a 40 mm disk
    assert load_dataset(barun_dataset_path()).geometry_mm() == {
        "rect_width_mm": 40.0, "rect_length_mm": 80.0, "disk_diameter_mm": 40.0}

    def ds(text):
        folder = tmp_path / str(abs(hash(text)))
        folder.mkdir()
        (folder / "dataset.yaml").write_text(
            "name: r\nrock: r\nsource: s\nproperties: {ucs_mpa: 100}\n" + text)
        return load_dataset(folder)

    cores = ds("specimens:\n"
               "  - {id: U1, test: ucs, length_mm: 135, width_mm: 54, peak_stress_mpa: 100}\n"
               "  - {id: U2, test: ucs, length_mm: 137, width_mm: 54, peak_stress_mpa: 101}\n"
               "  - {id: U3, test: ucs, length_mm: 140, width_mm: 54, peak_stress_mpa: 99}\n")
    assert cores.geometry_mm() == {"rect_width_mm": 54.0, "rect_length_mm": 137.0,
                                   "disk_diameter_mm": 54.0}
    disks = ds("specimen_sizes: {diameter_mm: 50}\n")
    assert disks.geometry_mm() == {"rect_width_mm": 50.0, "rect_length_mm": 125.0,
                                   "disk_diameter_mm": 50.0}
    assert ds("").geometry_mm() is None
    with pytest.raises(DatasetError, match="width_mm and length_mm go together"):
        ds("specimen_sizes: {width_mm: 50}\n")
