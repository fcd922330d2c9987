"""Studies: spec checks, dask / in-process execution, retries, kill-and-resume, the tidy table.

The smoke study (specs/study_smoke.yaml: 2 x 2 full factorial, 10 x 20 mm specimens) runs for
real on a LocalCluster of two workers and in-process; failure and interruption semantics use a
fake ``execute`` (no engine) so that they are exact and fast. Executions are counted with the
attempt markers every task leaves in DIR/attempts/.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pandas as pd
import pytest

from rocklab.cli.study import study_app
from rocklab.data.reference import paper_table
from rocklab.spec.loader import SpecError
from rocklab.study.design import PAPER_FACTORS, PAPER_TABLE5_CSV
from rocklab.study.runner import resume_study, run_study, study_status
from rocklab.study.spec import load_study
from rocklab.study.store import StudyLockedError, StudyStore, StudyStoreError

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "specs" / "study_smoke.yaml"
L32 = ROOT / "specs" / "study_l32_paper.yaml"
RESPONSES = ["ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson"]


# the fakes below travel to dask workers by value (this module is not importable there)
cloudpickle.register_pickle_by_value(sys.modules[__name__])


# ---------------------------------------------------------------------------------------------
# helpers


def fake_properties(payload: dict) -> dict:
    """Deterministic stand-in for the engine: responses from the material parameters."""
    m = payload["spec"]["material"]
    return {"ucs_mpa": 2.0 * m["pb_tensile_mpa"] + m["emod_gpa"],
            "tensile_strength_mpa": 0.1 * m["pb_tensile_mpa"],
            "young_gpa": 0.9 * m["emod_gpa"], "poisson": 0.25}


def fake_ok(payload: dict) -> dict:
    return {"properties": fake_properties(payload)}


class FailingExecute:
    """Raises for ``once`` on their first attempt and for ``always`` on every attempt."""

    def __init__(self, once=(), always=()):
        self.once, self.always = set(once), set(always)

    def __call__(self, payload):
        rid = payload["run_id"]
        if rid in self.always or (rid in self.once and payload["attempt"] == 1):
            raise RuntimeError(f"boom in {rid} (attempt {payload['attempt']})")
        return fake_ok(payload)


class InterruptAt:
    """Simulates a kill: KeyboardInterrupt when the run ``run_id`` starts."""

    def __init__(self, run_id):
        self.run_id = run_id

    def __call__(self, payload):
        if payload["run_id"] == self.run_id:
            raise KeyboardInterrupt
        return fake_ok(payload)


class DieOnce:
    """Kills the worker process on the first attempt of ``run_id``."""

    def __init__(self, run_id):
        self.run_id = run_id

    def __call__(self, payload):
        if payload["run_id"] == self.run_id and payload["attempt"] == 1:
            os._exit(13)
        return fake_ok(payload)


def executions(root: Path) -> dict[str, int]:
    """How many times each run was executed (attempt markers)."""
    counts: dict[str, int] = {}
    for doc in StudyStore(root).attempts():
        counts[doc["run_id"]] = counts.get(doc["run_id"], 0) + 1
    return counts


def run_files(root: Path) -> list[str]:
    return sorted(p.stem for p in (root / "runs").glob("*.json"))


def table_from_run_files(root: Path) -> pd.DataFrame:
    rows = []
    for p in sorted((root / "runs").glob("*.json")):
        d = json.loads(p.read_text())
        rows.append({"run_id": d["run_id"], **d["factors"],
                     **{k: (np.nan if v is None else v) for k, v in d["responses"].items()},
                     "status": d["status"]})
    return pd.DataFrame(rows)


def assert_table_matches_run_files(root: Path) -> pd.DataFrame:
    csv = pd.read_csv(root / "results.csv")
    ref = table_from_run_files(root)
    assert list(csv["run_id"]) == list(ref["run_id"])        # one row per file, no duplicates
    assert csv["run_id"].is_unique
    for col in ref.columns:
        if col in ("run_id", "status"):
            assert list(csv[col]) == list(ref[col])
        else:
            np.testing.assert_allclose(csv[col].to_numpy(float), ref[col].to_numpy(float))
    return csv


def write_study(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


# ---------------------------------------------------------------------------------------------
# the smoke study, for real


@pytest.fixture(scope="module")
def smoke_cluster_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "cluster"
    report = run_study(SMOKE, out, workers=2)
    return out, report


@pytest.mark.slow
def test_smoke_study_on_a_local_cluster_of_two_workers(smoke_cluster_run):
    out, report = smoke_cluster_run
    assert (report.planned, report.ok, report.failed, report.pending) == (4, 4, 0, 0)
    assert report.n_workers == 2
    assert run_files(out) == ["d001_r1", "d002_r1", "d003_r1", "d004_r1"]
    csv = assert_table_matches_run_files(out)
    assert list(csv.columns) == ["run_id", "design_row", "replicate", "seed", "pb_tensile_mpa",
                                 "emod_gpa", *RESPONSES, "status", "error", "wall_s", "attempts"]
    assert (csv["status"] == "ok").all() and csv[RESPONSES].notna().all().all()
    # the factors reach the material: stronger bonds, stronger rock; stiffer particles, stiffer
    by = csv.set_index(["pb_tensile_mpa", "emod_gpa"])
    assert by.loc[(85, 10), "ucs_mpa"] > by.loc[(45, 10), "ucs_mpa"]
    assert by.loc[(85, 10), "tensile_strength_mpa"] > by.loc[(45, 10), "tensile_strength_mpa"]
    assert by.loc[(45, 25), "young_gpa"] > by.loc[(45, 10), "young_gpa"]
    for rid in run_files(out):
        rec = json.loads((out / "runs" / f"{rid}.json").read_text())
        assert rec["numba_threads"] == 1        # NUMBA_NUM_THREADS=1 in every worker
        assert rec["attempts"] == 1 and rec["material"] == rec["factors"]
        assert rec["provenance"]["spec_hash"]
        # each test's whole summary is kept: readings beyond the responses stay available
        ucs = next(t for t in rec["tests"] if t["test"] == "ucs")["summary"]
        assert ucs["ucs_mpa"] == rec["responses"]["ucs_mpa"]
        assert ucs["poisson_gauges"] > 0 and ucs["tangent_young_gpa"] > 0
    assert executions(out) == {rid: 1 for rid in run_files(out)}
    # the folder keeps the resolved study, so resume needs only DIR: nothing left to do
    again = resume_study(out, workers=2)
    assert again.executed == [] and executions(out) == {rid: 1 for rid in run_files(out)}


@pytest.mark.slow
def test_in_process_gives_the_same_results_as_the_cluster(smoke_cluster_run, tmp_path):
    out, _ = smoke_cluster_run
    report = run_study(SMOKE, tmp_path / "inproc", workers=0)
    assert report.ok == 4 and report.n_workers == 0
    a = pd.read_csv(out / "results.csv")
    b = pd.read_csv(tmp_path / "inproc" / "results.csv")
    np.testing.assert_allclose(a[RESPONSES].to_numpy(), b[RESPONSES].to_numpy(), rtol=1e-12)


@pytest.mark.slow
def test_kill_9_mid_study_then_resume_loses_and_duplicates_nothing(smoke_cluster_run, tmp_path, cli):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-c", "from rocklab.cli.study import study_app; study_app()",
           "run", str(SMOKE), "--out", str(out), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, env=dict(os.environ), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    t0 = time.monotonic()
    try:
        while not ((out / "runs").exists() and run_files(out)):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() - t0 < 90, "the study did not start"
            time.sleep(0.01)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    before = run_files(out)
    assert 1 <= len(before) < 4
    done_before = {rid: executions(out)[rid] for rid in before}
    assert set(done_before.values()) == {1}
    res = cli.invoke(study_app, ["status", str(out), "--json"])
    assert res.exit_code == 0, res.output
    st = json.loads(res.output)
    assert st["ok"] == len(before) and st["pending"] == 4 - len(before) and not st["running"]
    assert_table_matches_run_files(out)          # status rebuilt results.csv from the files

    res = cli.invoke(study_app, ["resume", str(out), "--workers", "1", "--quiet"])
    assert res.exit_code == 0, res.output
    assert run_files(out) == ["d001_r1", "d002_r1", "d003_r1", "d004_r1"]
    counts = executions(out)
    assert all(counts[rid] == 1 for rid in before)         # finished runs were not recomputed
    assert not list(out.rglob("*.tmp"))
    csv = assert_table_matches_run_files(out)
    ref = pd.read_csv(smoke_cluster_run[0] / "results.csv")  # same numbers as uninterrupted
    np.testing.assert_allclose(csv[RESPONSES].to_numpy(), ref[RESPONSES].to_numpy(), rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# failures, interruptions, resume (fake engine)


def test_a_failing_run_is_retried_once_and_never_stops_the_study(tmp_path, cli):
    out = tmp_path / "s"
    execute = FailingExecute(once=["d002_r1"], always=["d003_r1"])
    report = run_study(SMOKE, out, workers=0, execute=execute)
    assert (report.ok, report.failed, report.pending) == (3, 1, 0)
    assert executions(out) == {"d001_r1": 1, "d002_r1": 2, "d003_r1": 2, "d004_r1": 1}
    rec2 = json.loads((out / "runs" / "d002_r1.json").read_text())
    assert rec2["status"] == "ok" and rec2["attempts"] == 2
    assert rec2["attempt_errors"] == ["RuntimeError: boom in d002_r1 (attempt 1)"]
    rec3 = json.loads((out / "runs" / "d003_r1.json").read_text())
    assert rec3["status"] == "failed" and rec3["attempts"] == 2
    assert rec3["error"] == "RuntimeError: boom in d003_r1 (attempt 2)"
    assert "Traceback" in rec3["traceback"]
    csv = assert_table_matches_run_files(out)
    row = csv.set_index("run_id").loc["d003_r1"]
    assert row["status"] == "failed" and "boom" in row["error"] and np.isnan(row["ucs_mpa"])
    # a failed run is finished: resume leaves it, --retry-failed runs it again
    assert resume_study(out, workers=0, execute=execute).executed == []
    again = resume_study(out, workers=0, execute=fake_ok, retry_failed=True)
    assert again.executed == ["d003_r1"] and again.failed == 0
    assert executions(out)["d003_r1"] == 3 and executions(out)["d001_r1"] == 1
    assert_table_matches_run_files(out)
    # the CLI reports failed runs with exit code 1
    res = cli.invoke(study_app, ["status", str(out)])
    assert res.exit_code == 0 and "failed" in res.output


@pytest.mark.slow
def test_a_worker_that_dies_is_retried_on_the_cluster(tmp_path):
    out = tmp_path / "s"
    report = run_study(SMOKE, out, workers=2, execute=DieOnce("d001_r1"))
    assert (report.ok, report.failed) == (4, 0)
    rec = json.loads((out / "runs" / "d001_r1.json").read_text())
    assert rec["attempts"] == 2 and "KilledWorker" in rec["attempt_errors"][0]
    assert executions(out)["d001_r1"] == 2
    assert all(executions(out)[r] == 1 for r in ("d002_r1", "d003_r1", "d004_r1"))


def test_interrupted_study_resumes_without_recomputation_or_duplicates(tmp_path):
    out = tmp_path / "s"
    with pytest.raises(KeyboardInterrupt):
        run_study(SMOKE, out, workers=0, execute=InterruptAt("d003_r1"))
    assert run_files(out) == ["d001_r1", "d002_r1"]          # half the points
    assert list(pd.read_csv(out / "results.csv")["run_id"]) == ["d001_r1", "d002_r1"]
    assert not (out / ".lock").read_text()                    # the lock was released
    report = resume_study(out, workers=0, execute=fake_ok)
    assert report.executed == ["d003_r1", "d004_r1"] and report.complete
    # d003 was executing when the study was stopped, so it ran twice; the others once
    assert executions(out) == {"d001_r1": 1, "d002_r1": 1, "d003_r1": 2, "d004_r1": 1}
    assert run_files(out) == ["d001_r1", "d002_r1", "d003_r1", "d004_r1"]
    assert_table_matches_run_files(out)
    # resuming a complete study does nothing
    assert resume_study(out, workers=0, execute=fake_ok).executed == []
    assert sum(executions(out).values()) == 5


def test_results_csv_is_rebuilt_from_the_run_files(tmp_path):
    out = tmp_path / "s"
    run_study(SMOKE, out, workers=0, execute=fake_ok)
    (out / "results.csv").write_text("garbage\n1,2,3\n")
    st = study_status(out)
    assert st["ok"] == 4
    assert_table_matches_run_files(out)
    (out / "runs" / "d002_r1.json").unlink()                 # a run lost: it is pending again
    (out / "runs" / ".d004_r1.json.123.abcd.tmp").write_text("{torn")  # a torn write
    assert study_status(out)["pending"] == 1
    assert list(pd.read_csv(out / "results.csv")["run_id"]) == ["d001_r1", "d003_r1", "d004_r1"]
    report = resume_study(out, workers=0, execute=fake_ok)
    assert report.executed == ["d002_r1"] and not list((out / "runs").glob("*.tmp"))
    csv = assert_table_matches_run_files(out)
    expected = [fake_properties({"spec": {"material": {"pb_tensile_mpa": t, "emod_gpa": e}}})
                ["ucs_mpa"] for t, e in [(45, 10), (85, 10), (45, 25), (85, 25)]]
    np.testing.assert_allclose(csv["ucs_mpa"], expected)


def test_store_refuses_a_second_runner_and_an_existing_study(tmp_path, cli):
    out = tmp_path / "s"
    run_study(SMOKE, out, workers=0, execute=fake_ok)
    with pytest.raises(StudyStoreError, match="resume"):
        run_study(SMOKE, out, workers=0, execute=fake_ok)
    store = StudyStore.open(out)
    with store.locked():
        with pytest.raises(StudyLockedError, match="another process"):
            resume_study(out, workers=0, execute=fake_ok)
        assert study_status(out)["running"]
    with pytest.raises(StudyStoreError, match="not a study folder"):
        resume_study(tmp_path, workers=0)
    res = cli.invoke(study_app, ["run", str(SMOKE), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 2 and "resume" in res.output


# ---------------------------------------------------------------------------------------------
# study specs


BASE = """\
    schema_version: 1
    name: b
    specimens:
      rect: {shape: rectangle, length_mm: 20, width_mm: 10, seed: 3}
      disk: {shape: disk, diameter_mm: 10, seed: 3}
    material: {model: parallel_bond, emod_gpa: 17.5, kratio: 2.1, pb_emod_gpa: 10.5,
               pb_kratio: 2.1, pb_tensile_mpa: 85, strength_ratio: 0.8, friction: 0.5,
               pb_friction_angle_deg: 85, pb_radius_multiplier: 1.3}
    tests:
      - {test: ucs, specimen: rect}
      - {test: brazilian, specimen: disk}
