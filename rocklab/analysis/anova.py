"""Multifactor analysis of variance of a sweep table (Dang et al. 2021, section 3.4).

For an orthogonal design L_n(r^m) with results y_1 .. y_n, Dang et al. (2021) compute

* eq. (7)   SS_T = sum_i (y_i - ybar)^2 = sum_i y_i^2 - (sum_i y_i)^2 / n
* eq. (8)   SS_j = (r / n) sum_k K_k^2 - (sum_i y_i)^2 / n,  K_k = sum of y at level k of factor j
* eq. (9)   f_T = n - 1,  f_j = r - 1
* eq. (10)  F_j = (SS_j / f_j) / (SS_T / f_T)   *as printed*

and read the significance from SPSS. Eq. (10) as printed divides by the *total* mean square;
SPSS's multifactor (univariate GLM) ANOVA, and the standard main-effects ANOVA of an orthogonal
array, divide by the *residual* mean square

    SS_e = SS_T - sum_j SS_j,   f_e = f_T - sum_j f_j,   F_j = (SS_j / f_j) / (SS_e / f_e),

with p_j = P(F(f_j, f_e) > F_j). That standard form is what :class:`AnovaAnalysis` returns; it
reproduces the paper's significant-factor sets (the printed form does not; see
``validation/paper/anova_regression.md``). For an L32(4^9) with nine factors f_e = 31 - 27 = 4.

Every orthogonal result is cross-checked against statsmodels ``ols("y ~ C(F1) + ...")`` with
``anova_lm(typ=2)``; a relative disagreement above 1e-8 raises. Tables that are not
strength-2 orthogonal in the chosen factors (or lose rows to missing values) are analysed with
statsmodels alone, because eq. (8) sums of squares are then not additive.

Factors are treated as categorical (their distinct values are the levels).
"""
from __future__ import annotations

import keyword
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field
from scipy import stats

from rocklab.study.design import is_strength2_orthogonal

__all__ = [
    "AnovaAnalysis",
    "ColumnError",
    "RESERVED_COLUMNS",
    "infer_columns",
    "resolve_columns",
    "orthogonal_anova_table",
    "statsmodels_anova_table",
    "plot_f_statistics",
    "METHOD_ORTHOGONAL",
    "METHOD_OLS",
]

#: Column names that are never factors or responses.
RESERVED_COLUMNS = frozenset({"run", "seed", "run_id"})
#: Columns with at most this many distinct values are taken as factors by default.
MAX_FACTOR_LEVELS = 8

METHOD_ORTHOGONAL = ("main-effects ANOVA of an orthogonal design, Dang et al. (2021) eqs. 7-9 "
                     "with residual-error F (SPSS form); checked against statsmodels "
                     "anova_lm(typ=2) to 1e-8")
METHOD_OLS = "statsmodels ols + anova_lm(typ=2), main effects, categorical factors"


class ColumnError(ValueError):
    """A requested column is missing or unusable; ``column`` names it."""

    def __init__(self, message: str, column: str | None = None):
        super().__init__(message)
        self.column = column


# ---------------------------------------------------------------------------------------------
# column selection
# ---------------------------------------------------------------------------------------------
def infer_columns(table: pd.DataFrame, max_levels: int = MAX_FACTOR_LEVELS) -> tuple[list[str], list[str]]:
    """Guess factor and response columns of a sweep table (one row per run).

    Factors are the columns with at most ``max_levels`` distinct values that are not named
    ``run``, ``seed`` or ``run_id``; responses are the remaining numeric columns. For Dang et al.
    (2021), Table 5 this gives the nine Table 4 factors and the six macro-parameters.
    """
    factors, responses = [], []
    for col in table.columns:
        if str(col).lower() in RESERVED_COLUMNS:
            continue
        if table[col].nunique(dropna=True) <= max_levels:
            factors.append(str(col))
        elif pd.api.types.is_numeric_dtype(table[col]):
            responses.append(str(col))
    return factors, responses


