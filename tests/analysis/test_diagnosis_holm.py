"""Detection on Holm-adjusted p-values across the effects checked (issue 14, item 5 of the
'where it stands' list: the nominal p decided before). Closed form, no engine."""
from __future__ import annotations

import pytest

from rocklab.analysis.diagnosis.checks import holm
from rocklab.analysis.diagnosis.effects import EffectResult


def _r(name, p, met=True, detected=None, **ev):
    detected = (p < 0.01 and met) if detected is None else detected
    return EffectResult(name, detected, {"p_value": p, "criteria_met": met, **ev}, f"{name} reason")


def test_a_nominal_finding_that_holm_does_not_keep_is_not_found():
    # four effects checked: Holm multiplies the smallest p by 4 -> 0.016 >= 0.01
    res = [_r("a", 0.004), _r("b", 0.30), _r("c", 0.50), _r("d", 0.02)]
    assert res[0].detected  # nominal p 0.004 < 0.01 would have named it
    holm(res, 0.01)
    assert res[0].evidence["holm_p_value"] == pytest.approx(0.016)
    assert res[0].evidence["holm_family_size"] == 4
    assert [r.detected for r in res] == [False, False, False, False]
    assert res[0].reason.startswith("not significant across the effects checked")


def test_holm_step_down_keeps_what_survives_and_needs_the_other_conditions():
    # sorted p 0.001, 0.004, 0.02, 0.5 -> Holm 0.004, 0.012, 0.04, 0.5
    res = [_r("a", 0.004), _r("b", 0.001), _r("c", 0.02), _r("d", 0.5)]
    holm(res, 0.05)
    assert [round(r.evidence["holm_p_value"], 6) for r in res] == [0.012, 0.004, 0.04, 0.5]
    assert [r.detected for r in res] == [True, True, True, False]
    # a tiny p-value without the effect-size conditions is not a finding
    res = [_r("a", 1e-9, met=False), _r("b", 0.5)]
    holm(res, 0.01)
    assert res[0].detected is False and "not met" in res[0].evidence["decision"]


def test_results_without_a_p_value_keep_their_deterministic_decision():
    det = EffectResult("strength_ratio", True, {"deterministic_finding": ["friction angle"]}, "theta")
    untestable = EffectResult("strength_scatter", None, {"p_value": 1e-6}, "no replicates")
    res = [_r("a", 0.3), det, untestable]
    holm(res, 0.01)
    assert det.detected is True and det.evidence["decision"].startswith("deterministic")
    assert untestable.detected is None and "holm_p_value" not in untestable.evidence
    # one p-value alone: Holm is the nominal p
    assert res[0].evidence["holm_p_value"] == 0.3 and res[0].evidence["holm_family_size"] == 1
