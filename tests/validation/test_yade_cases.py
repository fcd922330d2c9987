"""rocklab vs YADE 2023.02a on identical specimens (issue 4), CI sizes.

The whole comparison (``rocklab.validation_yade.run_all('ci')``) runs once per module, YADE in a
background process while rocklab runs (a few minutes on 2 cores); the tests then check the rows
of each case. A missing ``yade`` executable fails the module in CI (``$CI`` set) and skips it
locally.
"""
import os
import shutil

import pytest

from rocklab import validation_yade as V

pytestmark = [pytest.mark.yade, pytest.mark.slow]


def _require_yade():
    if shutil.which(os.environ.get("ROCKLAB_YADE", "yade")) is None:
        msg = ("YADE not installed (apt-get install yade / .ci/install_yade.sh): the rocklab <-> "
               "YADE cross-check cannot run")
        if os.environ.get("CI"):
            pytest.fail(msg + " -- YADE is required in CI")
        pytest.skip(msg)


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    _require_yade()
    out = tmp_path_factory.mktemp("yade_validation")
    return V.run_all("ci", out, figures=False, log=lambda s: None)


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


def test_case3_bonded_elastic(rows):
    sel = _case(rows, "3 ")
    e_rows = [r for r in sel if r["quantity"].startswith("E from") and "bracket" not in r["case"]]
    nu_rows = [r for r in sel if r["quantity"].startswith("nu")]
    assert e_rows and all(r["tolerance_percent"] == 1.0 for r in e_rows)
    assert nu_rows and all(r["tolerance_percent"] == 3.0 for r in nu_rows)
    assert len([r for r in sel if "bracket" in r["case"]]) == 2
    assert all(r["passed"] for r in sel), _report(sel)


def test_missing_yade_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("ROCKLAB_YADE", "yade-does-not-exist-here")
    with pytest.raises(V.YadeNotFoundError, match="not found on PATH"):
        V.find_yade()
