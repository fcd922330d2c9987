"""``rocklab analyze``: the analyses of the ``rocklab.analyses`` registry on a tidy table.

Mounted by :mod:`rocklab.cli`::

    rocklab analyze anova TABLE.csv [--factors a,b] [--responses y1,y2] [--alpha 0.05]
                                    [--json OUT.json] [--figure OUT.png]
    rocklab analyze regression TABLE.csv [--factors ...] [--responses ...] [--alpha 0.05]
                                         [--criterion bic|aic] [--all-factors] [--json OUT.json]
    rocklab analyze NAME TABLE.csv [--PARAM VALUE ...] [--json OUT.json]

Every analysis of the registry is a subcommand: ``anova`` and ``regression`` print tables, any
other (a third party's) gets one option per field of its ``Params`` and prints its result as
JSON. Without ``--factors``/``--responses`` the factors are the columns with at most 8 distinct
values (except ``run``, ``seed``, ``run_id``; constant and empty columns are left out with a
notice) and the responses the other numeric columns.

Exit codes: 0 success; 2 bad input (missing or unreadable file, duplicate, unknown, non-numeric,
empty or constant column, a non-finite cell, invalid option, saturated model), with the message
on stderr naming the file, row and column; 1 an internal inconsistency (the eqs. 7-10 /
statsmodels cross-check failed).
"""
from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any, Optional, Union, get_args, get_origin

import typer
from typer.core import TyperGroup

from rocklab.cli.common import bad_input, check_output_file, note, out

BUILTIN = ("anova", "regression")


class AnalyzeGroup(TyperGroup):
    """The built-in commands, plus one generic command per other registered analysis."""

    def list_commands(self, ctx) -> list[str]:
        from rocklab import plugins

        names = list(super().list_commands(ctx))
        return names + [n for n in plugins.analyses.declared_names() if n not in names]

    def get_command(self, ctx, name: str):
        cmd = super().get_command(ctx, name)
        if cmd is not None:
            return cmd
        from rocklab import plugins

        try:
            info = plugins.analyses.info(name)
        except Exception:
            return None
        return _generic_command(info)


analyze_app = typer.Typer(cls=AnalyzeGroup, no_args_is_help=True,
                          help="Analyse a sweep table: multifactor ANOVA, regression, plugins.")


def _split(option: Optional[str]) -> Optional[list[str]]:
    if option is None:
        return None
    names = [s.strip() for s in option.split(",") if s.strip()]
    return names or None


# --------------------------------------------------------------------------------------------
# the table
def read_table(path: Path):
    """A CSV table; exit 2 when missing, unreadable, empty or with a repeated column name."""
    import pandas as pd

    path = Path(path)
    if not path.exists():
        bad_input(f"table file '{path}' not found")
    if not path.is_file():
        bad_input(f"table '{path}' is not a file")
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            header = next(csv.reader(fh), [])
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, csv.Error,
            OSError) as exc:
        bad_input(f"cannot read '{path}' as CSV: {exc}")
    seen: dict[str, int] = {}
    for i, name in enumerate(c.strip() for c in header):
        if name in seen:
            bad_input(f"column {name!r} appears twice (columns {seen[name] + 1} and {i + 1}); "
                      "rename one", file=path, line=1, field=name)
        seen[name] = i
    if table.empty:
        bad_input(f"table '{path}' has no rows")
    return table


def check_columns(table, path: Path, factors: list[str], responses: list[str], *,
                  finite_only: bool = False) -> None:
    """Exit 2 on a non-finite cell, an empty column, a factor with one level or a constant
    response; a notice names the rows left out for missing values.

    ``finite_only`` checks the cells only (for analyses whose use of columns is unknown).
    """
    import numpy as np
    import pandas as pd

    for col in (*factors, *responses):
        s = table[col]
        if pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s):
            bad = np.flatnonzero(np.isinf(s.to_numpy(dtype=float)))
            if bad.size:
                r = int(bad[0]) + 1
                bad_input(f"row {r} (1-based data row): must be a finite number",
                          file=path, field=col, value=s.iloc[r - 1])
        if s.isna().all() and not finite_only:
            bad_input("the column is empty (every value missing)", file=path, field=col)
    if finite_only:
        return
    for col in factors:
        if table[col].nunique(dropna=True) < 2:
            bad_input("a factor needs at least 2 levels; this column is constant",
                      file=path, field=col, value=table[col].dropna().iloc[0])
    for col in responses:
        if table[col].nunique(dropna=True) < 2:
            bad_input("the response is constant; there is no variation to analyse",
                      file=path, field=col, value=table[col].dropna().iloc[0])
    missing = table[[*factors, *responses]].isna().any(axis=1).to_numpy()
    if missing.any():
        rows = [int(i) + 1 for i in np.flatnonzero(missing)]
        shown = ", ".join(map(str, rows[:10])) + (", ..." if len(rows) > 10 else "")
        note(f"{path}: {len(rows)} row(s) with missing values are left out where they are "
             f"missing (data rows {shown})")


