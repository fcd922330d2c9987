"""Bad input at the CLI (issue 15): exit 2 with file, line, field and value, never a traceback.

No engine run here: failures of a run are simulated by replacing ``run_spec``.
"""
from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from rocklab import plugins
from rocklab.cli import app
from rocklab.cli.commands import LineProgress
from rocklab.cli.common import format_problem

HEAVY = ("numpy", "scipy", "numba", "statsmodels", "dask", "matplotlib", "h5py", "pandas")

@pytest.fixture
def cli_spec(run_spec_yaml) -> str:
    """A run spec of one small rectangle (seed 2) and a UCS test."""
    return run_spec_yaml(
        "cli-input", "  rect: {shape: rectangle, length_mm: 16, width_mm: 8, seed: 2}\n",
        "  - {test: ucs, specimen: rect, platen_velocity_m_s: 0.02, chunk_steps: 100}\n")


@pytest.fixture
def spec_file(tmp_path, cli_spec):
    """``spec_file(text=cli_spec)``: ``text`` written to ``tmp_path / "spec.yaml"``; returns
    its path."""
    def write(text: str | None = None) -> Path:
        p = tmp_path / "spec.yaml"
        p.write_text(cli_spec if text is None else text)
        return p

    return write


def _invoke(cli, args):
    res = cli.invoke(app, [str(a) for a in args])
    assert "Traceback" not in res.output, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    return res


def _bad(cli, args, *needles):
    res = _invoke(cli, args)
    assert res.exit_code == 2, res.output
    for n in needles:
        assert str(n) in res.stderr, (n, res.stderr)
    return res


# ---- the package, help and the error helper ------------------------------------------------
@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"], ["analyze", "--help"],
                                  ["study", "--help"]])
def test_help_imports_no_heavy_module(argv):
    code = ("import runpy, sys\n"
            f"sys.argv = ['rocklab', *{argv!r}]\n"
            "try:\n    runpy.run_module('rocklab.cli', run_name='__main__')\n"
            "except SystemExit as e:\n    assert e.code in (0, None), e.code\n"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {HEAVY!r}))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "Usage" in proc.stdout
    assert proc.stdout.strip().splitlines()[-1] == "[]"


def test_format_problem_is_file_line_field_message_value():
    assert format_problem("must be > 0", file="a.yaml", line=3, field="x.y", value=-1) == \
        "a.yaml:3: x.y: must be > 0 (got -1)"
    assert format_problem("no such file", file="r.h5") == "r.h5: no such file"


class ToyAnalysis:
    """Mean of one column, times a factor."""

    name = "toy-mean"

    from pydantic import BaseModel, ConfigDict, Field

    class Params(BaseModel):
        model_config = {"extra": "forbid"}
        column: str
        scale: float = 1.0
        columns: list[str] | None = None

    def run(self, table, params):
        return {"mean": float(table[params.column].mean()) * params.scale,
                "columns": params.columns}


@pytest.fixture
def toy_analysis():
    plugins.analyses.register("toy-mean", ToyAnalysis, dist="toy-dist", version="9.9")
    yield
    plugins.analyses._extra.pop("toy-mean", None)


