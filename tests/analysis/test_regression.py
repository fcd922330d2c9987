"""Regression of macro- on micro-parameters (Dang et al. 2021, eqs. 11-16)."""
import numpy as np
import pytest
import statsmodels.formula.api as smf
from pydantic import ValidationError

from rocklab.analysis.regression import (
    PUBLISHED_FORMS, RegressionAnalysis, fit_published_forms, fit_terms, term_name,
)
from rocklab.study.design import apply_levels, full_factorial


@pytest.fixture(scope="module")
def published(table5):
    return fit_published_forms(table5)


@pytest.fixture(scope="module")
def selected(table5):
    return RegressionAnalysis().run(table5)


def test_term_names():
    assert term_name("sigma_c_bond_MPa", "x") == "sigma_c_bond_MPa"
    assert term_name("Ec_GPa", "log") == "np.log(Ec_GPa)"
    assert term_name("phi_bond_deg", "sq") == "I(phi_bond_deg ** 2)"
    assert term_name("lambda", "x") == "lambda"


@pytest.mark.parametrize("key, fitted, r2", [
    ("11", {"Intercept": -127.84997, "sigma_c_bond_MPa": 2.116531, "lambda": 141.15188}, 0.815111),
    ("12", {"Intercept": -1.350469, "sigma_c_bond_MPa": 0.167469}, 0.550550),
    ("13", {"Intercept": -21.89738, "Ec_GPa": 0.560263, "Ec_bond_GPa": 1.003213, "lambda": 23.32438},
     0.890762),
    ("15", {"Intercept": 32.52375, "phi_bond_deg": -0.092525, "I(phi_bond_deg ** 2)": 0.00446944},
     0.363555),
])
def test_eqs_11_12_13_15_reproduce_from_table5(published, key, fitted, r2):
    eq = published[key]
    assert eq["reproduced"] and all(eq["within_rounding"].values())
    for term, value in fitted.items():
        np.testing.assert_allclose(eq["fitted"][term], value, rtol=2e-5)
    np.testing.assert_allclose(eq["r2"], r2, atol=2e-6)


def test_eq14_is_not_reproduced_under_either_reading(published):
    printed, bond = published["14"], published["14-bond"]
    assert not printed["reproduced"] and not bond["reproduced"]
    assert not any(printed["within_rounding"].values()) and not any(bond["within_rounding"].values())
    # as printed (particle E_c, k_n/k_s): the ln E_c slope even has the wrong sign
    np.testing.assert_allclose([printed["fitted"][t] for t in ("Intercept", "np.log(Ec_GPa)", "np.log(kn_ks)")],
                               [0.035970, 0.098151, 0.031841], atol=2e-5)
    np.testing.assert_allclose(printed["r2"], 0.1660, atol=1e-4)
    # bond reading (the ANOVA's factors): signs agree, magnitudes about 1.8x the published ones
    np.testing.assert_allclose([bond["fitted"][t] for t in ("Intercept", "np.log(Ec_bond_GPa)", "np.log(kn_ks_bond)")],
                               [0.562944, -0.140114, 0.200131], atol=2e-5)
    np.testing.assert_allclose(bond["r2"], 0.6491, atol=1e-4)
    ratio = np.array([bond["published"][t] / bond["fitted"][t] for t in bond["published"]])
    assert np.all((ratio > 0.5) & (ratio < 0.62))


def test_eq16_reproduces_except_the_log_stiffness_coefficient(published):
    eq = published["16"]
    assert not eq["reproduced"]
    assert eq["within_rounding"] == {"Intercept": True, "np.log(kn_ks_bond)": False,
                                     "sigma_c_bond_MPa": True, "phi_bond_deg": True, "lambda": True}
    np.testing.assert_allclose(eq["fitted"]["np.log(kn_ks_bond)"], -4.95880, atol=1e-4)  # printed -11.76
    np.testing.assert_allclose(eq["r2"], 0.881361, atol=2e-6)
    # base-10 log rescales only that coefficient (-11.42), intercept unchanged: still not -11.76
    alt = published["16-log10"]
    np.testing.assert_allclose(alt["fitted"]["np.log10(kn_ks_bond)"], -4.95880 * np.log(10), rtol=1e-4)
    np.testing.assert_allclose(alt["fitted"]["Intercept"], eq["fitted"]["Intercept"], rtol=1e-10)
    assert not alt["within_rounding"]["np.log10(kn_ks_bond)"]


def test_published_formulas_are_executable(table5, published):
    for key, eq in published.items():
        fit = smf.ols(eq["formula"], data=table5).fit()
        ours = eq["fitted"]
        got = {k.replace('Q("lambda")', "lambda"): v for k, v in fit.params.items()}
        assert set(got) == set(ours), key
        for t in ours:
            np.testing.assert_allclose(got[t], ours[t], rtol=1e-9, atol=1e-12)
    assert set(PUBLISHED_FORMS) == {"11", "12", "13", "14", "14-bond", "15", "16", "16-log10"}