def _columns(table, path: Path, factors, responses, numeric_factors: bool):
    """Factor and response columns, checked; inferred ones skip constant and empty columns."""
    from rocklab.analysis.anova import ColumnError, infer_columns, resolve_columns

    if not factors:
        guess, _ = infer_columns(table)
        skip = [c for c in guess if table[c].nunique(dropna=True) < 2 and c not in (responses or ())]
        if skip:
            note(f"{path}: constant or empty column(s) {', '.join(skip)} are not used as factors")
            factors = [c for c in guess if c not in skip and c not in (responses or ())] or None
    try:
        factors, responses = resolve_columns(table, factors, responses,
                                             numeric_factors=numeric_factors)
    except ColumnError as exc:
        bad_input(f"{path}: {exc}")
    check_columns(table, path, factors, responses)
    return factors, responses


def _params(analysis: Any, values: dict[str, Any]):
    from pydantic import ValidationError

    try:
        return analysis.Params(**values)
    except ValidationError as exc:
        errs = "; ".join(f"--{'.'.join(map(str, e['loc'])).replace('_', '-')}: {e['msg']}"
                         f" (got {e.get('input')!r})" for e in exc.errors())
        bad_input(f"invalid option for {analysis.name}: {errs}")


def _run(analysis: Any, table, path: Path, params) -> dict[str, Any]:
    import numpy as np

    try:
        return analysis.run(table, params)
    except RuntimeError as exc:
        from rocklab.cli.common import failed

        failed(f"{path}: {exc}")
    except ValueError as exc:
        bad_input(f"{path}: {exc}")
    except (ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as exc:
        bad_input(f"{path}: {analysis.name} cannot be computed on this table "
                  f"({type(exc).__name__}: {exc})")
    raise AssertionError("unreachable")


def _write_json(result: dict[str, Any], target: Optional[Path]) -> None:
    if target is None:
        return
    try:
        from rocklab.jsonio import jsonable  # numpy: imported by the command, not by --help

        target.write_text(json.dumps(jsonable(result), indent=2) + "\n")
    except OSError as exc:
        bad_input(f"cannot write: {exc.strerror or exc}", field="--json", value=str(target))


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _named(column: str, label) -> str:
    """``C [MPa] (C_MPa)``: a column's name with its unit, and the column itself."""
    text = label(column)
    return column if text == column else f"{text} ({column})"


def _analysis(name: str):
    from rocklab import plugins

    try:
        cls = plugins.analyses.get(name)
    except Exception as exc:
        bad_input(str(exc))
    return cls() if isinstance(cls, type) else cls


# --------------------------------------------------------------------------------------------
# built-in commands
def _table_analysis(name: str, table: Path, values: dict[str, Any], json_out: Optional[Path],
                    figure: Optional[Path], numeric_factors: bool):
    """The built-in analysis ``name`` run on the CSV ``table``, in the order a user's mistakes
    are reported: its options ``values`` (``factors``/``responses`` comma-separated), the
    output files, the table and its columns. Returns the result and the checked ``json_out``
    and ``figure`` paths (``None`` stays ``None``)."""
    analysis = _analysis(name)
    p = _params(analysis, {**values, "factors": _split(values["factors"]),
                           "responses": _split(values["responses"])})
    json_out = check_output_file(json_out, "--json") if json_out is not None else None
    figure = check_output_file(figure, "--figure") if figure is not None else None
    data = read_table(table)
    f, r = _columns(data, table, p.factors, p.responses, numeric_factors=numeric_factors)
    result = _run(analysis, data, table, p.model_copy(update={"factors": f, "responses": r}))
    return result, json_out, figure


#: the options of the built-in commands that mean the same in each
TABLE = typer.Argument(..., help="CSV table, one row per run.")
FACTORS = typer.Option(None, "--factors", help="Comma-separated factor columns.")
RESPONSES = typer.Option(None, "--responses", help="Comma-separated response columns.")
JSON_OUT = typer.Option(None, "--json", help="Write the result as JSON here.")


@analyze_app.command("anova")
def anova_cmd(
    table: Path = TABLE,
    factors: Optional[str] = FACTORS,
    responses: Optional[str] = RESPONSES,
    alpha: float = typer.Option(0.05, "--alpha", help="Significance level."),
    json_out: Optional[Path] = JSON_OUT,
    figure: Optional[Path] = typer.Option(None, "--figure", help="Write the F-statistic chart (PNG + SVG)."),
) -> None:
    """Main-effects multifactor ANOVA (Dang et al. 2021, eqs. 7-10, residual-error F)."""
    from rich.table import Table

    result, json_out, figure = _table_analysis(
        "anova", table, {"factors": factors, "responses": responses, "alpha": alpha},
        json_out, figure, numeric_factors=False)
    from rocklab.labels import label, symbol

    for resp, body in result["responses"].items():
        t = Table(title=f"ANOVA of {_named(resp, label)} (alpha = {alpha:g})")
        for col in ("factor", "column", "SS", "df", "F", "p", "significant"):
            t.add_column(col, justify="left" if col in ("factor", "column") else "right")
        for fac, v in body["factors"].items():
            t.add_row(symbol(fac), fac, _fmt(v["ss"]), str(v["df"]), _fmt(v["F"]), _fmt(v["p"]),
                      "yes" if v["significant"] else "no")
        out.print(t)
    out.print(f"method: {result['method']}")
    _write_json(result, json_out)
    if json_out is not None:
        out.print(f"wrote {json_out}")
    if figure is not None:
        from rocklab.analysis.anova import plot_f_statistics

        files = plot_f_statistics(result, figure)
        out.print(f"wrote {' and '.join(str(p) for p in files)}")


@analyze_app.command("regression")
def regression_cmd(
    table: Path = TABLE,
    factors: Optional[str] = FACTORS,
    responses: Optional[str] = RESPONSES,
    alpha: float = typer.Option(0.05, "--alpha", help="Significance level (ANOVA and terms)."),
    criterion: str = typer.Option("bic", "--criterion", help="Information criterion: bic or aic."),
    significant_only: bool = typer.Option(True, "--significant-only/--all-factors",
                                          help="Regress on ANOVA-significant factors only."),
    json_out: Optional[Path] = JSON_OUT,
) -> None:
    """Regress each response on its significant factors (Dang et al. 2021, eqs. 11-16)."""
    from rich.table import Table

    result, json_out, _ = _table_analysis(
        "regression", table, {"factors": factors, "responses": responses, "alpha": alpha,
                              "criterion": criterion, "significant_only": significant_only},
        json_out, None, numeric_factors=True)
    from rocklab.labels import formula_label, label, term_label

    for resp, body in result["responses"].items():
        # terms as the paper writes them (ln(E_c), λ, φ̄²); the JSON keeps the patsy-style keys
        t = Table(title=f"regression of {_named(resp, label)}",
                  caption=f"{formula_label(resp, list(body['terms']))}; R² = {body['r2']:.4f}, "
                          f"adj. R² = {body['adj_r2']:.4f}")
        for col in ("term", "coefficient", "95% CI", "p"):
            t.add_column(col, justify="left" if col == "term" else "right")
        for term, coef in body["terms"].items():
            lo, hi = body["ci95"][term]
            t.add_row(term_label(term), _fmt(coef), f"[{_fmt(lo)}, {_fmt(hi)}]",
                      _fmt(body["pvalues"][term]))
        out.print(t)
    out.print(f"method: {result['method']}")
    _write_json(result, json_out)
    if json_out is not None:
        out.print(f"wrote {json_out}")


# --------------------------------------------------------------------------------------------
# any other registered analysis
def _is_list(annotation: Any) -> bool:
    if get_origin(annotation) is list:
        return True
    if get_origin(annotation) is Union or type(annotation).__name__ == "UnionType":
        return any(_is_list(a) for a in get_args(annotation))
    return False


def _generic_command(info):
    """A click command for a registered analysis: TABLE, one option per Params field, --json."""
    import click

    obj = info.obj
    params_cls = getattr(obj, "Params", None)
    fields = dict(params_cls.model_fields) if params_cls is not None else {}
    options: list[click.Parameter] = [click.Argument(["table"], type=click.Path(path_type=Path))]
    for fname, f in fields.items():
        flag = "--" + fname.replace("_", "-")
        lst = _is_list(f.annotation)
        desc = (f.description or "") + (" (comma-separated)" if lst else "")
        if f.annotation is bool:
            options.append(click.Option([f"{flag}/--no-{fname.replace('_', '-')}", fname],
                                        default=None, help=desc))
        else:
            options.append(click.Option([flag, fname], type=str, default=None, help=desc))
    options.append(click.Option(["--json", "json_out"], type=click.Path(path_type=Path),
                                default=None, help="Write the result as JSON here."))

    def callback(table: Path, json_out: Optional[Path], **given: Any) -> None:
        analysis = obj() if isinstance(obj, type) else obj
        values = {k: (_split(v) if _is_list(fields[k].annotation) and isinstance(v, str) else v)
                  for k, v in given.items() if v is not None}
        p = _params(analysis, values) if params_cls is not None else values
        target = check_output_file(json_out, "--json") if json_out is not None else None
        data = read_table(table)
        check_columns(data, table, [], list(data.columns), finite_only=True)
        result = _run(analysis, data, table, p)
        from rocklab.jsonio import jsonable

        typer.echo(json.dumps(jsonable(result), indent=2))
        _write_json(result, target)

    doc = (getattr(obj, "__doc__", None) or f"the {info.name} analysis").strip().splitlines()[0]
    return click.Command(info.name, params=options, callback=callback,
                         help=f"{doc} [{info.dist} {info.version}]")