def resolve_columns(table: pd.DataFrame, factors: Sequence[str] | None,
                    responses: Sequence[str] | None, *, numeric_factors: bool = False
                    ) -> tuple[list[str], list[str]]:
    """Validate requested columns, filling unspecified ones with :func:`infer_columns`.

    Raises
    ------
    ColumnError
        Unknown column, non-numeric response (or factor when ``numeric_factors``), a column
        used as both factor and response, or nothing left to analyse.
    """
    guess_f, guess_r = infer_columns(table)
    factors = list(factors) if factors else [f for f in guess_f if f not in (responses or ())]
    responses = list(responses) if responses else [r for r in guess_r if r not in factors]
    for col in (*factors, *responses):
        if col not in table.columns:
            raise ColumnError(f"unknown column {col!r}; the table has: "
                              f"{', '.join(map(str, table.columns))}", col)
    for col in responses if not numeric_factors else (*factors, *responses):
        if not pd.api.types.is_numeric_dtype(table[col]):
            raise ColumnError(f"column {col!r} is not numeric (dtype {table[col].dtype})", col)
    both = set(factors) & set(responses)
    if both:
        col = sorted(both)[0]
        raise ColumnError(f"column {col!r} is given as both a factor and a response", col)
    if not factors:
        raise ColumnError("no factor columns (give them explicitly, or use columns with "
                          f"<= {MAX_FACTOR_LEVELS} distinct values)")
    if not responses:
        raise ColumnError("no response columns (numeric columns that are not factors)")
    return factors, responses


def _q(name: str) -> str:
    """Quote a column name for a patsy formula when needed (``lambda`` is a keyword)."""
    return name if name.isidentifier() and not keyword.iskeyword(name) else f'Q("{name}")'


# ---------------------------------------------------------------------------------------------
# the two computations
# ---------------------------------------------------------------------------------------------
def orthogonal_anova_table(table: pd.DataFrame, response: str, factors: Sequence[str],
                           denominator: Literal["residual", "total"] = "residual") -> pd.DataFrame:
    """Main-effects ANOVA of an orthogonal design by Dang et al. (2021) eqs. (7)-(10).

    Parameters
    ----------
    table : DataFrame
        One row per run; must be strength-2 orthogonal (balanced) in ``factors``.
    response : str
    factors : sequence of str
    denominator : {"residual", "total"}
        ``"residual"``: F_j = (SS_j/f_j) / (SS_e/f_e), the SPSS / standard form (default).
        ``"total"``: eq. (10) exactly as printed, F_j = (SS_j/f_j) / (SS_T/f_T), with p from
        F(f_j, f_T).

    Returns
    -------
    DataFrame
        Index: factors then ``"Residual"``; columns ``ss``, ``df``, ``ms``, ``F``, ``p``.
    """
    data = table[[*factors, response]].dropna()
    if not is_strength2_orthogonal(data[list(factors)]):
        raise ValueError(f"eqs. 7-10 need a strength-2 orthogonal design; the factors "
                         f"{list(factors)} are not (response {response!r})")
    y = data[response].to_numpy(dtype=float)
    n = y.size
    correction = y.sum() ** 2 / n
    ss_total = float(np.sum(y ** 2) - correction)                      # eq. (7)
    df_total = n - 1                                                   # eq. (9)
    rows = {}
    for f in factors:
        level_sums = data.groupby(f, sort=True)[response].sum().to_numpy()   # K_k
        r = level_sums.size
        ss = float(r / n * np.sum(level_sums ** 2) - correction)          # eq. (8)
        rows[f] = (ss, r - 1)                                              # eq. (9)
    ss_resid = ss_total - sum(v[0] for v in rows.values())
    df_resid = df_total - sum(v[1] for v in rows.values())
    if df_resid <= 0:
        raise ValueError(f"response {response!r}: the main-effects model with {len(factors)} "
                         f"factors is saturated ({n} runs, no residual degrees of freedom); "
                         "pool weak factors or replicate runs")
    if denominator == "residual":
        ms_den, df_den = ss_resid / df_resid, df_resid
    elif denominator == "total":
        ms_den, df_den = ss_total / df_total, df_total                    # eq. (10) as printed
    else:
        raise ValueError(f"denominator must be 'residual' or 'total', got {denominator!r}")
    out = pd.DataFrame(
        [(ss, df, ss / df, (ss / df) / ms_den, float(stats.f.sf((ss / df) / ms_den, df, df_den)))
         for ss, df in rows.values()],
        index=list(rows), columns=["ss", "df", "ms", "F", "p"])
    out.loc["Residual"] = [ss_resid, df_resid, ss_resid / df_resid, np.nan, np.nan]
    out["df"] = out["df"].astype(int)
    return out


