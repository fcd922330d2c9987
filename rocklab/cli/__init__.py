"""The ``rocklab`` command line (typer): ``app`` is the console-script entry point.

Exit codes: 0 ok, 1 the run failed (numerical blow-up, a test that could not finish), 2 bad
input (spec, data set, table, result file, options): one line per problem,
``file:line: field: message (got value)``, never a traceback. An existing output is never
overwritten without ``--force``.

Only typer and rich are imported here; each command imports what it needs (numba, scipy,
h5py, pandas, matplotlib, dask), so ``rocklab --help`` is fast. The commands live in
:mod:`rocklab.cli.commands` (run, show, plot, export, schema, plugins, calibrate),
:mod:`rocklab.cli.init`,
:mod:`rocklab.cli.analyze`, :mod:`rocklab.cli.study`, :mod:`rocklab.cli.validate` and
:mod:`rocklab.cli.diagnose` and :mod:`rocklab.cli.report`; :mod:`rocklab.cli.common` holds the
one error helper.
"""
from __future__ import annotations

import typer

from rocklab.cli import commands as _commands
from rocklab.cli.analyze import analyze_app
from rocklab.cli.diagnose import diagnose as _diagnose
from rocklab.cli.init import init as _init
from rocklab.cli.report import report as _report
from rocklab.cli.study import study_app
from rocklab.cli.validate import validate_app

__all__ = ["app", "main"]

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="rocklab: a virtual rock-mechanics laboratory (2D bonded-particle DEM).")


def _print_version(value: bool) -> None:
    if value:
        import rocklab

        typer.echo(f"rocklab {rocklab.__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_print_version,
                                       is_eager=True, help="print rocklab's version and exit")):
    """rocklab: a virtual rock-mechanics laboratory (2D bonded-particle DEM)."""


app.command()(_init)
app.command()(_commands.run)
app.command()(_commands.show)
app.command()(_commands.plot)
app.command()(_commands.schema)
app.command("plugins")(_commands.list_plugins)
app.command()(_commands.calibrate)
app.command(help="What the simulation gets wrong against measured data, why, and the fix.")(
    _diagnose)
app.command("report")(_report)
_commands.export_app.command("vtk")(_commands.export_vtk_cmd)
app.add_typer(_commands.export_app, name="export")
app.add_typer(analyze_app, name="analyze", help="ANOVA, regression and plugin analyses of a tidy table.")
app.add_typer(study_app, name="study", help="Run and resume studies (designs on Dask).")
app.add_typer(validate_app, name="validate",
              help="Cross-checks against YADE; `validate all`: no committed report is stale.")


def main() -> None:  # pragma: no cover
    app()
