"""validation/calibration/twins: the twin calibrations' committed records (issue 28 items 5, 7).

Cheap checks on raw files only; the runs themselves are benchmarks (their commands are in each
twin's NOTES.md)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rocklab.spec.loader import load_yaml

HERE = Path(__file__).resolve().parents[2] / "validation" / "calibration" / "twins"


def _last_verification(doc: dict) -> dict:
    evs = doc["families"][doc["model"]]["evaluations"]
    return [e for e in evs if e["stage"] == "verify"][-1]


@pytest.mark.parametrize("twin", ["pb_gap03", "fj_gap04"])
def test_rocklab_run_of_material_yaml_repeats_the_verification_seed_for_seed(twin):
    """`rocklab run calibration/material.yaml` (run_material/summary.json) gives, on its packing
    seeds, the properties the calibration's last verification recorded for those seeds: the
    written spec is the verified programme (the means agree to the last digit)."""
    folder = HERE / twin
    doc = json.loads((folder / "calibration" / "calibration.json").read_text())
    ver = _last_verification(doc)
    spec, _ = load_yaml(folder / "calibration" / "material.yaml")
    run = json.loads((folder / "run_material" / "summary.json").read_text())
    seeds = spec["run"]["packing_seeds"]
    assert run["packing_seeds"] == seeds == ver["seeds"][:len(seeds)]
    for key, value in run["properties"].items():
        kept = [ver["per_seed"][ver["seeds"].index(s)][key] for s in seeds]
        assert value == pytest.approx(float(np.mean(kept)), rel=1e-12), key
    assert spec["material"] == {"model": doc["model"], **ver["params"]}


@pytest.mark.parametrize("twin", ["pb_gap03", "fj_gap04"])
def test_the_twin_report_is_within_item_7s_criterion_from_the_raw_files(twin):
    """twins.md's verdict re-computed: each property of the answer's verification within
    max(5 %, 2.5 standard errors of the difference between the twin's mean and the calibrated
    mean)."""
    folder = HERE / twin
    doc = json.loads((folder / "calibration" / "calibration.json").read_text())
    meas = json.loads((folder / "measured.json").read_text())["runs"]
    rows = {r["property"]: r for r in doc["verification"]["comparison"]}
    assert len(rows) == 6
    for key, r in rows.items():
        values = [m["properties"][key] for m in meas]
        se = math.hypot(np.std(values, ddof=1) / math.sqrt(len(values)), r["seed_se"])
        assert abs(r["error_percent"]) <= max(5.0, 250.0 * se / abs(r["measured"])), key
    assert f"| {twin} |" in (HERE / "twins.md").read_text()