def statsmodels_anova_table(table: pd.DataFrame, response: str, factors: Sequence[str]) -> pd.DataFrame:
    """statsmodels ``ols(response ~ C(F1) + ... )`` + ``anova_lm(typ=2)``, same layout as
    :func:`orthogonal_anova_table`."""
    import statsmodels.api as sm
    import statsmodels.formula.api as smf

    data = table[[*factors, response]].dropna()
    formula = f"{_q(response)} ~ " + " + ".join(f"C({_q(f)})" for f in factors)
    df_factors = sum(data[f].nunique() - 1 for f in factors)
    if len(data) - 1 - df_factors <= 0:
        raise ValueError(f"response {response!r}: the main-effects model with {len(factors)} "
                         f"factors is saturated ({len(data)} runs, {df_factors} factor degrees "
                         "of freedom, none left for the residual); pool weak factors or "
                         "replicate runs")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # rank deficiency is reported below instead
        model = smf.ols(formula, data=data).fit()
    if round(model.df_model) < df_factors:
        raise ValueError(f"response {response!r}: the factors {list(factors)} are confounded in "
                         f"this table (design rank {round(model.df_model) + 1} < "
                         f"{df_factors + 1}); their effects cannot be separated")
    aov = sm.stats.anova_lm(model, typ=2)
    aov.index = [*factors, "Residual"]
    out = pd.DataFrame({"ss": aov["sum_sq"], "df": aov["df"].round().astype(int)})
    out["ms"] = out["ss"] / out["df"]
    out["F"] = aov["F"]
    out["p"] = aov["PR(>F)"]
    return out


def _assert_agree(ours: pd.DataFrame, ref: pd.DataFrame, response: str, rtol: float = 1e-8) -> None:
    for col in ("ss", "F", "p"):
        a = ours[col].to_numpy(dtype=float)
        b = ref[col].to_numpy(dtype=float)
        ok = np.isnan(a) == np.isnan(b)
        scale = np.nanmax(np.abs(b)) if np.any(~np.isnan(b)) else 1.0
        fin = ~np.isnan(a)
        ok[fin] = np.abs(a[fin] - b[fin]) <= rtol * np.abs(b[fin]) + 1e-12 * scale
        if not ok.all():
            raise RuntimeError(f"response {response!r}: eqs. 7-10 and statsmodels anova_lm "
                               f"disagree in {col!r}: {a} vs {b}")
    if not (ours["df"].to_numpy() == ref["df"].to_numpy()).all():
        raise RuntimeError(f"response {response!r}: degrees of freedom disagree")


