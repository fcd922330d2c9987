"""The report a rock engineer reads (issue 14, deliverable 7): the answer first, one figure per
finding with the test statistic and the held-out gain in its caption. Closed form, no engine."""
from __future__ import annotations

import json

import numpy as np

from rocklab.analysis.diagnosis import Diagnosis, MeasuredView, SimulatedSet, run_effects
from rocklab.analysis.diagnosis.gain import cross_validated_gain
from rocklab.analysis.diagnosis.report import write_diagnosis
from rocklab.analysis.synthetic import BlindProgramme, blind_dataset, surrogate_runs

CONF = (10.0, 20.0, 30.0, 40.0, 50.0)


def _diagnosis(tmp_path, reach: dict, **hidden) -> Diagnosis:
    ds = blind_dataset(tmp_path / "data", BlindProgramme(confinements=CONF, **hidden), seed=3)
    meas = MeasuredView.from_dataset(ds)
    base = SimulatedSet({}, surrogate_runs(ucs_mpa=85.0, young_gpa=46.0, friction_angle_deg=34.0,
                                           confinements=CONF, seed=1), "surrogate")
    return Diagnosis("synthetic", "surrogate", base.seeds, {}, "closed form",
                     run_effects(meas, base, design_ranges=reach),
                     base, meas)


def test_report_leads_with_the_answer_and_has_one_captioned_figure_per_finding(tmp_path,
                                                                               paper_table5_reach):
    d = _diagnosis(tmp_path, paper_table5_reach, envelope_law="hoek_brown", envelope_shape=25.0,
                   n_ucs_peaks=2)
    assert [r.effect for r in d.findings] == ["envelope_curvature"]
    # an extended model that follows the measured curvature, and a real cross-validation of it
    ext = SimulatedSet({}, surrogate_runs(ucs_mpa=100.0, young_gpa=40.0, friction_angle_deg=40.0,
                                          confinements=CONF, seed=2), "surrogate")
    rng = np.random.default_rng(0)
    loss = np.column_stack([rng.uniform(50, 60, 6), rng.uniform(5, 10, 6)])
    cv = cross_validated_gain(loss, candidates=[0.0, 0.4])
    d.extensions.append({"effect": "envelope_curvature", "findings": ["envelope_curvature"],
                         "parameters": {"rolling_friction": 0.4}, "cross_validation": cv,
                         "held_out_gain": cv["held_out_gain"], "verdict": "gain survives"})
    d.extended["envelope_curvature"] = {"before": d.simulated, "after": ext}
    files = write_diagnosis(d, tmp_path / "out")
    names = [f.name for f in files]
    assert "finding_envelope_curvature.png" in names
    assert sum(n.startswith("finding_") for n in names) == len(d.findings)
    assert (tmp_path / "out" / "finding_envelope_curvature.png").stat().st_size > 10_000
    report = (tmp_path / "out" / "report.md").read_text()
    lines = report.splitlines()
    assert lines[0].startswith("# Diagnosis") and lines[2] == "## Answer"
    answer = lines[4]
    assert answer.startswith("- **envelope_curvature**") and "Cause:" in answer and "Fix:" in answer
    assert "cross-validated held-out gain" in answer and "survives" in answer
    cap = report.split("![envelope_curvature](finding_envelope_curvature.png)")[1].split("\n")[2]
    assert "weighted LR test t =" in cap and "Holm-adjusted p" in cap
    assert f"[{cv['ci'][0]:.3g}, {cv['ci'][1]:.3g}]" in cap
    # the JSON keeps its shape and carries no simulation objects
    doc = json.loads((tmp_path / "out" / "findings.json").read_text())
    assert [f["effect"] for f in doc["findings"]] == ["envelope_curvature"]
    assert {"cause", "extension", "extension_contact_model", "evidence"} <= set(doc["findings"][0])


def test_report_without_findings_says_so_first(tmp_path, paper_table5_reach):
    d = _diagnosis(tmp_path, paper_table5_reach)
    assert d.findings == []
    write_diagnosis(d, tmp_path / "out")
    report = (tmp_path / "out" / "report.md").read_text().splitlines()
    assert report[2] == "## Answer" and report[4].startswith("The simulation shows none")
    assert "crack_closure" in report[4] and "envelope_curvature" in report[4]


def test_a_curvature_not_found_says_what_the_data_would_have_found(tmp_path, paper_table5_reach):
    d = _diagnosis(tmp_path, paper_table5_reach)
    write_diagnosis(d, tmp_path / "out")
    report = (tmp_path / "out" / "report.md").read_text()
    checked = report.split("## Checked and not found")[1]
    line = next(x for x in checked.splitlines() if x.startswith("- **envelope_curvature**"))
    det = next(r for r in d.results if r.effect == "envelope_curvature").evidence["detectable"]
    assert f"curvature drop of {abs(det['curvature_drop_mpa']):.3g} MPa" in line
    assert "smaller curvature is not ruled out" in line
