"""Run files: round trip, crash-safe status, no overwrite, units, summary.json, show table."""
import json
import math

import h5py
import numpy as np
import pytest

from rocklab.results.store import (
    RunRecord,
    RunWriter,
    format_summary,
    read_run,
    read_status,
    summary_json,
    unit_of,
    write_run,
    write_summary_json,
)


def assert_same(a, b, path="run"):
    """Deep equality with arrays compared by dtype and value (NaN == NaN)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, path
        assert a.dtype == b.dtype, f"{path}: {a.dtype} != {b.dtype}"
        if a.dtype.kind == "f":
            np.testing.assert_array_equal(a, b, err_msg=path)
        else:
            assert (a == b).all(), path
    elif isinstance(a, dict):
        assert isinstance(b, dict), path
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b), path
        for f in a.__dataclass_fields__:
            assert_same(getattr(a, f), getattr(b, f), f"{path}.{f}")
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), path
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"
        assert type(a) is type(b) or (isinstance(a, (int, float)) and isinstance(b, (int, float))), path


def test_round_trip_equality(tmp_path, run_record):
    path = write_run(tmp_path / "run.h5", run_record)
    back = read_run(path)
    assert isinstance(back, RunRecord)
    assert_same(run_record, back)
    assert back.status == "complete" and back.error is None


def test_layout_and_units(run_file):
    with h5py.File(run_file, "r") as f:
        assert f.attrs["status"] == "complete"
        assert "spec_yaml" in f["provenance"] and "demo" in f["provenance/spec_yaml"].asstr()[()]
        t = f["tests/0_ucs"]
        assert t["curves/axial_stress_mpa"].attrs["unit"] == "MPa"
        assert t["curves/axial_strain"].attrs["unit"] == "1"
        assert t["curves/lateral_strain"].attrs["unit"] == "1"
        assert t["curves/top_force_n"].attrs["unit"] == "N"
        assert t["curves/kinetic_energy_j"].attrs["unit"] == "J"
        assert t["curves/time_s"].attrs["unit"] == "s"
        assert t["curves/n_cracks_tensile"].attrs["unit"] == "1"
        assert t["cracks/x_m"].attrs["unit"] == "m"
        assert t["cracks/mode"].attrs["unit"] == "1"
        assert t["frames/peak/vx"].attrs["unit"] == "m/s"
        assert t["frames/peak/bond_normal_force_n"].attrs["unit"] == "N"
        assert t["summary"].attrs["ucs_mpa"] == 80.0
        assert t["checks"].attrs["force_imbalance_at_half_peak"] == 0.004
        assert json.loads(t["params"].asstr()[()])["specimen"] == "s1"
        tri = f["tests/1_triaxial"]
        assert tri["curves/c5_axial_stress_mpa"].attrs["unit"] == "MPa"
        assert set(tri["frames"]) == {"c5_start", "c20_end"}
        assert f["specimens/s1/x"].attrs["unit"] == "m"


@pytest.mark.parametrize("key, unit", [
    ("axial_stress_mpa", "MPa"), ("c5_axial_stress_mpa", "MPa"), ("top_force_n", "N"),
    ("strain_energy_j", "J"), ("time_s", "s"), ("x_m", "m"), ("axial_strain", "1"),
    ("c10_lateral_strain", "1"), ("n_cracks_shear", "1"), ("young_gpa", "GPa"),
    ("friction_angle_deg", "deg"), ("moment_nm", "N m"), ("platen_velocity_m_s", "m/s"),
    ("peak_load_kn_per_m", "kN/m"), ("poisson", "1"), ("mode", "1"), ("mystery", ""),
])
def test_unit_of(key, unit):
    assert unit_of(key) == unit


def test_no_overwrite_without_force(tmp_path, run_record, make_run):
    path = tmp_path / "run.h5"
    write_run(path, run_record)
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match="run.h5"):
        write_run(path, run_record)
    with pytest.raises(FileExistsError, match=str(path)):
        RunWriter(path)
    assert path.read_bytes() == before
    other = make_run()
    other.seed = 99
    write_run(path, other, force=True)
    assert read_run(path).seed == 99


def test_status_on_exception_is_failed(tmp_path, make_ucs):
    path = tmp_path / "run.h5"
    with pytest.raises(RuntimeError):
        with RunWriter(path, spec_resolved={"a": 1}, seed=3) as w:
            assert read_status(path)[0] == "incomplete"  # marked before any test
            w.add_test(make_ucs())
            # the finished test is already on disk, the run is not
            back = read_run(path)
            assert back.status == "incomplete" and len(back.tests) == 1
            raise RuntimeError("engine blew up")
    status, error = read_status(path)
    assert status == "failed"
    assert "engine blew up" in error and "RuntimeError" in error
    back = read_run(path)
    assert back.status == "failed" and len(back.tests) == 1
    assert back.provenance["finished"] is not None


def test_keyboard_interrupt_leaves_incomplete(tmp_path, make_ucs):
    path = tmp_path / "run.h5"
    with pytest.raises(KeyboardInterrupt):
        with RunWriter(path) as w:
            w.add_test(make_ucs())
            raise KeyboardInterrupt
    status, error = read_status(path)
    assert status == "incomplete" and "KeyboardInterrupt" in error
    assert len(read_run(path).tests) == 1


def test_hard_kill_never_looks_finished(tmp_path, make_ucs):
    """A writer that never reaches close (process killed) leaves 'incomplete' on disk."""
    path = tmp_path / "run.h5"
    w = RunWriter(path)
    w.add_test(make_ucs())
    # read while still open for writing is not possible on all HDF5 builds; inspect via a copy
    w._file().flush()
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    assert read_status(copy)[0] == "incomplete"
    w.close(ok=True)
    assert read_status(path) == ("complete", None)
    w.close(ok=True)  # no-op


def test_close_not_ok_marks_failed(tmp_path, make_ucs):
    path = tmp_path / "run.h5"
    w = RunWriter(path)
    w.close(ok=False, error="ucs: specimen missing")
    assert read_status(path) == ("failed", "ucs: specimen missing")
    with pytest.raises(ValueError):
        w.add_test(make_ucs())


def test_clean_exit_completes(tmp_path, make_ucs):
    path = tmp_path / "run.h5"
    with RunWriter(path, spec_resolved={"x": [1, 2]}, seed=5) as w:
        w.add_test(make_ucs())
        w.set_summary({"ucs_mpa": 80.0})
    back = read_run(path)
    assert back.status == "complete" and back.seed == 5 and back.summary == {"ucs_mpa": 80.0}
    assert back.spec_resolved == {"x": [1, 2]} and len(back.spec_hash) == 64
    for key in ("rocklab", "numba", "numpy", "python", "host", "started", "finished", "plugins"):
        assert key in back.provenance


def test_write_run_keeps_incomplete_status(tmp_path, make_run):
    run = make_run(status="incomplete")
    run.error = "interrupted: KeyboardInterrupt"
    write_run(tmp_path / "r.h5", run)
    assert read_status(tmp_path / "r.h5") == ("incomplete", "interrupted: KeyboardInterrupt")


def test_summary_json_nan_to_null(tmp_path, run_file):
    s = summary_json(run_file)
    text = json.dumps(s, allow_nan=False)  # strict JSON: would raise on NaN
    assert s["properties"]["ucs_mpa"] == 80.0
    assert s["properties"]["cohesion_mpa"] is None  # NaN in the run summary
    assert s["properties"]["friction_angle_deg"] == 27.0  # from the triaxial test
    assert "poisson" in s["properties"] and s["properties"]["poisson"] is None
    assert "tensile_strength_mpa" not in s["properties"]
    assert [t["test"] for t in s["tests"]] == ["ucs", "triaxial"]
    assert s["tests"][0]["summary"]["poisson"] is None
    assert set(s["tests"][0]) == {"test", "params", "summary", "checks", "warnings", "wall_s",
                                  "steps"}
    assert s["status"] == "complete" and s["seed"] == 7 and len(s["spec_hash"]) == 64
    assert s["provenance"]["plugins"][0]["name"] == "ucs"
    assert "NaN" not in text
    out = write_summary_json(run_file, tmp_path)
    assert out.name == "summary.json" and json.loads(out.read_text()) == s


def test_format_summary(run_record):
    text = format_summary(run_record)
    assert "ucs_mpa" in text and "80" in text and "MPa" in text
    assert "UCS [MPa]" in text and "θ [°]" in text  # the property with its unit (issue 29)
    assert "triaxial" in text and "friction_angle_deg" in text
    assert "status: complete" in text
    assert "warning: loading may be too fast" in text
    assert "\x1b[" not in text  # plain text, no ANSI codes


def test_provenance_names_the_commit_the_numbers_came_from():
    """Every run's provenance carries the git commit of the rocklab checkout it ran from (and
    whether rocklab/ differed from it), so a committed figure names the code that made it."""
    import subprocess
    from pathlib import Path

    from rocklab.results.store import collect_provenance

    repo = Path(__file__).resolve().parents[2]
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True,
                          text=True).stdout.strip()
    prov = collect_provenance([])
    if not head:  # pragma: no cover - a source tree without git
        assert prov["rocklab_commit"] is None
        return
    assert prov["rocklab_commit"] == head and len(head) == 40
    assert isinstance(prov["rocklab_dirty"], bool)
