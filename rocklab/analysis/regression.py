"""Regression of macro-parameters on their significant micro-parameters (Dang et al. 2021, eqs. 11-16).

After the ANOVA (:mod:`rocklab.analysis.anova`) has picked the significant factors of each
response, Dang et al. (2021) fit one relation per macro-parameter whose terms are linear
(eqs. 11-13: UCS, TS, E), logarithmic (eq. 14: nu; the ln term of eq. 16: C) or quadratic
(eq. 15: theta ~ phi + phi^2). :class:`RegressionAnalysis` automates that choice: for each
significant factor it tries the forms

* ``linear``     x
* ``log``        ln(x)           (only when every x > 0)
* ``quadratic``  x and x^2

selects the combination of forms with the lowest information criterion (BIC by default,
statsmodels OLS), then removes terms whose p-value exceeds alpha one at a time (largest p
first), keeping the linear term of a retained square (the hierarchy of eq. 15).

Term names
----------
Coefficients are keyed by patsy-style names: ``"Intercept"``, the column name for a linear term
(``"sigma_c_bond_MPa"``, ``"lambda"``), ``"np.log(Ec_GPa)"`` for a logarithm and
``"I(phi_bond_deg ** 2)"`` for a square. They equal the names patsy gives the same terms, except
that names patsy must quote are written bare (patsy: ``Q("lambda")``; here: ``"lambda"``). The
``formula`` field is an executable statsmodels formula (with the ``Q()`` quoting) that
reproduces the coefficients.
"""
from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any, ClassVar, Literal

import numpy as np
import pandas as pd
from pydantic import Field

from rocklab.analysis.anova import (AnovaAnalysis, TableParams, _q, resolve_columns,
                                   significant_factors)

__all__ = ["RegressionAnalysis", "FORMS", "PUBLISHED_FORMS", "fit_terms", "fit_published_forms",
           "term_name"]

Kind = Literal["x", "log", "log10", "sq"]
#: Candidate forms of one factor and the term kinds each contributes.
FORMS: dict[str, tuple[Kind, ...]] = {"linear": ("x",), "log": ("log",), "quadratic": ("x", "sq")}
#: Above this many candidate factors the exhaustive search over forms becomes coordinate-wise.
MAX_EXHAUSTIVE = 6


def term_name(factor: str, kind: Kind) -> str:
    """Output name of a term (see the module docstring)."""
    return {"x": factor, "log": f"np.log({factor})", "log10": f"np.log10({factor})",
            "sq": f"I({factor} ** 2)"}[kind]


def _term_formula(factor: str, kind: Kind) -> str:
    q = _q(factor)
    return {"x": q, "log": f"np.log({q})", "log10": f"np.log10({q})", "sq": f"I({q} ** 2)"}[kind]


def _term_values(x: np.ndarray, kind: Kind) -> np.ndarray:
    if kind in ("log", "log10") and np.any(x <= 0):
        raise ValueError(f"a {kind} term needs positive values")
    if kind == "x":
        return x
    if kind == "sq":
        return x ** 2
    return np.log(x) if kind == "log" else np.log10(x)


def fit_terms(table: pd.DataFrame, response: str, terms: Sequence[tuple[str, Kind]]):
    """OLS of ``response`` on an intercept and the given terms.

    Parameters
    ----------
    table : DataFrame
    response : str
    terms : sequence of (factor, kind)
        ``kind`` is ``"x"`` (linear), ``"log"`` (ln x), ``"log10"`` or ``"sq"`` (x^2).

    Returns
    -------
    statsmodels RegressionResults
        Parameters indexed by :func:`term_name` (``"Intercept"`` first).
    """
    import statsmodels.api as sm

    cols = [response, *dict.fromkeys(f for f, _ in terms)]
    data = table[cols].dropna()
    exog = pd.DataFrame({"Intercept": np.ones(len(data))}, index=data.index)
    for f, kind in terms:
        exog[term_name(f, kind)] = _term_values(data[f].to_numpy(dtype=float), kind)
    return sm.OLS(data[response].to_numpy(dtype=float), exog).fit()


def _formula(response: str, terms: Sequence[tuple[str, Kind]]) -> str:
    rhs = " + ".join(_term_formula(f, k) for f, k in terms) or "1"
    return f"{_q(response)} ~ {rhs}"


def _terms_of(forms: dict[str, str]) -> list[tuple[str, Kind]]:
    return [(f, k) for f, form in forms.items() for k in FORMS[form]]


def _summary(fit, response: str, terms: list[tuple[str, Kind]]) -> dict[str, Any]:
    ci = fit.conf_int(alpha=0.05)
    return {
        "terms": {t: float(v) for t, v in fit.params.items()},
        "r2": float(fit.rsquared),
        "adj_r2": float(fit.rsquared_adj),
        "aic": float(fit.aic),
        "bic": float(fit.bic),
        "ci95": {t: [float(ci.loc[t, 0]), float(ci.loc[t, 1])] for t in fit.params.index},
        "pvalues": {t: float(v) for t, v in fit.pvalues.items()},
        "formula": _formula(response, terms),
        "n_obs": int(fit.nobs),
    }