def test_a_registered_analysis_is_an_analyze_subcommand(tmp_path, toy_analysis, cli):
    table = tmp_path / "t.csv"
    pd.DataFrame({"a": [1.0, 2.0, 3.0], "b": [1, 1, 2]}).to_csv(table, index=False)
    listed = _invoke(cli, ["analyze", "--help"])
    assert "toy-mean" in listed.output and "anova" in listed.output
    res = _invoke(cli, ["analyze", "toy-mean", table, "--column", "a", "--scale", "2",
                        "--columns", "a,b", "--json", tmp_path / "o.json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["mean"] == 4.0
    assert json.loads((tmp_path / "o.json").read_text()) == {"mean": 4.0, "columns": ["a", "b"]}
    _bad(cli, ["analyze", "toy-mean", table, "--column", "a", "--scale", "big"], "--scale", "'big'")


# ---- result files ----------------------------------------------------------------------------
def _foreign_h5(path: Path) -> Path:
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(3)
    return path


@pytest.mark.parametrize("kind", ["garbage", "empty", "truncated", "foreign", "folder"])
@pytest.mark.parametrize("cmd", [["show"], ["plot"], ["export", "vtk"]])
def test_result_commands_on_non_results_exit_2(tmp_path, kind, cmd, cli):
    path = tmp_path / "r.h5"
    if kind == "garbage":
        path.write_bytes(b"\x00garbage" * 100)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "foreign":
        _foreign_h5(path)
    elif kind == "truncated":
        _foreign_h5(tmp_path / "full.h5")
        path.write_bytes((tmp_path / "full.h5").read_bytes()[:600])
    else:
        path.mkdir()
    res = _bad(cli, [*cmd, path, *(["--out", tmp_path / "o"] if cmd != ["show"] else [])], str(path))
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())
    assert res.stdout == ""


def _incomplete_result(tmp_path, make_run) -> Path:
    from rocklab.results.store import write_run

    path = tmp_path / "result.h5"
    write_run(path, make_run("incomplete"))
    return path


@pytest.mark.slow
def test_plot_and_out_checks_on_an_incomplete_result(tmp_path, make_run, cli):
    path = _incomplete_result(tmp_path, make_run)
    blocker = tmp_path / "a-file"
    blocker.write_text("keep me")
    _bad(cli, ["plot", path, "--out", blocker], "--out", "existing file")
    _bad(cli, ["export", "vtk", path, "--out", blocker / "sub"], "--out", "cannot make a folder")
    assert blocker.read_text() == "keep me"
    res = _invoke(cli, ["plot", path, "--out", tmp_path / "fig"])
    assert res.exit_code == 0, res.output
    assert "warning" in res.stderr and "'incomplete'" in res.stderr
    assert list((tmp_path / "fig").glob("*.png"))


# ---- run ---------------------------------------------------------------------------------------
def test_run_refuses_a_folder_with_a_summary_but_no_result(tmp_path, cli, spec_file):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text('{"old": 1}')
    _bad(cli, ["run", spec_file(), "--out", out, "--quiet"], "summary.json", "--force")
    assert (out / "summary.json").read_text() == '{"old": 1}'
    _bad(cli, ["run", spec_file(), "--out", tmp_path / "spec.yaml"], "--out", "existing file")


def test_run_force_with_a_failing_run_leaves_no_old_summary(tmp_path, monkeypatch, cli, spec_file):
    import rocklab.runner

    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text('{"ucs_mpa": 100}')
    with h5py.File(out / "result.h5", "w") as f:
        f.attrs["status"] = "complete"

    def boom(*a, **k):
        raise RuntimeError("the test could not finish")

    monkeypatch.setattr(rocklab.runner, "run_spec", boom)
    res = _invoke(cli, ["run", spec_file(), "--out", out, "--force", "--quiet"])
    assert res.exit_code == 1 and "could not finish" in res.stderr
    assert not (out / "summary.json").exists()
    with h5py.File(out / "result.h5") as f:
        assert f.attrs["status"] == "failed"


def test_run_with_a_bad_spec_keeps_the_old_output(tmp_path, cli, spec_file, cli_spec):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    _bad(cli, ["run", spec_file(cli_spec.replace("friction: 0.5", "friction: .inf")), "--out", out,
               "--force"], "spec.yaml:13: material.friction: must be a finite number (got inf)")
    assert (out / "summary.json").exists()


def test_missing_measured_dataset_names_the_field_and_relative_path(
        tmp_path, cli, spec_file, cli_spec):
    spec = spec_file(cli_spec + "measured:\n  dataset: ../nowhere/ds\n")
    res = _bad(cli, ["run", spec, "--out", tmp_path / "o"],
                    f"{spec}:19: measured.dataset:", "(got '../nowhere/ds')")
    assert str((tmp_path / "../nowhere/ds").resolve()) not in res.stderr
    assert not (tmp_path / "o").exists()


def test_line_progress_reports_specimens_stages_and_tests_with_time():
    clock = iter([0.0, 1.0, 2.0, 2.5, 70.0, 71.0, 72.0, 80.0]).__next__
    buf = io.StringIO()
    p = LineProgress(buf, n_tests=2, every_s=60.0, clock=clock)
    p.specimen("rect")                       # t = 1
    p.update("ucs", 0.001, 10.0)             # t = 2: a new stage
    p.update("ucs", 0.002, 20.0)             # t = 2.5: no line
    p.update("ucs", 0.003, 30.0)             # t = 70: heartbeat

    class R:
        test, wall_s, summary = "ucs", 69.0, {"peak_stress_mpa": 55.5}

    p.test_done(R())
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("[     1.0 s] specimen rect")
    assert lines[1] == "[     2.0 s] stage ucs: started (test 1/2)"
    assert "axial strain 0.300 %" in lines[2] and lines[2].startswith("[    71.0 s]")
    assert lines[3] == "[    72.0 s] test 1/2 ucs: done in 69.0 s, peak 55.5 MPa"
    assert len(lines) == 4


def test_line_progress_announces_interleaved_parallel_stages_once():
    # two triaxial stages in two workers report alternately: each is announced once, and the
    # alternation is neither a new stage nor a heartbeat
    clock = iter([float(t) for t in range(100)]).__next__
    buf = io.StringIO()
    p = LineProgress(buf, n_tests=1, every_s=60.0, clock=clock)
    for _ in range(20):
        p.update("triaxial 5 MPa", 0.001, 10.0)
        p.update("triaxial 10 MPa", 0.001, 20.0)
    lines = buf.getvalue().splitlines()
    assert [ln.split("] ", 1)[1] for ln in lines] == [
        "stage triaxial 5 MPa: started (test 1/1)", "stage triaxial 10 MPa: started (test 1/1)"]

    class R:
        test, wall_s, summary = "triaxial", 10.0, {}

    # the next packing seed runs the same stages again: they are announced again
    p.test_done(R())
    p.update("triaxial 5 MPa", 0.001, 10.0)
    assert buf.getvalue().splitlines()[-1].endswith("stage triaxial 5 MPa: started (test 2/1)")


def test_run_to_a_pipe_prints_a_line_per_stage_and_test(
        tmp_path, monkeypatch, make_ucs, cli, spec_file):
    import rocklab.runner

    ucs = make_ucs()

    def fake_run_spec(spec, progress=None, on_test_done=None, specimen_loader=None, **_kw):
        assert progress is not None  # not --quiet: a progress reporter even without a terminal
        progress.update("ucs", 0.001, 12.0)
        on_test_done(ucs)
        return rocklab.runner.RunOutcome(spec, tests=[ucs], properties={"ucs_mpa": 80.0},
                                         wall_s=1.5)

    monkeypatch.setattr(rocklab.runner, "run_spec", fake_run_spec)
    res = _invoke(cli, ["run", spec_file(), "--out", tmp_path / "o"])
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("[")]
    assert lines[0].endswith("stage ucs: started (test 1/1)")
    assert lines[1].endswith("test 1/1 ucs: done in 1.5 s")
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["ucs_mpa"] == 80.0


