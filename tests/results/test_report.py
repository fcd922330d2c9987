"""Issue 29 item 5: one self-contained HTML page per result (run, calibration, diagnosis,
study), `rocklab report`, and the page in a real headless browser."""
import json
import os
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from rocklab.cli import app
from rocklab.results.report import ReportError, report_kind, write_report
from rocklab.results.store import write_run, write_summary_json


class _Page(HTMLParser):
    """Tags, SVG roots and external references of a page."""

    def __init__(self):
        super().__init__()
        self.svgs = 0
        self.depth = 0
        self.external = []
        self.tags = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "svg":
            if self.depth == 0:
                self.svgs += 1
            self.depth += 1
        for k, v in attrs:
            if k in ("src", "href") and v and re.match(r"(https?:)?//", v):
                self.external.append(v)

    def handle_endtag(self, tag):
        if tag == "svg":
            self.depth -= 1


def _parse(path):
    p = _Page()
    p.feed(Path(path).read_text(encoding="utf-8"))
    return p


@pytest.fixture
def run_dir(tmp_path, make_run):
    d = tmp_path / "run"
    d.mkdir()
    run = make_run()
    run.summary["ucs_mpa_sd"] = 2.5
    write_run(d / "result.h5", run)
    write_summary_json(d / "result.h5", d / "summary.json", comparison=[
        {"property": "ucs_mpa", "measured": 85.0, "simulated": 80.0, "simulated_sd": 2.5,
         "error_percent": -5.88}])
    return d


@pytest.mark.slow
def test_run_report(run_dir):
    page = write_report(run_dir)
    assert page == run_dir / "report.html" and report_kind(run_dir) == "run"
    text = page.read_text(encoding="utf-8")
    p = _parse(page)
    assert p.svgs >= 10  # every figure inline
    assert p.external == [] and "<script" not in text and "<link" not in text  # self-contained
    assert p.depth == 0
    for needle in ("Properties", "measured against simulated", "ucs_mpa", "MPa", "GPa",
                   "seed sd", "2.5", "85", "quasi-static checks", "force_imbalance_at_half_peak",
                   "loading may be too fast: example", "Provenance", "spec_hash",
                   "Spec (resolved, exactly what ran)", "stress thresholds",
                   "0_ucs_failure_frames", "1_triaxial_mohr"):
        assert needle in text, needle


def test_summary_only_run_folder(run_dir):
    (run_dir / "result.h5").unlink()
    p = _parse(write_report(run_dir))
    assert p.svgs == 0
    assert "ucs_mpa" in (run_dir / "report.html").read_text()


def test_calibration_diagnosis_study_folders(tmp_path):
    cal = tmp_path / "cal"
    cal.mkdir()
    (cal / "calibration.json").write_text(json.dumps({
        "dataset": "data/granite", "model": "parallel_bond", "converged": True,
        "fidelity": "fast", "seeds": [1, 2], "n_simulated_tests": 12,
        "final_params": {"pb_tensile_mpa": 80.0}, "seed_spread": {"ucs_mpa": 1.5},
        "comparison": [{"property": "ucs_mpa", "measured": 100.0, "simulated": 98.0,
                        "seed_std": 1.5, "error_percent": -2.0, "decides": True}],
        "families": {"parallel_bond": {"converged": True, "n_simulated_tests": 12}}}))
    (cal / "material.yaml").write_text("material: {model: parallel_bond}\n")
    page = write_report(cal)
    assert report_kind(cal) == "calibration"
    text = page.read_text()
    assert "pb_tensile_mpa" in text and "Measured against calibrated" in text
    assert _parse(page).svgs == 1

    diag = tmp_path / "diag"
    diag.mkdir()
    (diag / "findings.json").write_text(json.dumps({
        "dataset": "granite", "results": [{"effect": "tension_too_high", "detected": True,
                                           "reason": "TS/UCS 0.3 against 0.07"}],
        "extensions": []}))
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [0, 1])
    fig.savefig(diag / "effect.png")
    (diag / "report.md").write_text("# diagnosis\n")
    page = write_report(diag)
    assert report_kind(diag) == "diagnosis"
    assert "tension_too_high" in page.read_text() and _parse(page).svgs == 1
    assert "data:image/png;base64," in page.read_text()

    study = tmp_path / "study"
    (study / "runs").mkdir(parents=True)
    (study / "study.yaml").write_text("name: s\n")
    (study / "runs" / "r1.json").write_text(json.dumps({"status": "ok"}))
    (study / "results.csv").write_text("run_id,ucs_mpa\nr1,80.0\n")
    page = write_report(study)
    assert report_kind(study) == "study"
    assert "results.csv (1 rows)" in page.read_text() and "status ok" in page.read_text()

    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ReportError, match="not a run"):
        write_report(empty)


@pytest.mark.slow
def test_report_cli(run_dir, tmp_path, cli):
    res = cli.invoke(app, ["report", str(run_dir), "--out", str(tmp_path / "page.html")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "page.html").stat().st_size > 10000
    empty = tmp_path / "nothing"
    empty.mkdir()
    res = cli.invoke(app, ["report", str(empty)])
    assert res.exit_code == 2
    assert cli.invoke(app, ["report", str(tmp_path / "missing")]).exit_code == 2


# ---------------------------------------------------------------------------------------------
# the page in a real browser

@pytest.mark.slow
@pytest.mark.browser
def test_report_in_headless_chromium(run_dir, tmp_path, browser):
    page = write_report(run_dir)
    n_figs = _parse(page).svgs
    probe, stderr = browser.probe(page)
    assert probe["errors"] == []
    assert "Uncaught" not in stderr  # JS errors chromium logs to stderr
    assert len(probe["svgs"]) == n_figs >= 10
    for s in probe["svgs"]:  # every figure renders: a size and drawing elements
        assert s["w"] > 50 and s["h"] > 50 and s["n"] > 5, s
    # and the page prints
    data = browser.pdf(page)
    assert data[:5] == b"%PDF-"
    pages = len(re.findall(rb"/Type\s*/Page(?!s)", data))
    assert pages > 1 or len(data) > 10_000
