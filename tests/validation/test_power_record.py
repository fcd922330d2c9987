"""The committed power record (validation/diagnosis/power.json) against issue 14's bar: the whole
diagnosis raises a false alarm on at most 5 % of null data sets at family-wise alpha 0.05, and
its counts are consistent with what the rendered power.md says."""
import json
from pathlib import Path

import pytest

DIAG = Path(__file__).resolve().parents[2] / "validation" / "diagnosis"


@pytest.fixture(scope="module")
def doc():
    return json.loads((DIAG / "power.json").read_text())


def test_the_false_alarm_rate_of_every_null_programme_is_at_most_alpha(doc):
    nulls = [r for r in doc["rows"] if r["kind"] == "null"]
    assert {r["alpha"] for r in nulls} == {0.05, 0.01}
    assert len({r["data"] for r in nulls}) >= 3
    for r in nulls:
        assert r["reps"] >= 1000, r["data"]  # enough for a 95 % interval about 0.02 wide
        assert r["detected"] / r["reps"] <= r["alpha"], (r["data"], r["alpha"], r["detected"])


def test_a_null_finding_is_counted_once_per_data_set(doc):
    for r in doc["rows"]:
        if r["kind"] == "null":
            per_effect = sum(v for k, v in r.items() if k.startswith("found_"))
            assert r["detected"] <= per_effect  # a data set may hold two findings


def test_the_record_and_its_rendering_agree(doc):
    md = (DIAG / "power.md").read_text()
    for r in doc["rows"]:
        if r["kind"] == "null":
            assert f"| {r['data']} | {r['alpha']} | {r['detected']}/{r['reps']} |" in md


def test_against_the_fast_engine_baseline_the_shape_null_raises_no_more_than_alpha():
    """power_engine_fast.json: the rock bent like the baseline (same Mohr–Coulomb line) is the
    null of the envelope checks; against a straight rock a convex residual is a real shape
    difference (the baseline's envelope bends), so those rows carry no bound."""
    doc = json.loads((DIAG / "power_engine_fast.json").read_text())
    bent = [r for r in doc["rows"] if r["kind"] == "null" and "rock bent like the model" in r["data"]]
    assert len(bent) == 6
    for r in bent:
        assert r["detected"] / r["reps"] <= r["alpha"], (r["data"], r["alpha"], r["detected"])