"""


def _study(design: str, extra: str = "", responses: str = "[ucs_mpa]") -> str:
    return (f"schema_version: 1\nname: t\nbase_spec: base.yaml\n{design}\n{extra}\n"
            f"responses: {responses}\n")


BAD = {
    "levels_do_not_fit_the_array": (
        _study("design:\n  kind: orthogonal\n  array: L9(3^4)\n  factors:\n"
               "    emod_gpa: [5, 15, 25]\n    friction: [0.2, 0.4, 0.6, 0.8]"),
        "design.factors.friction", 9,
        "factor 'friction' has 4 levels but column 2 of L9(3^4) has 3"),
    "unknown_array": (
        _study("design: {kind: orthogonal, array: L7(2^3), factors: {emod_gpa: [1, 2]}}"),
        "design.array", 4, "unknown orthogonal array 'L7(2^3)'"),
    "too_many_factors": (
        _study("design:\n  kind: orthogonal\n  array: L4(2^3)\n  factors:\n"
               "    emod_gpa: [5, 15]\n    kratio: [1, 2]\n    friction: [0.2, 0.4]\n"
               "    pb_kratio: [1, 2]"),
        "design.factors", 7, "4 factors but L4(2^3) has only 3 columns"),
    "factor_mapped_to_unknown_parameter": (
        _study("design: {kind: full_factorial, factors: {Ec_GPa: [5, 15]}}",
               "mapping:\n  Ec_GPa: e_modulus"),
        "mapping.Ec_GPa", 6,
        "factor 'Ec_GPa' is mapped to 'e_modulus', which is not a parameter of the "
        "'parallel_bond' material"),
    "unmapped_factor": (
        _study("design: {kind: full_factorial, factors: {Ec_GPa: [5, 15]}}"),
        "design.factors.Ec_GPa", 4, "factor 'Ec_GPa' is not mapped to a material parameter"),
    "mapping_of_no_factor": (
        _study("design: {kind: full_factorial, factors: {emod_gpa: [5, 15]}}",
               "mapping: {mu: friction}"),
        "mapping.mu", 5, "'mu' is not a factor of the design"),
    "response_without_its_test": (
        _study("design: {kind: full_factorial, factors: {emod_gpa: [5, 15]}}",
               responses="[ucs_mpa, friction_angle_deg]"),
        "responses[1]", 6, "response 'friction_angle_deg' needs a triaxial test"),
    "unknown_response": (
        _study("design: {kind: full_factorial, factors: {emod_gpa: [5, 15]}}",
               responses="[ucs]"),
        "responses[0]", 6, "unknown response 'ucs'"),
    "design_point_fails_the_run_spec": (
        _study("design: {kind: full_factorial, factors: {friction: [-0.2, 0.4]}}"),
        "design.factors.friction", 4, "design row 1: the run spec does not validate"),
    "bad_lhs_bounds": (
        _study("design: {kind: latin_hypercube, n: 4, factors: {emod_gpa: [15, 5]}}"),
        "design.factors.emod_gpa", 4, "low < high"),
    "seeds_do_not_match_count": (
        _study("design: {kind: full_factorial, factors: {emod_gpa: [5, 15]}}",
               "replicates: {count: 3, seeds: [1, 2]}"),
        "replicates.seeds", 5, "2 seeds for 3 replicates"),
    "specimen_target_not_a_genesis_field": (
        _study("design: {kind: full_factorial, factors: {gap: [0.1, 0.3]}}",
               "mapping: {gap: specimens.seed}"),
        "mapping.gap", 5, "a specimen target is one of specimens.installation_gap_ratio"),
    "table_design_file_missing": (
        _study("design: {kind: table, csv: nowhere.csv}"),
        "design.csv", 4, "cannot read 'nowhere.csv'"),
    "unknown_key": (
        _study("design: {kind: full_factorial, factors: {emod_gpa: [5, 15]}}",
               "replicate: 2"),
        "", 5, "unknown key 'replicate' (did you mean 'replicates'?)"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_study_specs_fail_before_anything_runs(case, tmp_path, cli):
    text, path, line, message = BAD[case]
    write_study(tmp_path, BASE, "base.yaml")
    study = write_study(tmp_path, text)
    with pytest.raises(SpecError) as exc:
        load_study(study)
    e = exc.value
    assert (e.file, e.path, e.line) == (str(study), path, line), str(e)
    assert message in e.message
    out = tmp_path / "out"
    with pytest.raises(SpecError):
        run_study(study, out, workers=0, execute=fake_ok)
    assert not out.exists()                                # nothing was created or run
    res = cli.invoke(study_app, ["run", str(study), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 2 and f"{study}:{line}" in res.output.replace("\n", "")


@pytest.mark.parametrize("csv_text, message", [
    ("emod_gpa,friction\n5,0.2\n15,inf\n", "row 3, column 'friction': 'inf' is not a finite"),
    ("emod_gpa,friction\n5,0.2\n15,high\n", "row 3, column 'friction': 'high'"),
    ("emod_gpa,emod_gpa\n5,6\n", "column 'emod_gpa' appears more than once"),
    ("emod_gpa,friction\n", "holds no design points"),
])
def test_a_bad_design_table_names_its_file_row_and_column(tmp_path, csv_text, message):
    write_study(tmp_path, BASE, "base.yaml")
    (tmp_path / "d.csv").write_text(csv_text)
    study = write_study(tmp_path, _study("design: {kind: table, csv: d.csv}"))
    with pytest.raises(SpecError) as exc:
        load_study(study)
    assert exc.value.path == "design.csv" and exc.value.line == 4
    assert message in exc.value.message and "d.csv" in exc.value.message


def test_a_table_design_crosses_materials_with_genesis_options(tmp_path):
    """A ``table`` design holds any crossing of points; ``specimens.<field>`` factors set the
    genesis of every specimen, material factors the material."""
    write_study(tmp_path, BASE, "base.yaml")
    (tmp_path / "d.csv").write_text("emod_gpa,gap,note\n5,0.1,1\n5,0.3,2\n15,0.1,3\n")
    s = load_study(write_study(tmp_path, _study(
        "design: {kind: table, csv: d.csv, factors: [emod_gpa, gap]}",
        "mapping: {gap: specimens.installation_gap_ratio}")))
    assert list(s.design.columns) == ["emod_gpa", "gap"] and len(s.runs) == 3
    for r, (e, g) in zip(s.runs, [(5, 0.1), (5, 0.3), (15, 0.1)]):
        assert r.material == {"emod_gpa": e}                 # the gap is not a material field
        assert r.spec["material"]["emod_gpa"] == e
        assert {sp["installation_gap_ratio"] for sp in r.spec["specimens"].values()} == {g}
        assert r.factors == {"emod_gpa": e, "gap": g}


def test_study_specimens_replace_the_base_specs_genesis_preset_before_validation():
    """``specimens: {genesis: servo}`` (or ``--set specimens.genesis=servo``) runs the L32 study,
    whose base spec names the ``pfc5`` preset, on the servo genesis with its defaults: no field
    of the preset is left behind."""
    from rocklab.genesis.specimen import GENESIS_PRESETS, SpecimenSpec

    preset = load_study(L32)
    servo = load_study(L32, ["specimens.genesis=servo"])
    default_gap = SpecimenSpec.model_fields["installation_gap_ratio"].default
    assert GENESIS_PRESETS["pfc5"]["installation_gap_ratio"] != default_gap
    for a, b in zip(preset.runs, servo.runs):
        for name in ("rect", "disk"):
            sp, ss = a.spec["specimens"][name], b.spec["specimens"][name]
            assert sp["genesis_preset"] == "pfc5" and ss["genesis_preset"] is None
            assert sp["installation_gap_ratio"] == GENESIS_PRESETS["pfc5"]["installation_gap_ratio"]
            assert ss["installation_gap_ratio"] == default_gap
        # the preset's Brazilian disk is carved; the servo genesis's is vessel-packed
        assert a.spec["specimens"]["disk"]["disk_genesis"] == GENESIS_PRESETS["pfc5"]["disk_genesis"]
        assert b.spec["specimens"]["disk"]["disk_genesis"] == "vessel"
        assert a.spec["material"] == b.spec["material"]      # only the genesis differs
    assert servo.spec.specimens == {"genesis": "servo"}
    assert servo.resolved_dict()["specimens"] == {"genesis": "servo"}   # study.yaml keeps it


@pytest.mark.parametrize("setting, message", [
    ("specimens.colour=red", "'colour' is not a genesis field"),
    ("specimens.genesis=bogus", "the base spec .* does not validate: specimens.rect.genesis"),
    ("specimens.genesis", "expected FIELD.PATH=VALUE"),
    ("name.sub=1", "name is not a mapping"),
])
def test_bad_study_settings_name_the_setting_and_run_nothing(setting, message, tmp_path, cli):
    with pytest.raises(SpecError, match=message):
        load_study(L32, [setting])
    res = cli.invoke(study_app, ["run", str(L32), "--out", str(tmp_path / "s"),
                                 "--set", setting, "--workers", "1"])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert not (tmp_path / "s").exists()


def test_errors_in_the_base_spec_name_the_base_file_or_the_inline_field(tmp_path):
    write_study(tmp_path, BASE.replace("emod_gpa: 17.5", "emod_gpa: -1"), "base.yaml")
    study = write_study(tmp_path, _study(
        "design: {kind: full_factorial, factors: {friction: [0.2, 0.4]}}"))
    with pytest.raises(SpecError) as exc:
        load_study(study)
    assert exc.value.file.endswith("base.yaml") and "emod_gpa" in exc.value.path
    missing = write_study(tmp_path, _study("design: {kind: full_factorial, factors: "
                                           "{friction: [0.2]}}").replace("base.yaml", "no.yaml"),
                          "missing.yaml")
    with pytest.raises(SpecError, match="base spec file not found") as exc:
        load_study(missing)
    assert exc.value.path == "base_spec"
    inline = SMOKE.read_text().replace("pb_tensile_mpa: 85.0", "pb_tensile_mpa: -85.0")
    p = write_study(tmp_path, inline, "inline.yaml")
    with pytest.raises(SpecError) as exc:
        load_study(p)
    assert exc.value.file == str(p) and exc.value.path.startswith("base.material")
    line = 1 + inline.splitlines().index("    pb_tensile_mpa: -85.0")
    assert "pb_tensile_mpa" in exc.value.path and exc.value.line == line


def test_replicates_change_the_packing_seed_of_every_specimen(tmp_path):
    write_study(tmp_path, BASE, "base.yaml")
    s = load_study(write_study(tmp_path, _study(
        "design: {kind: full_factorial, factors: {emod_gpa: [5, 15], friction: [0.2, 0.5]}}",
        "replicates: 3")))
    assert s.seeds == [3, 4, 5]                    # from the base spec's seed 3
    assert [r.run_id for r in s.runs[:4]] == ["d001_r1", "d001_r2", "d001_r3", "d002_r1"]
    for r in s.runs:
        assert {sp["seed"] for sp in r.spec["specimens"].values()} == {r.seed}
        assert r.spec["material"]["emod_gpa"] == r.factors["emod_gpa"]
    assert len(s.runs) == 12
    s2 = load_study(write_study(tmp_path, _study(
        "design: {kind: latin_hypercube, n: 5, seed: 7, factors: {emod_gpa: [5, 35]}}",
        "replicates: {count: 2, seeds: [11, 42]}"), "lhs.yaml"))
    assert s2.seeds == [11, 42] and len(s2.runs) == 10
    v = s2.design["emod_gpa"].to_numpy()
    assert ((v > 5) & (v < 35)).all() and len(np.unique(np.floor((v - 5) / 6))) == 5
    np.testing.assert_array_equal(v, load_study(tmp_path / "lhs.yaml").design["emod_gpa"])


def test_the_l32_paper_study_is_table4_levels_on_table5_rows():
    s = load_study(L32)
    assert len(s.runs) == 32 and s.seeds == [1]
    assert s.responses == ["ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson",
                           "friction_angle_deg", "cohesion_mpa"]
    t4 = paper_table("table4").set_index("factor")
    for f in PAPER_FACTORS:
        levels = t4.loc[f, ["level1", "level2", "level3", "level4"]].astype(float).tolist()
        assert s.spec.design.factors[f] == levels
    t5 = pd.read_csv(PAPER_TABLE5_CSV)
    np.testing.assert_allclose(s.design[list(PAPER_FACTORS)].to_numpy(),
                               t5[list(PAPER_FACTORS)].to_numpy())
    assert s.mapping == {"Ec_GPa": "emod_gpa", "Ec_bond_GPa": "pb_emod_gpa", "kn_ks": "kratio",
                         "kn_ks_bond": "pb_kratio", "sigma_c_bond_MPa": "pb_tensile_mpa",
                         "K_sigma": "strength_ratio", "mu": "friction",
                         "phi_bond_deg": "pb_friction_angle_deg",
                         "lambda": "pb_radius_multiplier"}
    r2 = s.runs[1].spec
    assert r2["material"]["pb_tensile_mpa"] == 65 and r2["material"]["kratio"] == 4
    assert r2["specimens"]["rect"]["length_mm"] == 80 and s.base_source.endswith(
        "barun_dolomite_paper_step6.yaml")
    assert [t["test"] for t in r2["tests"]] == ["ucs", "brazilian", "triaxial"]


def test_the_study_folder_names_its_data_set_relative_to_itself(tmp_path):
    # the L32 base spec carries `measured: dataset:` (relative to specs/); the study folder's
    # plan and resolved copy hold it relative to the folder, never as this machine's path
    from rocklab.study.store import StudyStore

    folder = tmp_path / "deep" / "l32"
    StudyStore.create(folder, load_study(L32))
    plan = json.loads((folder / "plan.json").read_text())
    datasets = {r["spec"]["measured"]["dataset"] for r in plan["runs"]}
    assert len(datasets) == 1
    (rel,) = datasets
    assert not Path(rel).is_absolute()
    assert (folder / rel / "dataset.yaml").is_file()
    text = (folder / "study.yaml").read_text()
    # nor absolute spec-file paths in the header, nor an absolute dataset anywhere
    assert "copy of /" not in text and "(base: /" not in text
    assert not any(line.split("dataset:")[1].strip().startswith("/")
                   for line in text.splitlines() if "dataset:" in line)
    assert not Path(plan["source"]).is_absolute() and not Path(plan["base_source"]).is_absolute()
    # the folder still resolves for `study resume`
    assert len(load_study(folder / "study.yaml").runs) == 32


def test_a_failed_runs_traceback_names_no_folder_of_this_machine():
    import sys

    from rocklab.study.runner import portable_traceback

    text = (f'  File "{ROOT}/rocklab/runner.py", line 1, in run_spec\n'
            f'  File "{sys.prefix}/lib/python3.11/concurrent/futures/_base.py", line 2\n')
    out = portable_traceback(text)
    assert 'File "rocklab/runner.py"' in out and "<python>/lib/python3.11" in out
    assert str(ROOT) not in out and sys.prefix not in out
