"""validation/paper/reference_set.py: the 38 published PFC2D runs and their offsets (issue 13)."""
from __future__ import annotations

import pytest


def test_the_reference_set_holds_the_38_published_runs(rs):
    table = rs.reference_table()
    assert len(table) == 38 and table["id"].is_unique
    step6 = table.set_index("id").loc["t6:6"]
    # Dang et al. 2021 Table 6 step 6, mapped onto the parallel bond's fields
    params = rs.material_params(step6, rs.parameter_mapping())
    assert params == {"emod_gpa": 17.5, "pb_emod_gpa": 10.5, "kratio": 2.1, "pb_kratio": 2.1,
                      "pb_tensile_mpa": 85.0, "strength_ratio": 0.8, "friction": 0.5,
                      "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3}
    assert step6["UCS_MPa"] == 151.68
    assert list(rs.select(table, "t6:6,t5:1-3")["id"]) == ["t6:6", "t5:1", "t5:2", "t5:3"]
    with pytest.raises(SystemExit, match="t5:33"):
        rs.select(table, "t5:31-33")
    assert rs.parse_genesis(["installation_gap_ratio=0.5", "genesis=distribute"]) == {
        "installation_gap_ratio": 0.5, "genesis": "distribute"}
    with pytest.raises(SystemExit, match="KEY=VALUE"):
        rs.parse_genesis(["seed=3"])


def test_offsets_are_rocklab_over_pfc_per_response(rs):
    table = rs.reference_table()
    rows = table.set_index("id").loc[["t5:1", "t5:2", "t5:3", "t5:4"]]
    # fake runs: UCS at half of PFC's, every other response exactly PFC's
    records = []
    for rid, r in rows.iterrows():
        props = {k: float(r[c]) for k, c in rs.RESPONSES.items()}
        props["ucs_mpa"] *= 0.5
        records.append({"id": rid, "seed": 1, "properties": props, "cpu_s": 10.0, "n_tests": 5})
    doc = rs.offsets(records, table)
    assert doc["n_runs"] == 4 and doc["n_tests"] == 20
    assert doc["responses"]["ucs_mpa"]["median_offset"] == pytest.approx(-0.5)
    assert doc["responses"]["ucs_mpa"]["spearman_rho"] == pytest.approx(1.0)
    assert doc["responses"]["young_gpa"]["median_abs_offset"] == pytest.approx(0.0, abs=1e-12)
    ours, pfc = doc["ucs_over_ts"]["rocklab"], doc["ucs_over_ts"]["pfc"]
    assert ours == pytest.approx([0.5 * v for v in pfc])  # min, median, max all halve


def test_anova_sets_and_other_readings_of_e_and_nu(rs):
    table = rs.reference_table()
    t5 = table[table["id"].str.startswith("t5:")].set_index("id")
    records = []
    for rid, r in t5.iterrows():
        props = {k: float(r[c]) for k, c in rs.RESPONSES.items()}
        # UCS driven by the residual friction mu alone (plus a small residual): its
        # significance set must change
        props["ucs_mpa"] = 100.0 + 50.0 * float(r["mu"]) + 0.3 * (int(r["k"]) % 5)
        records.append({"id": rid, "seed": 1, "properties": props, "cpu_s": 1.0, "n_tests": 5,
                        "ucs_measures": {"tangent_young_gpa": 1.1 * float(r["E_GPa"]),
                                         "poisson_gauges": 2.0 * float(r["nu"])}})
    doc = rs.offsets(records, table)
    anova = doc["anova"]
    assert anova["ucs_mpa"]["rocklab"] == ["mu"] and not anova["ucs_mpa"]["same"]
    assert anova["ucs_mpa"]["pfc"] == ["lambda", "sigma_c_bond_MPa"]  # the paper's Fig. 4(a)
    # identical responses give identical sets
    assert all(anova[k]["same"] for k in rs.RESPONSES if k != "ucs_mpa")
    m = doc["measures"]
    assert m["tangent_young_gpa"]["median_offset"] == pytest.approx(0.1)
    assert m["poisson_gauges"]["median_offset"] == pytest.approx(1.0)
    assert m["tangent_young_gpa"]["spearman_rho"] == pytest.approx(1.0)
    # with fewer than the 32 rows the orthogonal ANOVA is not attempted
    assert rs.offsets(records[:31], table)["anova"] == {}


def test_a_run_set_of_one_test_gives_only_that_response(rs):
    """``run --tests brazilian`` (TS on the paper's disk): the report has TS alone, no
    UCS/TS ratio and no ANOVA of the absent responses."""
    table = rs.reference_table()
    t5 = table[table["id"].str.startswith("t5:")].set_index("id")
    records = [{"id": rid, "seed": 1, "tests": ["brazilian"], "cpu_s": 1.0, "n_tests": 1,
                "properties": {"tensile_strength_mpa": 1.5 * float(r["TS_MPa"])}}
               for rid, r in t5.iterrows()]
    doc = rs.offsets(records, table)
    assert list(doc["responses"]) == ["tensile_strength_mpa"]
    assert doc["responses"]["tensile_strength_mpa"]["median_offset"] == pytest.approx(0.5)
    assert "ucs_over_ts" not in doc and "intercept_ratio" not in doc
    assert list(doc["anova"]) == ["tensile_strength_mpa"]
    assert doc["anova"]["tensile_strength_mpa"]["same"]   # TS proportional to PFC's


def test_the_preset_comparison_takes_ts_from_the_paper_disk(tmp_path):
    """engine_vs_pfc.py: each candidate's six medians come from its cheap-fidelity run set,
    except TS, which comes from its paper-disk run set; the best is the smallest worst."""
    from validation.paper import engine_vs_pfc as evp

    resp = lambda **m: {k: {"median_offset": m.get(k, 0.0), "spearman_rho": 0.9}
                        for k in evp.RESPONSES}
    doc = {"servo": {"responses": resp(ucs_mpa=-0.5, tensile_strength_mpa=0.5), "anova": {}},
           "servo_gap0.001_paper_disk": {"responses": resp(tensile_strength_mpa=0.15)},
           "servo_gap0.3": {"responses": resp(ucs_mpa=-0.2, tensile_strength_mpa=0.9),
                            "anova": {"young_gpa": {"same": True}}},
           "servo_gap0.3_paper_disk": {"responses": resp(tensile_strength_mpa=0.25)}}
    rows = {r["gap"]: r for r in evp.preset_comparison(doc)}
    assert set(rows) == {0.001, 0.3}                     # g_i 0.1 has neither run set here
    assert rows[0.3]["responses"]["tensile_strength_mpa"]["median_offset"] == 0.25
    assert rows[0.3]["fast_ts"]["median_offset"] == 0.9
    assert rows[0.3]["worst"] == pytest.approx(0.25) and rows[0.001]["worst"] == pytest.approx(0.5)
    assert rows[0.3]["anova_same"] == 1
    assert rows[0.3]["within_target"] == 4 and rows[0.001]["within_target"] == 4
    assert evp.best_candidate(list(rows.values()))["gap"] == 0.3   # a tie on the count: worst
    # more responses within 10 % beats a smaller worst offset
    doc["servo_gap0.3"]["responses"]["young_gpa"]["median_offset"] = 0.3
    rows = {r["gap"]: r for r in evp.preset_comparison(doc)}
    assert rows[0.3]["within_target"] == 3 and rows[0.3]["worst"] < rows[0.001]["worst"]
    assert evp.best_candidate(list(rows.values()))["gap"] == 0.001
