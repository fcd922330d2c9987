"""validation/paper/genesis_search.py: the designed search over genesis options (issue 13)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest


def test_the_design_crosses_every_genesis_option_with_the_screening_runs(gs):
    rs = gs.rs
    table = rs.reference_table()
    runs = gs.screening_runs(table)
    assert runs[:6] == [f"t6:{k}" for k in range(1, 7)] and len(set(runs)) == 14
    ucs = table.set_index("id").loc[runs[6:], "UCS_MPa"].to_numpy()
    t5 = table[table["id"].str.startswith("t5:")]["UCS_MPa"]
    assert ucs.min() == t5.min() and ucs.max() == t5.max()   # the whole range of PFC's UCS
    assert gs.PROCEDURE_GAPS == {"distribute_servo": (0.1, 0.3)}
    for procedure, (second, levels) in gs.SECOND.items():
        gaps = gs.PROCEDURE_GAPS.get(procedure, gs.GAPS)
        d = gs.design_table(procedure)
        assert len(d) == len(gaps) * len(levels) * 14
        assert sorted(d["installation_gap_ratio"].unique()) == sorted(gaps)
        # a full factorial in the genesis factors, each option on all 14 reference runs
        counts = d.groupby(["installation_gap_ratio", second])["reference"].nunique()
        assert (counts == 14).all() and len(counts) == len(gaps) * len(levels)
        step6 = d[d["reference"] == "t6:6"].iloc[0]
        assert step6["sigma_c_bond_MPa"] == 85.0 and step6["lambda"] == 1.3  # Table 6 step 6


def _fake_results(gs, table, gap_effect):
    """Runs whose UCS is PFC's times (1 + gap_effect * gap); every other response PFC's."""
    rs = gs.rs
    ref = table.set_index("id")
    rows = []
    for procedure, (second, levels) in gs.SECOND.items():
        for gap in gs.PROCEDURE_GAPS.get(procedure, gs.GAPS):
            for level in levels:
                for k, rid in enumerate(gs.screening_runs(table)):
                    props = {k: float(ref.loc[rid, c]) for k, c in rs.RESPONSES.items()}
                    # a small residual that no factor explains (k: the run's position)
                    noise = 1.0 + 1e-4 * ((k * 7 + int(1000 * gap) + int(10 * level)) % 5)
                    props = {key: v * noise for key, v in props.items()}
                    props["ucs_mpa"] *= 1.0 + gap_effect * gap
                    rows.append({"procedure": procedure, "reference": rid, "status": "ok",
                                 "error": None,
                                 "installation_gap_ratio": gap, "second_factor": second,
                                 "second_level": level, **props,
                                 "tangent_young_gpa": 1.2 * props["young_gpa"],
                                 "secant_young_gpa": 0.8 * props["young_gpa"],
                                 "poisson_gauges": props["poisson"],
                                 "tangent_poisson": props["poisson"], "wall_s": 10.0,
                                 "commit": "abc1234"})
    return pd.DataFrame(rows)


def test_the_summary_names_the_best_option_and_what_the_gap_explains(gs):
    table = gs.rs.reference_table()
    # t6:2 and t6:3 have no theta/C in the paper: those responses skip them
    res = _fake_results(gs, table, gap_effect=-1.0)
    doc = gs.summarize(res, table)
    # servo 4 gaps x 2 stresses, distribute 4 gaps, distribute_servo 2 gaps; 14 runs each
    assert len(doc["options"]) == 14 and doc["n_runs"] == 196
    best = doc["options"][doc["best"]]
    assert best["installation_gap_ratio"] == 0.001              # the smallest UCS offset
    assert best["responses"]["ucs_mpa"]["median_offset"] == pytest.approx(-0.001, abs=5e-4)
    worst = doc["options"]["servo g=0.5 sigma0=0.1"]
    assert worst["responses"]["ucs_mpa"]["median_offset"] == pytest.approx(-0.5, abs=5e-4)
    assert worst["responses"]["ucs_mpa"]["spearman_rho"] == pytest.approx(1.0)
    assert best["readings"]["tangent_young_gpa"]["median_offset"] == pytest.approx(0.2, abs=1e-3)
    # UCS's log offset depends on the gap alone: the gap explains all of its variance
    ucs = doc["variance_share"]["ucs_mpa"]
    assert ucs["gap"]["share"] > 0.999 and ucs["gap"]["p"] < 1e-6
    assert ucs["procedure"]["share"] < 1e-4 and ucs["second"]["share"] < 1e-4
    # E's offsets are noise only: no genesis factor explains them
    assert doc["variance_share"]["young_gpa"]["gap"]["share"] < 0.5
    assert "best" in gs.render(doc) and "| UCS |" in gs.render(doc)


def test_an_option_with_failed_runs_is_reported_and_not_judged(gs):
    table = gs.rs.reference_table()
    res = _fake_results(gs, table, gap_effect=-1.0)
    # every distribute run at the smallest gap fails, as a broken specimen would
    bad = (res["procedure"] == "distribute") & (res["installation_gap_ratio"] == 0.001)
    res.loc[bad, "status"] = "failed"
    res.loc[bad, "error"] = "RuntimeError: triaxial: confinement 5.0 MPa not reached (stresses 0)"
    for k in gs.rs.RESPONSES:
        res.loc[bad, k] = np.nan
    doc = gs.summarize(res, table)
    e = doc["options"]["distribute g=0.001 n=0.16"]
    assert e["n"] == 0 and e["n_failed"] == 14 and e["worst_median_abs_offset"] is None
    assert e["failures"] == {"RuntimeError: triaxial: confinement 5.0 MPa not reached": 14}
    assert doc["best"] == "servo g=0.001 sigma0=0.1"   # the failed option cannot win
    text = gs.render(doc)
    assert "0 / 14" in text and "not judged" in text and "14 × RuntimeError" in text
