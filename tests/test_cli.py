"""The rocklab CLI: run, show, plot, export, schema, plugins; exit codes and no-overwrite."""
from __future__ import annotations

import pytest

import json
import re

import h5py

from rocklab.cli import app


@pytest.fixture
def cli_spec(run_spec_yaml) -> str:
    """A run spec of small specimens (seed 2), a UCS and a Brazilian test, measured against the
    data set ``DATASET`` (replace it)."""
    return run_spec_yaml(
        "cli-test", "  rect: {shape: rectangle, length_mm: 16, width_mm: 8, seed: 2}\n"
                    "  disk: {shape: disk, diameter_mm: 10, seed: 2}\n",
        "  - {test: ucs, specimen: rect, platen_velocity_m_s: 0.02, chunk_steps: 100}\n"
        "  - {test: brazilian, specimen: disk, platen_velocity_m_s: 0.02, chunk_steps: 100}\n"
    ) + "measured:\n  dataset: DATASET\n"


@pytest.fixture
def spec_file(tmp_path, cli_spec):
    """``spec_file(dataset)``: :func:`cli_spec` measured against ``dataset``, written to
    ``tmp_path / "spec.yaml"``; returns its path."""
    def write(dataset):
        p = tmp_path / "spec.yaml"
        p.write_text(cli_spec.replace("DATASET", str(dataset)))
        return p

    return write


