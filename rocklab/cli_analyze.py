"""``rocklab analyze``: ANOVA and regression of a sweep table (one CSV row per run).

Mounted by ``rocklab/cli.py`` as ``app.add_typer(analyze_app, name="analyze")``::

    rocklab analyze anova TABLE.csv [--factors a,b] [--responses y1,y2] [--alpha 0.05]
                                    [--json OUT.json] [--figure OUT.png]
    rocklab analyze regression TABLE.csv [--factors ...] [--responses ...] [--alpha 0.05]
                                         [--criterion bic|aic] [--all-factors] [--json OUT.json]

Without ``--factors``/``--responses`` the factors are the columns with at most 8 distinct values
(except ``run``, ``seed``, ``run_id``) and the responses the other numeric columns.

Exit codes: 0 success; 2 bad input (missing or unreadable file, unknown or non-numeric column,
invalid option, saturated model), with the message on stderr naming the file and column;
1 an internal inconsistency (the eqs. 7-10 / statsmodels cross-check failed).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Optional

import pandas as pd
import typer
from pydantic import ValidationError
from rich.console import Console
from rich.table import Table

from rocklab.analysis.anova import AnovaAnalysis, ColumnError, plot_f_statistics
from rocklab.analysis.regression import RegressionAnalysis

analyze_app = typer.Typer(no_args_is_help=True,
                          help="Analyse a sweep table: multifactor ANOVA and regression.")


def _fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def _split(option: Optional[str]) -> Optional[list[str]]:
    if option is None:
        return None
    names = [s.strip() for s in option.split(",") if s.strip()]
    return names or None


def _read_table(path: Path) -> pd.DataFrame:
    if not path.exists():
        _fail(f"table file '{path}' not found")
    if not path.is_file():
        _fail(f"table '{path}' is not a file")
    try:
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        _fail(f"cannot read '{path}' as CSV: {exc}")
    if table.empty:
        _fail(f"table '{path}' has no rows")
    return table


def _run(analysis: Any, table: pd.DataFrame, path: Path, params: dict[str, Any]) -> dict[str, Any]:
    try:
        p = analysis.Params(**params)
    except ValidationError as exc:
        errs = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
        _fail(f"invalid option for {analysis.name}: {errs}")
    try:
        return analysis.run(table, p)
    except ColumnError as exc:
        _fail(f"{path}: {exc}")
    except ValueError as exc:
        _fail(f"{path}: {exc}")
    except RuntimeError as exc:
        _fail(f"{path}: {exc}", code=1)
    raise AssertionError("unreachable")


def _write_json(result: dict[str, Any], out: Optional[Path]) -> None:
    if out is None:
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")


def _fmt(x: float) -> str:
    return f"{x:.4g}"


@analyze_app.command("anova")
def anova_cmd(
    table: Path = typer.Argument(..., help="CSV table, one row per run."),
    factors: Optional[str] = typer.Option(None, "--factors", help="Comma-separated factor columns."),
    responses: Optional[str] = typer.Option(None, "--responses", help="Comma-separated response columns."),
    alpha: float = typer.Option(0.05, "--alpha", help="Significance level."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write the result as JSON here."),
    figure: Optional[Path] = typer.Option(None, "--figure", help="Write the F-statistic chart (PNG + SVG)."),
) -> None:
    """Main-effects multifactor ANOVA (Dang et al. 2021, eqs. 7-10, residual-error F)."""
    data = _read_table(table)
    result = _run(AnovaAnalysis(), data, table,
                  {"factors": _split(factors), "responses": _split(responses), "alpha": alpha})
    console = Console()
    for resp, body in result["responses"].items():
        t = Table(title=f"ANOVA of {resp} (alpha = {alpha:g})")
        for col in ("factor", "SS", "df", "F", "p", "significant"):
            t.add_column(col, justify="left" if col == "factor" else "right")
        for f, v in body["factors"].items():
            t.add_row(f, _fmt(v["ss"]), str(v["df"]), _fmt(v["F"]), _fmt(v["p"]),
                      "yes" if v["significant"] else "no")
        console.print(t)
    console.print(f"method: {result['method']}")
    _write_json(result, json_out)
    if figure is not None:
        for path in plot_f_statistics(result, figure):
            console.print(f"wrote {path}")


@analyze_app.command("regression")
def regression_cmd(
    table: Path = typer.Argument(..., help="CSV table, one row per run."),
    factors: Optional[str] = typer.Option(None, "--factors", help="Comma-separated factor columns."),
    responses: Optional[str] = typer.Option(None, "--responses", help="Comma-separated response columns."),
    alpha: float = typer.Option(0.05, "--alpha", help="Significance level (ANOVA and terms)."),
    criterion: str = typer.Option("bic", "--criterion", help="Information criterion: bic or aic."),
    significant_only: bool = typer.Option(True, "--significant-only/--all-factors",
                                          help="Regress on ANOVA-significant factors only."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write the result as JSON here."),
) -> None:
    """Regress each response on its significant factors (Dang et al. 2021, eqs. 11-16)."""
    data = _read_table(table)
    result = _run(RegressionAnalysis(), data, table,
                  {"factors": _split(factors), "responses": _split(responses), "alpha": alpha,
                   "criterion": criterion, "significant_only": significant_only})
    console = Console()
    for resp, body in result["responses"].items():
        t = Table(title=f"regression of {resp}",
                  caption=f"{body['formula']}; R2 = {body['r2']:.4f}, adj. R2 = {body['adj_r2']:.4f}")
        for col in ("term", "coefficient", "95% CI", "p"):
            t.add_column(col, justify="left" if col == "term" else "right")
        for term, coef in body["terms"].items():
            lo, hi = body["ci95"][term]
            t.add_row(term, _fmt(coef), f"[{_fmt(lo)}, {_fmt(hi)}]", _fmt(body["pvalues"][term]))
        console.print(t)
    console.print(f"method: {result['method']}")
    _write_json(result, json_out)