def _select_forms(table: pd.DataFrame, response: str, factors: list[str],
                  criterion: str) -> dict[str, str]:
    """Forms per factor minimising the information criterion."""
    def allowed(f: str) -> list[str]:
        x = table[f].dropna().to_numpy(dtype=float)
        return [form for form in FORMS if form != "log" or np.all(x > 0)]

    def score(forms: dict[str, str]) -> float:
        return float(getattr(fit_terms(table, response, _terms_of(forms)), criterion))

    options = {f: allowed(f) for f in factors}
    if len(factors) <= MAX_EXHAUSTIVE:
        combos = (dict(zip(factors, c)) for c in itertools.product(*options.values()))
        return min(combos, key=score)
    forms = {f: "linear" for f in factors}          # coordinate descent from all-linear
    best = score(forms)
    improved = True
    while improved:
        improved = False
        for f in factors:
            for form in options[f]:
                trial = {**forms, f: form}
                s = score(trial)
                if s < best - 1e-12:
                    forms, best, improved = trial, s, True
    return forms


def _eliminate(table: pd.DataFrame, response: str, terms: list[tuple[str, Kind]], alpha: float):
    """Backward elimination at ``alpha``; a linear term stays while its square stays."""
    terms = list(terms)
    while True:
        fit = fit_terms(table, response, terms)
        squared = {f for f, k in terms if k == "sq"}
        removable = [(f, k) for f, k in terms if not (k == "x" and f in squared)]
        worst = max(removable, key=lambda t: fit.pvalues[term_name(*t)], default=None)
        if worst is None or fit.pvalues[term_name(*worst)] <= alpha:
            return fit, terms
        terms.remove(worst)


class RegressionAnalysis:
    """Fit each response on its (significant) factors with linear, log or quadratic terms.

    ``run`` returns::

        {"responses": {R: {"terms": {T: coef}, "r2", "adj_r2", "aic", "bic",
                           "ci95": {T: [lo, hi]}, "pvalues": {T: p}, "formula": str,
                           "forms": {factor: "linear" | "log" | "quadratic"},
                           "candidates": [factor, ...], "n_obs": int}},
         "alpha", "criterion", "significant_only", "method"}

    ``forms`` gives the selected form of each factor left in the model; ``candidates`` the
    factors that were considered (the ANOVA-significant ones when ``significant_only``). Term
    names are described in the module docstring.
    """

    name: ClassVar[str] = "regression"
    requires: ClassVar[frozenset[str]] = frozenset()

    class Params(TableParams):
        """Parameters of :class:`RegressionAnalysis`."""

        significant_only: bool = Field(True, description="Regress only on ANOVA-significant factors")
        criterion: Literal["aic", "bic"] = Field("bic", description="Criterion choosing term forms")

    def run(self, table: pd.DataFrame, params: "RegressionAnalysis.Params | dict | None" = None) -> dict[str, Any]:
        """Select and fit one relation per response; see the class docstring."""
        p = params if isinstance(params, self.Params) else self.Params.model_validate(params or {})
        factors, responses = resolve_columns(table, p.factors, p.responses, numeric_factors=True)
        anova = (AnovaAnalysis().run(table, {"factors": factors, "responses": responses,
                                             "alpha": p.alpha}) if p.significant_only else None)
        out = {}
        for resp in responses:
            cands = significant_factors(anova, resp) if anova else list(factors)
            forms = _select_forms(table, resp, cands, p.criterion) if cands else {}
            fit, terms = _eliminate(table, resp, _terms_of(forms), p.alpha)
            kept = {f: ("quadratic" if (f, "sq") in terms else "log" if (f, "log") in terms
                        else "linear") for f, _ in terms}
            out[resp] = {**_summary(fit, resp, terms), "forms": kept, "candidates": cands}
        return {"responses": out, "alpha": p.alpha, "criterion": p.criterion,
                "significant_only": p.significant_only,
                "method": (f"statsmodels OLS; per-factor form (linear, ln, quadratic) chosen by "
                           f"{p.criterion.upper()}, then backward elimination at p > {p.alpha:g}")}