@pytest.mark.slow
def test_run_writes_result_and_summary_then_refuses_to_overwrite(tmp_path, cli, spec_file):
    from rocklab.data.reference import barun_dataset_path

    spec = spec_file(barun_dataset_path())
    out = tmp_path / "out"
    res = cli.invoke(app, ["run", str(spec), "--out", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    for key in ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson"):
        assert summary[key] > 0
    assert summary["comparison"][0]["property"] == "ucs_mpa"
    assert summary["comparison"][0]["measured"] == 159.65  # Dang et al. 2021 Table 1
    assert "force_imbalance_at_half_peak" in summary["tests"][0]["checks"]
    assert "error %" in res.output
    with h5py.File(out / "result.h5") as f:
        assert f.attrs["status"] == "complete"
        assert "rect" in f["specimens"] and "disk" in f["specimens"]
    again = cli.invoke(app, ["run", str(spec), "--out", str(out), "--quiet"])
    assert again.exit_code == 2 and "--force" in again.output
    shown = cli.invoke(app, ["show", str(out / "result.h5")])
    assert shown.exit_code == 0 and "ucs_mpa" in shown.output
    plotted = cli.invoke(app, ["plot", str(out / "result.h5"), "--out", str(tmp_path / "fig")])
    assert plotted.exit_code == 0 and list((tmp_path / "fig").glob("*.png"))
    vtk = cli.invoke(app, ["export", "vtk", str(out / "result.h5"), "--out", str(tmp_path / "vtk")])
    assert vtk.exit_code == 0 and list((tmp_path / "vtk").glob("*.pvd"))


def test_bad_spec_exits_2_naming_file_line_and_field(tmp_path, cli, cli_spec):
    p = tmp_path / "bad.yaml"
    p.write_text(cli_spec.replace("DATASET", "x").replace("platen_velocity_m_s: 0.02, chunk_steps: 100}\n  - {test: brazilian",
                                                       "platen_velocity_m_s: -1, chunk_steps: 100}\n  - {test: brazilian"))
    res = cli.invoke(app, ["run", str(p), "--out", str(tmp_path / "o"), "--quiet"])
    assert res.exit_code == 2
    assert "tests[0].ucs.platen_velocity_m_s" in res.output and "bad.yaml:18" in res.output
    missing = cli.invoke(app, ["run", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert missing.exit_code == 2 and "nope.yaml" in missing.output


def test_schema_and_plugins_list_the_builtins(cli):
    res = cli.invoke(app, ["schema"])
    assert res.exit_code == 0 and "triaxial" in res.output
    res = cli.invoke(app, ["plugins"])
    assert res.exit_code == 0
    for name in ("ucs", "brazilian", "triaxial", "parallel_bond", "anova"):
        assert name in res.output


@pytest.mark.slow
def test_run_with_two_workers_gives_the_numbers_of_one(tmp_path, cli, spec_file):
    # the tests (and the triaxial confinements) in two worker processes: same summary numbers
    # as the serial run, tests reported in spec order, specimens stored once
    from rocklab.data.reference import barun_dataset_path

    spec = spec_file(barun_dataset_path())
    text = spec.read_text().replace(
        "measured:",
        "  - {test: triaxial, specimen: rect, confining_mpa: [2, 4], platen_velocity_m_s: 0.02,"
        " chunk_steps: 100}\nmeasured:")
    spec.write_text(text)
    summaries = {}
    for n in (1, 2):
        out = tmp_path / f"w{n}"
        res = cli.invoke(app, ["run", str(spec), "--out", str(out), "--quiet",
                               "--workers", str(n)])
        assert res.exit_code == 0, res.output
        doc = json.loads((out / "summary.json").read_text())
        assert doc["provenance"]["workers"] == n
        summaries[n] = doc
        with h5py.File(out / "result.h5") as f:
            assert f.attrs["status"] == "complete"
            assert list(f["tests"]) == ["0_ucs", "1_brazilian", "2_triaxial"]
            assert sorted(f["specimens"]) == ["disk", "rect"]
    one, two = summaries[1], summaries[2]
    assert [t["test"] for t in two["tests"]] == ["ucs", "brazilian", "triaxial"]
    for a, b in zip(one["tests"], two["tests"]):
        assert a["summary"] == b["summary"], a["test"]
        assert a["steps"] == b["steps"]
    assert one["properties"] == two["properties"]
    assert two["tests"][2]["summary"]["friction_angle_deg"] > 0


def test_a_test_failing_in_a_worker_marks_the_run_failed(tmp_path, cli, spec_file):
    # a confinement that cannot be reached in 1000 steps raises in its worker: the run exits 1,
    # the result file is marked failed, and the other tasks are stopped rather than awaited
    from rocklab.data.reference import barun_dataset_path

    spec = spec_file(barun_dataset_path())
    spec.write_text(spec.read_text().replace(
        "measured:",
        "  - {test: triaxial, specimen: rect, confining_mpa: [400, 500], chunk_steps: 100,"
        " max_confinement_steps: 1000}\nmeasured:"))
    out = tmp_path / "out"
    res = cli.invoke(app, ["run", str(spec), "--out", str(out), "--quiet", "--workers", "2"])
    assert res.exit_code == 1, res.output
    # both confinements fail; which worker fails first depends on the host's load
    assert re.search(r"RuntimeError: triaxial: confinement (400|500)\.0 MPa not reached",
                     res.output), res.output
    with h5py.File(out / "result.h5") as f:
        assert f.attrs["status"] == "failed"
        assert "RuntimeError" in f.attrs["error"]


@pytest.mark.slow
def test_run_replicated_on_packing_seeds_reports_mean_and_sd(tmp_path, cli, cli_spec):
    # run.packing_seeds: the programme once per packing seed; summary.json holds the means and
    # the sample sds, each test says its seed, and the printed table shows mean ± sd
    spec = tmp_path / "rep.yaml"
    spec.write_text(cli_spec.replace("measured:\n  dataset: DATASET\n", "")
                    .replace("  - {test: brazilian, specimen: disk, platen_velocity_m_s: 0.02, "
                             "chunk_steps: 100}\n", "")
                    + "run: {seed: 1, packing_seeds: [3, 4]}\n")
    res = cli.invoke(app, ["run", str(spec), "--out", str(tmp_path / "out"), "--quiet",
                           "--workers", "1"])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    tests = summary["tests"]
    assert [t["params"]["packing_seed"] for t in tests] == [3, 4]
    ucs = [t["summary"]["ucs_mpa"] for t in tests]
    assert ucs[0] != ucs[1]  # two packings, two strengths
    assert summary["ucs_mpa"] == (ucs[0] + ucs[1]) / 2
    sd = abs(ucs[0] - ucs[1]) / 2 ** 0.5  # sample sd of two values
    assert abs(summary["properties_sd"]["ucs_mpa"] - sd) <= 1e-9 * sd
