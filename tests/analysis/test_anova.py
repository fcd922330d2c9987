"""Multifactor ANOVA (Dang et al. 2021, section 3.4, eqs. 7-10) on the paper's Table 5."""
import numpy as np
import pytest
from pydantic import ValidationError

from rocklab.analysis.anova import (
    METHOD_OLS, METHOD_ORTHOGONAL, AnovaAnalysis, ColumnError, _residual_df, infer_columns,
    orthogonal_anova_table, plot_f_statistics, resolve_columns, significant_factors,
    statsmodels_anova_table,
)
from rocklab.study.design import PAPER_FACTORS, apply_levels

FACTORS = list(PAPER_FACTORS)
RESPONSES = ["UCS_MPa", "TS_MPa", "E_GPa", "nu", "theta_deg", "C_MPa"]

#: Significant factors at alpha = 0.05 as stated in section 3.4, items (1)-(6).
PAPER_SIGNIFICANT = {
    "UCS_MPa": {"sigma_c_bond_MPa", "lambda"},
    "TS_MPa": {"sigma_c_bond_MPa"},
    "E_GPa": {"Ec_bond_GPa", "Ec_GPa", "lambda"},
    "nu": {"kn_ks_bond", "Ec_bond_GPa"},
    "theta_deg": {"phi_bond_deg"},
    "C_MPa": {"sigma_c_bond_MPa", "lambda", "phi_bond_deg", "kn_ks_bond"},
}


@pytest.fixture(scope="module")
def result(table5):
    return AnovaAnalysis().run(table5, AnovaAnalysis.Params(alpha=0.05))


@pytest.mark.parametrize("response", RESPONSES)
def test_eqs_7_to_10_agree_with_statsmodels_anova_lm(table5, response):
    ours = orthogonal_anova_table(table5, response, FACTORS)
    ref = statsmodels_anova_table(table5, response, FACTORS)
    np.testing.assert_allclose(ours["ss"], ref["ss"], rtol=1e-8)
    np.testing.assert_array_equal(ours["df"], ref["df"])
    np.testing.assert_allclose(ours["F"].iloc[:-1], ref["F"].iloc[:-1], rtol=1e-8)
    np.testing.assert_allclose(ours["p"].iloc[:-1], ref["p"].iloc[:-1], rtol=1e-8)
    # eq. (7) both ways, and additivity SS_T = sum SS_j + SS_e for an orthogonal design
    y = table5[response].to_numpy()
    ss_t = np.sum((y - y.mean()) ** 2)
    np.testing.assert_allclose(ss_t, np.sum(y ** 2) - y.sum() ** 2 / y.size, rtol=1e-10)
    np.testing.assert_allclose(ours["ss"].sum(), ss_t, rtol=1e-10)
    assert ours.loc["Residual", "df"] == 31 - 9 * 3 == 4


def test_eq8_by_hand_for_ucs_and_bond_strength(table5):
    y = table5["UCS_MPa"].to_numpy()
    K = table5.groupby("sigma_c_bond_MPa")["UCS_MPa"].sum().to_numpy()   # level sums K_i
    ss = 4 / 32 * np.sum(K ** 2) - y.sum() ** 2 / 32
    ours = orthogonal_anova_table(table5, "UCS_MPa", FACTORS)
    np.testing.assert_allclose(ours.loc["sigma_c_bond_MPa", "ss"], ss, rtol=1e-12)
    np.testing.assert_allclose(ss, 71680.0112, rtol=1e-8)
    np.testing.assert_allclose(ours.loc["Residual", "ss"], 1928.0810, rtol=1e-7)


def test_result_shape_and_values(result):
    assert set(result) == {"responses", "alpha", "method"}
    assert result["alpha"] == 0.05 and result["method"] == METHOD_ORTHOGONAL
    assert list(result["responses"]) == RESPONSES
    for body in result["responses"].values():
        assert set(body) == {"factors"} and list(body["factors"]) == FACTORS
        for v in body["factors"].values():
            assert set(v) == {"F", "p", "significant", "ss", "df"}
            assert isinstance(v["df"], int) and v["df"] == 3
            assert isinstance(v["significant"], bool) and v["significant"] == (v["p"] <= 0.05)
    ucs = result["responses"]["UCS_MPa"]["factors"]
    np.testing.assert_allclose(ucs["sigma_c_bond_MPa"]["F"], 49.5692, rtol=1e-5)
    np.testing.assert_allclose(ucs["lambda"]["F"], 22.1926, rtol=1e-5)
    np.testing.assert_allclose(ucs["sigma_c_bond_MPa"]["p"], 0.001275, rtol=1e-3)
    np.testing.assert_allclose(result["responses"]["C_MPa"]["factors"]["kn_ks_bond"]["p"], 0.0485,
                               atol=5e-5)


@pytest.mark.parametrize("response", RESPONSES)
def test_significant_sets_reproduce_section_3_4(result, response):
    assert set(significant_factors(result, response)) == PAPER_SIGNIFICANT[response]


def test_secondary_findings_of_section_3_4(result):
    R = result["responses"]
    # (3) E: bond modulus most significant; sigma_c, K_sigma, kn_ks "close to 1"
    E = R["E_GPa"]["factors"]
    assert max(E, key=lambda f: E[f]["F"]) == "Ec_bond_GPa"
    assert min(E[f]["p"] for f in ("sigma_c_bond_MPa", "K_sigma", "kn_ks")) > 0.97
    # (4) nu: bond friction angle Sig close to 1
    assert R["nu"]["factors"]["phi_bond_deg"]["p"] > 0.94
    # (6) C: bond tensile strength and radius multiplier the most evident
    C = R["C_MPa"]["factors"]
    assert sorted(C, key=lambda f: -C[f]["F"])[:2] == ["sigma_c_bond_MPa", "lambda"]
    # section 3.5: K_sigma, mu, kn_ks never significant
    for resp in RESPONSES:
        for f in ("K_sigma", "mu", "kn_ks"):
            assert R[resp]["factors"][f]["p"] > 0.05


