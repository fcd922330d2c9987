"""The YADE cross-check runs from an installed package: its YADE-side script is package data
found through importlib.resources, its default output is under runs/, and the staleness check
names the row, both values and the tolerance. No YADE needed."""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from rocklab.crosscheck import yade as V

REPO = Path(__file__).resolve().parents[2]


def test_yade_script_is_package_data():
    ref = V.runner_resource()
    assert ref.is_file()
    with V.runner_path() as p:
        assert p.is_file() and p.name == "yade_runner.py"
        pkg_dir = Path(V.__file__).resolve().parent
        assert p.resolve().is_relative_to(pkg_dir)  # inside the package, not validation/
        assert "def run_bonded" in p.read_text()
    assert not (REPO / "validation" / "yade" / "yade_runner.py").exists()


def test_pyproject_ships_the_yade_script():
    import fnmatch
    import tomllib

    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())
    pats = cfg["tool"]["setuptools"]["package-data"]["rocklab.crosscheck.yade"]
    assert any(fnmatch.fnmatch("/".join(V.execute.RUNNER_RESOURCE), p) for p in pats)


@pytest.mark.slow
def test_yade_script_found_in_a_built_wheel(tmp_path):
    """Build a wheel from a copy of the sources, install it into an empty folder, and find the
    script through importlib.resources with only that installation (no checkout) on the path."""
    src = tmp_path / "src"
    shutil.copytree(REPO / "rocklab", src / "rocklab", ignore=shutil.ignore_patterns("__pycache__"))
    for f in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / f, src / f)
    wheels = tmp_path / "wheels"
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
                           str(src)], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        pytest.skip(f"cannot build a wheel here: {proc.stderr[-500:]}")
    (whl,) = wheels.glob("rocklab-*.whl")
    assert "rocklab/crosscheck/yade/yade_side/yade_runner.py" in zipfile.ZipFile(whl).namelist()
    site = tmp_path / "site"
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                           str(whl)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    code = ("import rocklab, rocklab.crosscheck.yade as V\n"
            "assert rocklab.__file__.startswith(%r), rocklab.__file__\n"
            "with V.runner_path() as p:\n"
            "    print(p.is_file(), 'def run_bonded' in p.read_text())\n" % str(site))
    env = dict(os.environ, PYTHONPATH=str(site), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                         env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["True", "True"]


def test_validate_yade_out_defaults_under_runs():
    import inspect

    from rocklab.cli.validate import yade

    default = inspect.signature(yade).parameters["out"].default.default
    assert Path(default).parts[0] == "runs"
    assert inspect.signature(V.run_all).parameters["out_dir"].default.startswith("runs/")


def _doc(rows, sizes="ci"):
    return {"schema": "rocklab.crosscheck.yade/2", "meta": {"sizes": sizes, "wall_s": 1.0}, "rows": rows}


def _r(quantity, rocklab, yade, tol, passed=True, diff=None):
    return {"case": "2 assembly/biaxial ensemble of 3", "quantity": quantity, "role": "validation",
            "rocklab": rocklab, "yade": yade, "closed_form": None,
            "difference_percent": 100 * (rocklab - yade) / yade if diff is None else diff,
            "tolerance_percent": tol, "passed": passed, "diff_closed_form_percent": None, "note": ""}


def test_check_names_row_values_and_tolerance():
    committed = _doc([_r("q avg [Pa]", 100.0, 101.0, 5.0), _r("E [Pa]", 10.0, 10.0, 1.0)])
    fresh = _doc([_r("q avg [Pa]", 100.0, 101.0, 5.0), _r("E [Pa]", 10.5, 10.0, 1.0, passed=False)])
    assert V.check_against(committed, committed) == []
    msgs = V.check_against(committed, fresh)
    assert msgs and all("E [Pa]" in m for m in msgs)
    assert any("committed 10.0" in m and "fresh 10.5" in m and "tolerance 1 %" in m for m in msgs)
    # a row gone or new is stale too
    assert any("not produced" in m for m in V.check_against(committed, _doc(committed["rows"][:1])))


def test_cli_check_rejects_a_foreign_file(tmp_path, cli):
    from rocklab.cli import app

    bad = tmp_path / "results.json"
    bad.write_text(json.dumps({"rows": []}))
    res = cli.invoke(app, ["validate", "yade", "--check", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2


def test_render_from_raw_file(tmp_path):
    rows = [_r("q avg [Pa]", 100.0, 101.0, 5.0),
            dict(_r("sig_yy at start of loading [Pa]", 1.0, 1.0, 2.0), role="setup")]
    meta = {"sizes": "ci", "wall_s": 3.0, "rocklab_git": "abc1234", "yade_version": "2023.02a"}
    V.write_results(rows, tmp_path, meta)
    md = (tmp_path / "results.md").read_text()
    assert "abc1234" in md and "Set-up checks (not validation)" in md
    assert "1 of 1 validation checks passed" in md
    assert V.load_results(tmp_path / "results.json")["rows"] == rows


COMMITTED = REPO / "validation" / "yade" / "ci" / "results.json"


def test_committed_ci_raw_file():
    """The committed CI raw file records a clean commit, passes, and states tolerances <= 5 % for
    the biaxial rows with the chaos band below them (the fresh-run comparison is in
    test_crosscheck_yade.py, which needs YADE)."""
    doc = V.load_results(COMMITTED)
    meta, rows = doc["meta"], doc["rows"]
    assert meta["sizes"] == "ci" and len(meta["rocklab_commit"]) == 40 and meta["rocklab_dirty"] is False
    assert rows and all(r["passed"] for r in rows)
    assert all(r["tolerance_percent"] <= 5.0 for r in rows if "biaxial" in r["case"])
    assert all(m["chaos_band_percent"] < m["tolerance_percent"] for m in meta["biaxial"]["metrics"].values())
    assert {r["role"] for r in rows} == {"validation", "setup"}


def test_committed_tables_are_renderings_of_the_raw_files(tmp_path):
    """results.md / results.csv beside the raw file are exactly what render() makes of it, and the
    top-level index is what write_index() makes: no table can drift from its raw file."""
    shutil.copy(COMMITTED, tmp_path / "results.json")
    V.render(tmp_path / "results.json")
    # the check command in the header names the committed path; compare the rest
    committed_md = (COMMITTED.parent / "results.md").read_text().splitlines()
    fresh_md = (tmp_path / "results.md").read_text().splitlines()
    assert [l for l in committed_md if "--check" not in l] == [l for l in fresh_md if "--check" not in l]
    assert (COMMITTED.parent / "results.csv").read_text() == (tmp_path / "results.csv").read_text()
    idx = tmp_path / "idx"
    (idx / "ci").mkdir(parents=True)
    shutil.copy(COMMITTED, idx / "ci" / "results.json")
    assert V.write_index(idx).read_text() == (REPO / "validation" / "yade" / "results.md").read_text()