# ---- calibrate, diagnose --------------------------------------------------------------------
def test_calibrate_options_are_checked(tmp_path, cli, spec_file, cli_spec):
    from rocklab.data.reference import barun_dataset_path

    ds = barun_dataset_path()
    _bad(cli, ["calibrate", ds, "--workers", "-3"], "--workers")
    _bad(cli, ["calibrate", ds, "--tolerance", "-5"], "--tolerance", "-5")
    _bad(cli, ["calibrate", ds, "--tolerance", "nan"], "--tolerance")
    _bad(cli, ["calibrate", ds, "--verify", "huge"], "--verify", "must be dataset or one of")
    _bad(cli, ["calibrate", ds, "--max-seeds", "0"], "--max-seeds")
    _bad(cli, ["calibrate", ds, "--bridge", "huge"], "--bridge", "must be auto, none or one of")
    _bad(cli, ["calibrate", ds, "--bridge-iterations", "-1"], "--bridge-iterations")
    _bad(cli, ["calibrate", ds, "--run-seeds", "33"], "--run-seeds")
    # the default verification is at the data set's own specimens: one that states none is
    # told so before any lab test runs
    sizeless = tmp_path / "sizeless"
    sizeless.mkdir()
    (sizeless / "dataset.yaml").write_text("name: r\nrock: r\nsource: s\n"
                                           "properties: {ucs_mpa: 100, young_gpa: 20}\n")
    _bad(cli, ["calibrate", sizeless], "--verify", "states no specimen sizes")
    bad = spec_file(cli_spec.replace("kratio: 2.1\n  pb_emod", "kratio: -2\n  pb_emod"))
    _bad(cli, ["calibrate", ds, "--start", bad], f"--start: {bad}:8: material.kratio: must be > 0")
    # one genesis for every specimen: a start spec whose specimens differ in it is refused
    two = cli_spec.replace("seed: 2}", "seed: 2, installation_gap_ratio: 0.3}\n"
                       "  disk: {shape: disk, diameter_mm: 10, seed: 2}")
    _bad(cli, ["calibrate", ds, "--start", spec_file(two)],
         "specimens.disk.installation_gap_ratio", "differ in installation_gap_ratio")


def test_calibration_keeps_the_start_specs_genesis_options(spec_file, cli_spec):
    from rocklab.spec.models import spec_genesis as _start_genesis

    spec = spec_file(cli_spec.replace("seed: 2}", "seed: 2, installation_gap_ratio: 0.5, "
                                        "installation_stress_mpa: 0.1}"))
    # only what differs from the defaults (0.1 MPa is the default installation stress)
    assert _start_genesis(spec) == {"installation_gap_ratio": 0.5}
    assert _start_genesis(spec_file(cli_spec)) == {}