def test_eq10_as_printed_does_not_reproduce_the_paper(table5):
    """Eq. (10) as printed divides by SS_T/f_T; then lambda is not significant for UCS."""
    printed = orthogonal_anova_table(table5, "UCS_MPa", FACTORS, denominator="total")
    y = table5["UCS_MPa"]
    ms_t = ((y - y.mean()) ** 2).sum() / 31
    np.testing.assert_allclose(printed.loc["sigma_c_bond_MPa", "F"],
                               71680.0112 / 3 / ms_t, rtol=1e-8)
    np.testing.assert_allclose(printed.loc["sigma_c_bond_MPa", "F"], 5.8303, rtol=1e-4)
    assert printed.loc["lambda", "p"] > 0.05   # paper: significant
    sig_sets = {r: set(orthogonal_anova_table(table5, r, FACTORS, "total").query("p <= 0.05").index)
                for r in RESPONSES}
    assert sig_sets["UCS_MPa"] == {"sigma_c_bond_MPa"}
    assert sig_sets != PAPER_SIGNIFICANT


def test_params_model():
    P = AnovaAnalysis.Params
    assert AnovaAnalysis.name == "anova"
    assert P().alpha == 0.05 and P().factors is None and P().responses is None
    with pytest.raises(ValidationError):
        P(alpha=0.0)
    with pytest.raises(ValidationError):
        P(alpha=1.0)
    with pytest.raises(ValidationError):
        P(alhpa=0.1)           # extra="forbid"
    p = P(alpha=0.1)
    with pytest.raises(ValidationError):
        p.alpha = 0.2          # frozen


def test_alpha_changes_the_significant_set(table5):
    res = AnovaAnalysis().run(table5, {"alpha": 0.01, "responses": ["C_MPa"]})
    assert set(significant_factors(res, "C_MPa")) == {"sigma_c_bond_MPa", "lambda"}


def test_column_inference_and_validation(table5):
    factors, responses = infer_columns(table5)
    assert factors == FACTORS and responses == RESPONSES       # "run" excluded, 32 distinct
    with pytest.raises(ColumnError, match="unknown column 'sigma_c'") as exc:
        resolve_columns(table5, ["sigma_c"], None)
    assert exc.value.column == "sigma_c"
    bad = table5.assign(note="x")
    with pytest.raises(ColumnError, match="column 'note' is not numeric"):
        resolve_columns(bad, None, ["note"])
    with pytest.raises(ColumnError, match="both a factor and a response"):
        resolve_columns(table5, ["mu", "nu"], ["nu"])


def test_non_orthogonal_table_falls_back_to_statsmodels(table5):
    t = table5.drop(index=[0, 5])          # 30 runs: no longer balanced
    res = AnovaAnalysis().run(t, {"responses": ["UCS_MPa", "E_GPa"]})
    assert res["method"] == METHOD_OLS
    ref = statsmodels_anova_table(t, "UCS_MPa", FACTORS)
    np.testing.assert_allclose(res["responses"]["UCS_MPa"]["factors"]["lambda"]["F"],
                               ref.loc["lambda", "F"], rtol=1e-12)
    assert ref.loc["Residual", "df"] == 2
    with pytest.raises(ValueError, match="strength-2 orthogonal"):
        orthogonal_anova_table(t, "UCS_MPa", FACTORS)


def test_missing_response_values_are_dropped(table5):
    t = table5.copy()
    t.loc[3, "TS_MPa"] = np.nan
    res = AnovaAnalysis().run(t, {"responses": ["TS_MPa", "UCS_MPa"]})
    assert "non-orthogonal TS_MPa" in res["method"]
    assert set(significant_factors(res, "UCS_MPa")) == PAPER_SIGNIFICANT["UCS_MPa"]


def test_saturated_design_is_refused():
    t = apply_levels("L9(3^4)", {"a": [1, 2, 3], "b": [1, 2, 3], "c": [1, 2, 3], "d": [1, 2, 3]})
    t["y"] = np.arange(9.0) ** 1.5
    with pytest.raises(ValueError, match="saturated"):
        AnovaAnalysis().run(t, {"responses": ["y"]})
    res = AnovaAnalysis().run(t, {"factors": ["a", "b", "c"], "responses": ["y"]})
    assert res["method"] == METHOD_ORTHOGONAL   # 2 residual df, still cross-checked


def test_confounded_factors_are_refused(table5):
    t = table5.assign(mu_copy=table5["mu"])
    with pytest.raises(ValueError, match="confounded"):
        AnovaAnalysis().run(t, {"factors": ["mu", "mu_copy", "lambda"], "responses": ["UCS_MPa"]})


def test_plot_f_statistics_writes_png_and_svg(result, tmp_path):
    paths = plot_f_statistics(result, tmp_path / "fig" / "fstats.png")
    assert [p.name for p in paths] == ["fstats.png", "fstats.svg"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[0].stat().st_size > 20000
    svg = paths[1].read_text()
    assert "<svg" in svg and "rocklab" in svg
    # the critical-F line needs f_e, recovered exactly from (F, p, f_j)
    v = result["responses"]["UCS_MPa"]["factors"]["mu"]
    assert _residual_df(v["F"], v["p"], v["df"]) == 4


def test_registered_as_plugin():
    from rocklab.plugins import analyses

    assert analyses.get("anova") is AnovaAnalysis
