"""validation/calibration/barun_main_job/steps.py: the main job's calibration steps (issue 11)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = ROOT / "validation" / "calibration" / "barun_main_job"


def test_lattice_poisson_is_the_triangular_lattice_value(steps):
    # equal springs: (1-1)/(3+1) = 0; kappa -> inf: 1/3, the 2D affine bound
    assert steps.lattice_poisson(1.0) == 0.0
    assert steps.lattice_poisson(3.0) == pytest.approx(0.2)
    assert steps.lattice_poisson(1e9) == pytest.approx(1 / 3)


def test_nu_split_reads_the_secant_at_ten_and_fifty_percent_of_the_peak(steps):
    # elastic to 0.3 of the peak (nu 0.1), then the lateral strain grows faster
    stress = [10.0 * k for k in range(1, 11)] + [90.0]
    axial = [1e-4 * k for k in range(1, 12)]
    lateral = [-0.1 * a if s <= 30 else -0.3 * a for a, s in zip(axial, stress)]
    curve = {"axial_stress_mpa": stress, "axial_strain": axial, "circle_axial_strain": axial,
             "circle_lateral_strain": lateral, "n_cracks_tensile": [0.0] * 3 + [5.0] * 8,
             "n_cracks_shear": [0.0] * 11}
    out = steps.nu_split(curve)
    assert out["nu_10"] == pytest.approx(0.1) and out["cracks_10"] == 0
    assert out["nu_50"] == pytest.approx(0.3) and out["cracks_50"] == 5


def test_the_committed_steps_report_what_their_runs_printed(steps):
    rows = {r["step"]: r for r in steps.rows()}
    assert {"step1", "step2", "step3", "step4", "step5a", "step5b", "step6", "step7"} <= set(rows)
    summary = json.loads((HERE / "steps" / "step3_summary.json").read_text())
    for c in summary["comparison"]:
        # the run prints |error|; the steps table keeps the sign
        assert abs(rows["step3"]["errors"][c["property"]]) == pytest.approx(c["error_percent"])
    # the elastic nu of every step sits on the lattice value (measured within 0.002)
    for r in rows.values():
        assert abs(r["nu_10"] - r["nu_lattice"]) < 0.003
    assert steps.report() == (HERE / "steps.md").read_text()


def test_the_steps_use_the_packages_localization_threshold(steps):
    from rocklab.labtests.base import LOCALIZED_INDEX

    assert steps.LOCALIZED == LOCALIZED_INDEX


def test_seed_properties_reproduce_the_runners_properties(steps):
    summary = json.loads((HERE / "steps" / "step6_summary.json").read_text())
    (props,) = steps.seed_properties(summary).values()
    for k, v in summary["properties"].items():
        assert props[k] == pytest.approx(v, rel=1e-12)


def test_verification_reports_mean_and_sd_over_the_seeds(steps, tmp_path, monkeypatch):
    summary = json.loads((HERE / "steps" / "step6_summary.json").read_text())
    other = json.loads(json.dumps(summary))
    for t in other["tests"]:
        t["params"]["packing_seed"] = 2
        if t["test"] == "ucs":
            t["summary"]["ucs_mpa"] += 10.0
    (tmp_path / "step6_summary.json").write_text(json.dumps(summary))
    (tmp_path / "verify_step6_0.json").write_text(json.dumps(other))
    monkeypatch.setattr(steps, "STEPS", tmp_path)
    rows = steps.verification_rows()
    assert sorted(rows["step6"]) == [1, 2]
    assert rows["step6"][2]["ucs_mpa"] == pytest.approx(rows["step6"][1]["ucs_mpa"] + 10.0)
    text = "\n".join(steps.verification_report())
    u = summary["properties"]["ucs_mpa"]
    assert f"{u + 5.0:.4g} ± {10.0 / 2 ** 0.5:.2g}" in text


def test_the_main_job_is_the_last_step_and_beats_the_papers_calibration(steps):
    """specs/barun_dolomite.yaml carries step 7's material; its committed run (summary.json,
    printed.txt) is that step's seed-1 run, whose worst error and the worst error of the
    three-seed means are at most the paper's PFC2D calibration's 8.4 % (Dang et al. 2021
    Table 7). Both figures come from the committed raw summaries."""
    from ruamel.yaml import YAML

    yaml = YAML(typ="safe")
    spec = yaml.load((ROOT / "specs" / "barun_dolomite.yaml").read_text())
    step = yaml.load((HERE / "steps" / "step7.yaml").read_text())
    assert spec["material"] == step["material"] and spec["specimens"] == step["specimens"]
    main = json.loads((HERE / "summary.json").read_text())
    assert main == json.loads((HERE / "steps" / "step7_summary.json").read_text())
    printed = (HERE / "printed.txt").read_text()
    for c in main["comparison"]:
        assert f"{c['error_percent']:.2f}" in printed
    rows = {r["step"]: r for r in steps.rows()}
    assert rows["step7"]["worst"] <= 8.4
    seeds = steps.verification_rows()["step7"]
    assert sorted(seeds) == [1, 2, 3]
    worst_mean = max(abs(sum(seeds[k][p] for k in seeds) / 3 / v - 1) * 100
                     for p, v in steps.MEASURED.items())
    assert worst_mean <= 8.4