def test_diagnose_material_errors_carry_file_and_line(tmp_path, cli, spec_file, cli_spec):
    from rocklab.data.reference import barun_dataset_path

    bad = spec_file(cli_spec.replace("emod_gpa: 17.5", "emod_gpa: true"))
    _bad(cli, ["diagnose", barun_dataset_path(), "--material", bad],
              f"--material: {bad}:7: material.emod_gpa: must be a number")
    _bad(cli, ["diagnose", barun_dataset_path(), "--material", tmp_path / "none.yaml"],
              "none.yaml: file not found")


# ---- analyze ---------------------------------------------------------------------------------
def _table(tmp_path, text: str) -> Path:
    p = tmp_path / "t.csv"
    p.write_text(text)
    return p


ROWS = "".join(f"{a},{b},{y}\n" for a, b, y in
               [(1, 1, 3.0), (1, 2, 4.1), (2, 1, 5.2), (2, 2, 6.0), (1, 1, 3.1), (2, 2, 6.2)])


def test_analyze_refuses_inf_empty_constant_and_duplicate_columns(tmp_path, cli):
    t = _table(tmp_path, "a,b,y\n" + ROWS.replace("5.2", "inf"))
    _bad(cli, ["analyze", "anova", t, "--factors", "a,b", "--responses", "y"], "y: row 3", "inf")
    t = _table(tmp_path, "a,b,y,z\n" + ROWS.replace("\n", ",\n"))
    _bad(cli, ["analyze", "anova", t, "--factors", "a,b", "--responses", "z"], "z: the column is empty")
    t = _table(tmp_path, "a,b,y\n" + "".join(f"{a},{b},7\n" for a, b in [(1, 1), (1, 2), (2, 1), (2, 2)] * 2))
    _bad(cli, ["analyze", "anova", t, "--factors", "a,b", "--responses", "y"],
         "y: the response is constant")
    _bad(cli, ["analyze", "regression", t, "--factors", "a,b", "--responses", "y"], "constant")
    t = _table(tmp_path, "a,b,y,y\n" + ROWS.replace("\n", ",1\n"))
    _bad(cli, ["analyze", "anova", t, "--responses", "y"], "column 'y' appears twice")


def test_analyze_notes_dropped_rows_and_json_target_checks(tmp_path, cli):
    t = _table(tmp_path, "a,b,y\n" + ROWS.replace("5.2", "") + "1,2,4.0\n2,1,5.0\n")
    res = _invoke(cli, ["analyze", "anova", t, "--factors", "a,b", "--responses", "y"])
    assert res.exit_code == 0, res.output
    assert "1 row(s) with missing values" in res.stderr and "data rows 3" in res.stderr
    (tmp_path / "adir").mkdir()
    _bad(cli, ["analyze", "anova", t, "--factors", "a,b", "--json", tmp_path / "adir"],
              "--json", "names a folder")
    _bad(cli, ["analyze", "anova", t, "--factors", "a,b", "--json", t / "x.json"], "--json")


# ---- studies ---------------------------------------------------------------------------------
def test_half_made_study_folder_gets_one_message_from_run_and_resume(tmp_path, cli):
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "plan.json").write_text("{}")
    smoke = Path(__file__).parents[1] / "specs" / "study_smoke.yaml"
    run = _bad(cli, ["study", "run", smoke, "--out", folder, "--workers", "1"],
               "plan.json but no study.yaml")
    resume = _bad(cli, ["study", "resume", folder, "--workers", "1"], "plan.json but no study.yaml")
    assert run.stderr == resume.stderr


def test_run_threads_option_is_checked_and_reaches_the_spec(tmp_path, monkeypatch, cli, spec_file):
    import os

    import rocklab.runner

    _bad(cli, ["run", spec_file(), "--out", tmp_path / "o", "--threads", "0"], "--threads")
    seen = {}

    def capture(spec, **kw):
        seen.update(threads=spec.run.threads, workers=kw["workers"])
        raise RuntimeError("stop here")

    monkeypatch.setattr(rocklab.runner, "run_spec", capture)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(6)), raising=False)
    res = _invoke(cli, ["run", spec_file(), "--out", tmp_path / "o2", "--threads", "3", "--quiet"])
    assert res.exit_code == 1 and "stop here" in res.stderr
    assert seen == {"threads": 3, "workers": 2}  # one worker per 3 cores