# ---------------------------------------------------------------------------------------------
# the published relations, eqs. 11-16
# ---------------------------------------------------------------------------------------------
#: Published forms and coefficients (as printed, so their rounding is known). Eq. 14 prints
#: E_c and k_n/k_s (the particle ones) although the ANOVA text names the bond modulus and bond
#: stiffness ratio, so both readings are fitted; eq. 16 prints "ln" and is also fitted with log10.
PUBLISHED_FORMS: dict[str, dict[str, Any]] = {
    "11": {"equation": 11, "response": "UCS_MPa", "reading": "as printed",
           "terms": [("sigma_c_bond_MPa", "x"), ("lambda", "x")],
           "published": {"Intercept": "-127.85", "sigma_c_bond_MPa": "2.12", "lambda": "141.15"}},
    "12": {"equation": 12, "response": "TS_MPa", "reading": "as printed",
           "terms": [("sigma_c_bond_MPa", "x")],
           "published": {"Intercept": "-1.35", "sigma_c_bond_MPa": "0.17"}},
    "13": {"equation": 13, "response": "E_GPa", "reading": "as printed",
           "terms": [("Ec_GPa", "x"), ("Ec_bond_GPa", "x"), ("lambda", "x")],
           "published": {"Intercept": "-21.90", "Ec_GPa": "0.56", "Ec_bond_GPa": "1.00",
                         "lambda": "23.32"}},
    "14": {"equation": 14, "response": "nu", "reading": "as printed: particle E_c and k_n/k_s",
           "terms": [("Ec_GPa", "log"), ("kn_ks", "log")],
           "published": {"Intercept": "0.31", "np.log(Ec_GPa)": "-0.08", "np.log(kn_ks)": "0.11"}},
    "14-bond": {"equation": 14, "response": "nu",
                "reading": "bond modulus and bond stiffness ratio (the ANOVA's significant factors)",
                "terms": [("Ec_bond_GPa", "log"), ("kn_ks_bond", "log")],
                "published": {"Intercept": "0.31", "np.log(Ec_bond_GPa)": "-0.08",
                              "np.log(kn_ks_bond)": "0.11"}},
    "15": {"equation": 15, "response": "theta_deg", "reading": "as printed",
           "terms": [("phi_bond_deg", "x"), ("phi_bond_deg", "sq")],
           "published": {"Intercept": "32.52", "phi_bond_deg": "-0.09",
                         "I(phi_bond_deg ** 2)": "0.004"}},
    "16": {"equation": 16, "response": "C_MPa", "reading": "as printed (natural log)",
           "terms": [("kn_ks_bond", "log"), ("sigma_c_bond_MPa", "x"), ("phi_bond_deg", "x"),
                     ("lambda", "x")],
           "published": {"Intercept": "-14.24", "np.log(kn_ks_bond)": "-11.76",
                         "sigma_c_bond_MPa": "0.48", "phi_bond_deg": "-0.20", "lambda": "31.75"}},
    "16-log10": {"equation": 16, "response": "C_MPa", "reading": "base-10 log instead of ln",
                 "terms": [("kn_ks_bond", "log10"), ("sigma_c_bond_MPa", "x"),
                           ("phi_bond_deg", "x"), ("lambda", "x")],
                 "published": {"Intercept": "-14.24", "np.log10(kn_ks_bond)": "-11.76",
                               "sigma_c_bond_MPa": "0.48", "phi_bond_deg": "-0.20",
                               "lambda": "31.75"}},
}


def _half_unit(printed: str) -> float:
    """Half a unit in the last printed decimal place ("0.004" -> 5e-4)."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** (-decimals)


def fit_published_forms(table: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """Refit the published relations of Dang et al. (2021), eqs. (11)-(16), on ``table``.

    Parameters
    ----------
    table : DataFrame
        Normally Table 5 of the paper (column names as in ``dang2021_table5_orthogonal_L32.csv``).

    Returns
    -------
    dict
        Keyed like :data:`PUBLISHED_FORMS` (``"11"`` .. ``"16"``, plus ``"14-bond"`` and
        ``"16-log10"``). Each entry holds ``equation``, ``reading``, ``response``, ``formula``,
        ``published`` and ``fitted`` coefficients, ``within_rounding`` per term (``|fitted -
        published|`` at most half a unit of the last printed digit), ``reproduced`` (all
        terms within rounding), ``r2``, ``adj_r2``, ``pvalues``, ``ci95`` and ``n_obs``.
    """
    out = {}
    for key, spec in PUBLISHED_FORMS.items():
        fit = fit_terms(table, spec["response"], spec["terms"])
        summ = _summary(fit, spec["response"], spec["terms"])
        published = {t: float(v) for t, v in spec["published"].items()}
        within = {t: bool(abs(summ["terms"][t] - v) <= _half_unit(spec["published"][t]) * (1 + 1e-9))
                  for t, v in published.items()}
        out[key] = {
            "equation": spec["equation"], "reading": spec["reading"], "response": spec["response"],
            "formula": summ["formula"], "published": published, "fitted": summ["terms"],
            "within_rounding": within, "reproduced": all(within.values()),
            "r2": summ["r2"], "adj_r2": summ["adj_r2"], "pvalues": summ["pvalues"],
            "ci95": summ["ci95"], "n_obs": summ["n_obs"],
        }
    return out