# ---------------------------------------------------------------------------------------------
# the plugin
# ---------------------------------------------------------------------------------------------
class TableParams(BaseModel):
    """The parameters every analysis of a study table takes: which columns are the factors and
    the responses, and the significance level."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    factors: list[str] | None = Field(None, description="Factor columns (default: inferred)")
    responses: list[str] | None = Field(None, description="Response columns (default: inferred)")
    alpha: float = Field(0.05, gt=0.0, lt=1.0, description="Significance level [-]")


class AnovaAnalysis:
    """Main-effects multifactor ANOVA of a sweep table (Dang et al. 2021, section 3.4).

    ``run`` returns, for each response R and factor F::

        {"responses": {R: {"factors": {F: {"F": float, "p": float, "significant": bool,
                                            "ss": float, "df": int}}}},
         "alpha": float, "method": str}

    ``significant`` is ``p <= alpha`` (the paper's "Sig <= alpha" rule). See the module
    docstring for eqs. (7)-(10) and the residual-error form used for F.
    """

    name: ClassVar[str] = "anova"
    requires: ClassVar[frozenset[str]] = frozenset()

    class Params(TableParams):
        """Parameters of :class:`AnovaAnalysis`."""

    def run(self, table: pd.DataFrame, params: "AnovaAnalysis.Params | dict | None" = None) -> dict[str, Any]:
        """Run the ANOVA on every response; see the class docstring for the returned shape."""
        p = params if isinstance(params, self.Params) else self.Params.model_validate(params or {})
        factors, responses = resolve_columns(table, p.factors, p.responses)
        out: dict[str, Any] = {}
        fallback = []
        for resp in responses:
            data = table[[*factors, resp]].dropna()
            ref = statsmodels_anova_table(data, resp, factors)
            if is_strength2_orthogonal(data[factors]):
                res = orthogonal_anova_table(data, resp, factors)
                _assert_agree(res, ref, resp)
            else:
                res = ref
                fallback.append(resp)
            out[resp] = {"factors": {
                f: {"F": float(res.at[f, "F"]), "p": float(res.at[f, "p"]),
                    "significant": bool(res.at[f, "p"] <= p.alpha),
                    "ss": float(res.at[f, "ss"]), "df": int(res.at[f, "df"])}
                for f in factors}}
        if not fallback:
            method = METHOD_ORTHOGONAL
        elif len(fallback) == len(responses):
            method = METHOD_OLS
        else:
            method = f"{METHOD_ORTHOGONAL}; {METHOD_OLS} for non-orthogonal {', '.join(fallback)}"
        return {"responses": out, "alpha": p.alpha, "method": method}


def significant_factors(result: dict[str, Any], response: str) -> list[str]:
    """Factors marked significant for ``response`` in an :class:`AnovaAnalysis` result."""
    return [f for f, v in result["responses"][response]["factors"].items() if v["significant"]]


# ---------------------------------------------------------------------------------------------
# Figure 4
# ---------------------------------------------------------------------------------------------
_LABELS = {
    "Ec_GPa": r"$E_c$", "Ec_bond_GPa": r"$\overline{E}_c$", "kn_ks": r"$k_n/k_s$",
    "kn_ks_bond": r"$\overline{k}_n/\overline{k}_s$", "sigma_c_bond_MPa": r"$\overline{\sigma}_c$",
    "K_sigma": r"$K_\sigma$", "mu": r"$\mu$", "phi_bond_deg": r"$\phi$", "lambda": r"$\lambda$",
    "UCS_MPa": "UCS [MPa]", "TS_MPa": "TS [MPa]", "E_GPa": "E [GPa]", "nu": r"$\nu$ [-]",
    "theta_deg": r"$\theta$ [deg]", "C_MPa": "C [MPa]",
}


def _residual_df(F: float, p: float, df1: int, max_df: int = 100000) -> int:
    """Recover the integer denominator df from (F, p, df1): p = P(F(df1, d) > F)."""
    d = np.arange(1, max_df + 1)
    sf = stats.f.sf(F, df1, d)
    best = int(np.argmin(np.abs(sf - p)))
    if abs(sf[best] - p) > 1e-9 * max(p, 1e-300) + 1e-14:
        raise ValueError("cannot recover the residual degrees of freedom; pass df_resid")
    return int(d[best])


def figure_paths(out_path: str | Path) -> tuple[Path, Path]:
    """The PNG and SVG a figure named ``out_path`` is written to: ``f.png`` or ``f.svg`` ->
    ``f.png``, ``f.svg``; any other name gets both suffixes added (``f.v2`` -> ``f.v2.png``)."""
    p = Path(out_path)
    base = p.with_suffix("") if p.suffix.lower() in (".png", ".svg") else p
    return base.with_name(base.name + ".png"), base.with_name(base.name + ".svg")


def plot_f_statistics(result: dict[str, Any], out_path: str | Path, *,
                      df_resid: int | dict[str, int] | None = None) -> list[Path]:
    """Bar chart of the F statistics, one panel per response (Dang et al. 2021, Figure 4).

    Each panel shows F per factor (significant bars filled, others hatched) and a dashed line
    at the critical value F_alpha(f_j, f_e).

    Parameters
    ----------
    result : dict
        Output of :meth:`AnovaAnalysis.run`.
    out_path : str or Path
        PNG path; an SVG with the same stem is written next to it. A path ending in neither
        ``.png`` nor ``.svg`` gets both suffixes added (``f`` -> ``f.png``, ``f.svg``).
    df_resid : int or dict response -> int, optional
        Residual degrees of freedom f_e. By default recovered from each response's (F, p, f_j),
        which is exact because p was computed from an integer f_e.

    Returns
    -------
    list of Path
        The PNG and SVG paths, as written.
    """
    from matplotlib.figure import Figure  # no pyplot: no global state, no GUI backend

    import rocklab

    alpha = float(result["alpha"])
    responses = list(result["responses"])
    ncol = min(3, len(responses))
    nrow = int(np.ceil(len(responses) / ncol))
    fig = Figure(figsize=(4.2 * ncol, 3.4 * nrow), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for k, resp in enumerate(responses):
        ax = axes.flat[k]
        facs = result["responses"][resp]["factors"]
        names = list(facs)
        fvals = np.array([facs[f]["F"] for f in names])
        sig = np.array([facs[f]["significant"] for f in names])
        if isinstance(df_resid, dict):
            dfe = df_resid[resp]
        elif df_resid is not None:
            dfe = int(df_resid)
        else:
            probe = next((f for f in names if 0 < facs[f]["p"] < 1 and facs[f]["F"] > 0), None)
            if probe is None:
                raise ValueError(f"{resp}: no factor with 0 < p < 1; pass df_resid")
            dfe = _residual_df(facs[probe]["F"], facs[probe]["p"], facs[probe]["df"])
        x = np.arange(len(names))
        ax.bar(x[sig], fvals[sig], color="tab:red", label=f"p ≤ {alpha:g}")
        ax.bar(x[~sig], fvals[~sig], color="white", edgecolor="tab:gray", hatch="///",
               label=f"p > {alpha:g}")
        for dff in sorted({facs[f]["df"] for f in names}):
            fcrit = stats.f.ppf(1 - alpha, dff, dfe)
            ax.axhline(fcrit, color="k", ls="--", lw=1)
            ax.annotate(rf"$F_{{{alpha:g}}}({dff},{dfe})$ = {fcrit:.2f}", (len(names) - 0.5, fcrit),
                        ha="right", va="bottom", fontsize=8,
                        bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
        ax.set_xticks(x, [_LABELS.get(f, f) for f in names], rotation=45, ha="right")
        ax.set_ylabel("F statistic [-]")
        ax.set_title(f"({chr(ord('a') + k)}) {_LABELS.get(resp, resp)}")
    axes.flat[0].legend(fontsize=8, loc="upper left")
    for ax in list(axes.flat)[len(responses):]:
        ax.set_visible(False)
    png, svg = figure_paths(out_path)
    png.parent.mkdir(parents=True, exist_ok=True)
    meta = {"Creator": f"rocklab {rocklab.__version__}"}
    fig.savefig(png, dpi=150, metadata={"Software": meta["Creator"]})
    fig.savefig(svg, metadata=meta)
    return [png, svg]
