"""validation/calibration/barun_main_job/steps.py: the main job's calibration steps (issue 11)."""
from __future__ import annotations

import json
import statistics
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


def test_the_main_job_is_the_last_step_and_its_record_is_the_spec_on_three_seeds(steps):
    """specs/barun_dolomite.yaml carries step 7's material and geometry and runs it on packing
    seeds 1-3; the committed run (summary.json, printed.txt) is that spec's run (its hash), its
    properties the means of the three seeds' own properties and its sds their sample sds, and
    the command printed its comparison. Whether it beats the paper's PFC2D calibration (8.4 %,
    Dang et al. 2021 Table 7) is the README's table, rendered from the same file."""
    from ruamel.yaml import YAML

    from rocklab.spec.models import load_run_spec, spec_hash

    yaml = YAML(typ="safe")
    spec_file = ROOT / "specs" / "barun_dolomite.yaml"
    spec = yaml.load(spec_file.read_text())
    step = yaml.load((HERE / "steps" / "step7.yaml").read_text())
    assert spec["material"] == step["material"] and spec["specimens"] == step["specimens"]
    assert spec["run"]["packing_seeds"] == [1, 2, 3]
    main = json.loads((HERE / "summary.json").read_text())
    assert main["status"] == "complete" and main["packing_seeds"] == [1, 2, 3]
    assert main["spec_hash"] == spec_hash(load_run_spec(spec_file))
    per_seed = steps.seed_properties(main)
    assert sorted(per_seed) == [1, 2, 3]
    for k, mean in main["properties"].items():
        values = [per_seed[s][k] for s in (1, 2, 3)]
        assert mean == pytest.approx(sum(values) / 3, rel=1e-12)
        assert main["properties_sd"][k] == pytest.approx(statistics.stdev(values), rel=1e-9,
                                                         abs=1e-12)
    printed = (HERE / "printed.txt").read_text()
    for c in main["comparison"]:
        assert f"{c['error_percent']:.2f}" in printed
