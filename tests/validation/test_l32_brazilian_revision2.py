"""validation/l32/brazilian_revision2.py: the L32 studies' Brazilians by revision 2 beside their
records (revision 1)."""
from __future__ import annotations

import json

from validation.l32 import brazilian_revision2 as b2


def test_the_report_counts_the_reloaded_disks_and_takes_the_medians_against_table_5(tmp_path):
    from rocklab.data.reference import paper_table

    ts_pfc = paper_table("table5").set_index("run")["TS_MPa"]
    # run 1: reproduced (maximum == record), split 20 % below it; run 2: one peak, 10 % above
    rows = [{"study": "servo", "run_id": "d001_r1", "design_row": 1, "commit": "abc1234",
             "record_ts_mpa": 2.0 * ts_pfc[1], "ts_maximum_mpa": 2.0 * ts_pfc[1],
             "ts_revision2_mpa": 1.6 * ts_pfc[1], "steps": 10},
            {"study": "servo", "run_id": "d002_r1", "design_row": 2, "commit": "abc1234",
             "record_ts_mpa": 1.1 * ts_pfc[2], "ts_maximum_mpa": 1.2 * ts_pfc[2],
             "ts_revision2_mpa": 1.2 * ts_pfc[2], "steps": 10}]
    path = tmp_path / "rows.json"
    path.write_text(json.dumps(rows))
    (line,) = [row for row in b2.report(path).splitlines() if row.startswith("| servo")]
    # medians of (+100 %, +10 %), (+100 %, +20 %), (+60 %, +20 %)
    assert line == "| servo | 2 | 1 | 1 | +55.0 % | +60.0 % | +40.0 % |"


def test_a_brazilian_alone_keeps_the_run_s_specimens_material_and_seed():
    plan = {"name": "x", "specimens": {"disk": {"seed": 3}}, "material": {"model": "m"},
            "run": {"seed": 3},
            "tests": [{"test": "ucs"}, {"test": "brazilian", "specimen": "disk"},
                      {"test": "triaxial"}]}
    alone = b2.brazilian_alone(plan)
    assert alone["tests"] == [{"test": "brazilian", "specimen": "disk"}]
    assert {k: alone[k] for k in ("specimens", "material", "run")} == \
        {k: plan[k] for k in ("specimens", "material", "run")}
    assert len(plan["tests"]) == 3  # the plan itself untouched