def test_selection_on_table5(selected, table5):
    R = selected["responses"]
    assert selected["criterion"] == "bic" and selected["significant_only"] is True
    # UCS and TS: the automatic choice is exactly eqs. 11 and 12
    assert R["UCS_MPa"]["forms"] == {"sigma_c_bond_MPa": "linear", "lambda": "linear"}
    np.testing.assert_allclose(R["UCS_MPa"]["terms"]["lambda"], 141.15188, rtol=1e-6)
    assert R["TS_MPa"]["forms"] == {"sigma_c_bond_MPa": "linear"}
    # E: BIC prefers ln(E_c) over the published linear E_c (R2 0.8926 vs 0.8908)
    assert R["E_GPa"]["forms"] == {"Ec_GPa": "log", "Ec_bond_GPa": "linear", "lambda": "linear"}
    np.testing.assert_allclose(R["E_GPa"]["r2"], 0.892582, atol=2e-6)
    # nu: ln of the bond modulus and bond stiffness ratio (the "bond" reading of eq. 14)
    assert R["nu"]["forms"] == {"Ec_bond_GPa": "log", "kn_ks_bond": "log"}
    # theta: phi^2 of eq. 15 is not significant (p = 0.337); the linear term is kept
    assert R["theta_deg"]["forms"] == {"phi_bond_deg": "linear"}
    np.testing.assert_allclose(R["theta_deg"]["terms"]["phi_bond_deg"], 0.2426833, rtol=1e-6)
    # C: candidates are the ANOVA set; ln(sigma_c) and phi + phi^2 beat eq. 16's form
    assert set(R["C_MPa"]["candidates"]) == {"kn_ks_bond", "sigma_c_bond_MPa", "phi_bond_deg", "lambda"}
    assert R["C_MPa"]["forms"] == {"kn_ks_bond": "linear", "sigma_c_bond_MPa": "log",
                                   "phi_bond_deg": "quadratic", "lambda": "linear"}
    assert R["C_MPa"]["r2"] > fit_published_forms(table5)["16"]["r2"]
    for resp, body in R.items():
        assert set(body) >= {"terms", "r2", "adj_r2", "aic", "ci95", "pvalues", "formula"}
        squared = {f for f, form in body["forms"].items() if form == "quadratic"}
        for t, p in body["pvalues"].items():
            lo, hi = body["ci95"][t]
            assert lo < body["terms"][t] < hi
            if t != "Intercept" and t not in squared:   # hierarchy keeps x beside x^2
                assert p <= 0.05, (resp, t)
        fit = smf.ols(body["formula"], data=table5).fit()
        np.testing.assert_allclose(fit.rsquared, body["r2"], rtol=1e-10)


def test_theta_quadratic_term_p_value(table5):
    fit = fit_terms(table5, "theta_deg", [("phi_bond_deg", "x"), ("phi_bond_deg", "sq")])
    np.testing.assert_allclose(fit.pvalues["I(phi_bond_deg ** 2)"], 0.336988, atol=2e-6)


def test_recovers_known_forms_on_synthetic_data():
    """y = 3 + 2 ln a + 0.5 (b - 3)^2 + 0 c, on a 5x5x5 factorial with small noise."""
    levels = {"a": [1.0, 2.0, 4.0, 8.0, 16.0], "b": [1.0, 2.0, 3.0, 4.0, 5.0], "c": [1.0, 2.0, 3.0, 4.0, 5.0]}
    t = apply_levels(full_factorial([5, 5, 5]), levels)
    rng = np.random.default_rng(0)
    t["y"] = 3 + 2 * np.log(t.a) + 0.5 * (t.b - 3) ** 2 + rng.normal(0, 0.05, len(t))
    res = RegressionAnalysis().run(t, {"responses": ["y"], "factors": ["a", "b", "c"]})
    body = res["responses"]["y"]
    assert body["candidates"] == ["a", "b"]               # ANOVA drops c
    assert body["forms"] == {"a": "log", "b": "quadratic"}
    np.testing.assert_allclose(body["terms"]["np.log(a)"], 2.0, atol=0.02)
    np.testing.assert_allclose(body["terms"]["I(b ** 2)"], 0.5, atol=0.01)
    np.testing.assert_allclose(body["terms"]["b"], -3.0, atol=0.05)
    np.testing.assert_allclose(body["terms"]["Intercept"], 7.5, atol=0.1)
    every = RegressionAnalysis().run(t, {"responses": ["y"], "factors": ["a", "b", "c"],
                                         "significant_only": False, "criterion": "aic"})
    assert every["responses"]["y"]["forms"] == {"a": "log", "b": "quadratic"}   # c eliminated


def test_no_significant_factor_gives_intercept_only():
    t = apply_levels("L16(4^5)", {k: [1, 2, 3, 4] for k in "abcde"})
    t["y"] = np.random.default_rng(1).normal(10.0, 1.0, len(t))
    res = RegressionAnalysis().run(t, {"responses": ["y"], "factors": ["a", "b", "c"]})
    body = res["responses"]["y"]                         # pure noise (seed 1): nothing significant
    assert body["candidates"] == [] and body["forms"] == {}
    assert list(body["terms"]) == ["Intercept"]
    np.testing.assert_allclose(body["terms"]["Intercept"], t.y.mean(), rtol=1e-12)
    assert body["formula"] == "y ~ 1" and body["r2"] == pytest.approx(0.0, abs=1e-12)


def test_params_model():
    P = RegressionAnalysis.Params
    assert RegressionAnalysis.name == "regression"
    p = P()
    assert (p.alpha, p.significant_only, p.criterion) == (0.05, True, "bic")
    with pytest.raises(ValidationError):
        P(criterion="r2")
    with pytest.raises(ValidationError):
        P(alpha=1.5)
    with pytest.raises(ValidationError):
        P(unknown=1)


def test_non_numeric_factor_is_refused(table5):
    from rocklab.analysis.anova import ColumnError

    t = table5.assign(label=np.where(table5.mu > 0.5, "high", "low"))
    with pytest.raises(ColumnError, match="'label' is not numeric"):
        RegressionAnalysis().run(t, {"factors": ["label", "mu"], "responses": ["UCS_MPa"]})


def test_registered_as_plugin():
    from rocklab.plugins import analyses

    assert analyses.get("regression") is RegressionAnalysis
