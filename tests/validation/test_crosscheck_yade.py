"""rocklab vs YADE 2023.02a on identical specimens (issue 4), CI sizes.

The whole comparison (``rocklab.crosscheck.yade.run_all('ci')``) runs once per module, YADE in a
background process while rocklab runs (19 CPU minutes, 10 min wall on a quiet 2-core host,
2026-12-25; each of the biaxial ensemble's 15 YADE runs, 3 packings x 5, about 1 CPU minute); the tests then check the rows
of each case, and that the fresh run reproduces the committed ``validation/yade/ci/results.json``
within every row's tolerance. A missing ``yade`` executable fails the module in CI (``$CI`` set)
and skips it locally.
"""
import os
import shutil
from pathlib import Path

import pytest

from rocklab.crosscheck import yade as V

pytestmark = [pytest.mark.yade, pytest.mark.slow]

COMMITTED = Path(__file__).resolve().parents[2] / "validation" / "yade" / "ci" / "results.json"


def _require_yade():
    if shutil.which(os.environ.get("ROCKLAB_YADE", "yade")) is None:
        msg = ("YADE not installed (apt-get install yade / .ci/install_yade.sh): the rocklab <-> "
               "YADE cross-check cannot run")
        if os.environ.get("CI"):
            pytest.fail(msg + " -- YADE is required in CI")
        pytest.skip(msg)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    _require_yade()
    out = tmp_path_factory.mktemp("yade_validation")
    rows = V.run_all("ci", out, figures=True, log=lambda s: None)
    return rows, V.load_results(out / "results.json")


@pytest.fixture(scope="module")
def rows(run):
    return run[0]


def _case(rows, prefix):
    sel = [r for r in rows if r["case"].startswith(prefix)]
    assert sel, f"no rows for case {prefix}"
    return sel


def _report(sel):
    return "\n".join(
        f"{r['case']} | {r['quantity']}: rocklab {r['rocklab']}, yade {r['yade']}, closed "
        f"{r['closed_form']}, diff {r['difference_percent']} % (tol {r['tolerance_percent']} %)"
        for r in sel if not r["passed"])


def test_case1_two_particles(rows):
    sel = _case(rows, "1 ")
    assert {r["case"].split("/")[1] for r in sel} == {"tension", "shear", "shear_compression", "bending"}
    assert all(r["passed"] for r in sel), _report(sel)
    # the stated agreement: 0.1 % against YADE and against the closed forms
    assert all(r["tolerance_percent"] == 0.1 for r in sel)


def test_case2_assemblies(rows):
    sel = _case(rows, "2 ")
    assert any("confined" in r["case"] for r in sel) and any("biaxial" in r["case"] for r in sel)
    confined = [r for r in sel if "constrained modulus" in r["quantity"]]
    assert len(confined) >= 3 and all(r["tolerance_percent"] == 2.0 for r in confined)
    assert all(r["passed"] for r in sel), _report(sel)


def test_setup_rows_are_labelled_not_validation(rows):
    setup = [r for r in rows if r["role"] == "setup"]
    assert setup and all("start of loading" in r["quantity"] for r in setup)
    assert all(r["role"] == "validation" for r in rows if "start of loading" not in r["quantity"])


def test_biaxial_tolerances_at_most_5_percent_and_resolved(run):
    rows, doc = run
    sel = [r for r in rows if "biaxial" in r["case"]]
    assert len(sel) >= 5 and all(r["tolerance_percent"] <= 5.0 for r in sel)
    # the chaos band (3 sd of the difference under identical equations) must sit below the
    # tolerance, else the check cannot resolve it
    for key, m in doc["meta"]["biaxial"]["metrics"].items():
        assert m["chaos_band_percent"] < m["tolerance_percent"], (key, m)


def test_case3_bonded_elastic(rows):
    sel = _case(rows, "3 ")
    e_rows = [r for r in sel if r["quantity"].startswith("E from")]
    nu_rows = [r for r in sel if r["quantity"].startswith("nu")]
    assert e_rows and all(r["tolerance_percent"] == 1.0 for r in e_rows)
    assert nu_rows and all(r["tolerance_percent"] == 3.0 for r in nu_rows)
    # mu = 0.5: a real YADE counterpart (bilinear_mu), not a bracket
    mu = [r for r in sel if "mu=0.5" in r["case"]]
    assert len(mu) == 3 and not any("bracket" in r["case"] for r in sel)
    assert all(r["passed"] for r in sel), _report(sel)


def test_raw_file_records_the_commit(run):
    meta = run[1]["meta"]
    assert meta["rocklab_commit"] is None or len(meta["rocklab_commit"]) == 40
    assert meta["sizes"] == "ci"


def test_committed_ci_results_are_not_stale(run):
    """The committed validation/yade/ci/results.json is reproduced by this run (the
    ``rocklab validate yade --size ci --check validation/yade/ci/results.json`` check)."""
    committed = V.load_results(COMMITTED)
    msgs = V.check_against(committed, run[1])
    assert not msgs, "stale committed figures:\n" + "\n".join(msgs)


def test_missing_yade_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("ROCKLAB_YADE", "yade-does-not-exist-here")
    with pytest.raises(V.YadeNotFoundError, match="not found on PATH"):
        V.find_yade()
