"""``rocklab study``: run parameter studies (designs of run specs) resumably on dask.

Mounted by :mod:`rocklab.cli` as ``app.add_typer(study_app, name="study")``::

    rocklab study run STUDY.yaml --out DIR [--scheduler ADDR] [--workers N] [--quiet]
    rocklab study resume DIR [--scheduler ADDR] [--workers N] [--quiet] [--retry-failed]
    rocklab study status DIR [--json]

``--workers 1`` runs in this process, one run after another (as ``rocklab run --workers 1``
and ``rocklab calibrate --workers 1`` do). Without ``--scheduler``/``--workers`` a local
cluster with one single-threaded worker per core is used.

Exit codes: 0 every run finished ok; 1 the study finished but some runs failed (their errors
are in DIR/runs/<run_id>.json and DIR/results.csv); 2 bad input (study spec, folder, options);
130 interrupted (continue with ``rocklab study resume DIR``).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from rocklab.cli.common import bad_input as _bad_input
from rocklab.cli.common import err, out, workers_option

study_app = typer.Typer(no_args_is_help=True,
                        help="Parameter studies: designs of run specs, run resumably on dask.")


def _runner_workers(workers: Optional[int]) -> Optional[int]:
    """The study runner's worker count for ``--workers``: 1 (this process) is its 0."""
    return 0 if workers == 1 else workers


def _report(report) -> None:
    from rich.table import Table

    table = Table(title=f"study {report.root}")
    for col in ("planned", "ok", "failed", "pending", "run now", "workers", "wall s"):
        table.add_column(col, justify="right")
    table.add_row(str(report.planned), str(report.ok), str(report.failed), str(report.pending),
                  str(len(report.executed)), str(report.n_workers or "in-process"),
                  f"{report.wall_s:.1f}")
    out.print(table)
    out.print(f"results: {Path(report.root) / 'results.csv'}")
    if report.failed:
        err.print(f"[yellow]{report.failed} run(s) failed[/]: see `rocklab study status "
                  f"{report.root}`", highlight=False)
        raise typer.Exit(1)


def _execute(fn, root, **kw) -> None:
    from rocklab.spec.loader import SpecError
    from rocklab.study.store import StudyStoreError

    try:
        report = fn(**kw)
    except SpecError as exc:
        _bad_input(str(exc))
    except StudyStoreError as exc:
        _bad_input(str(exc))
    except KeyboardInterrupt:
        err.print(f"interrupted: finished runs are kept; continue with "
                  f"`rocklab study resume {root}`", highlight=False)
        raise typer.Exit(130)
    _report(report)


#: the options ``study run`` and ``study resume`` share
SCHEDULER = typer.Option(None, "--scheduler", help="address of an existing dask scheduler")
WORKERS = workers_option("local worker processes: 1 runs in this process, N > 1 a local cluster "
                         "of N; default: one per core")
QUIET = typer.Option(False, "--quiet", help="no progress bar")


@study_app.command("run")
def run_cmd(
    study_file: Path = typer.Argument(..., help="study spec (YAML)"),
    out_dir: Path = typer.Option(..., "--out", help="new folder for the study store"),
    scheduler: Optional[str] = SCHEDULER,
    workers: Optional[int] = WORKERS,
    quiet: bool = QUIET,
    settings: Optional[list[str]] = typer.Option(
        None, "--set", help="FIELD.PATH=VALUE set in the study file before it is checked, "
                            "e.g. --set specimens.genesis=servo (repeatable; recorded in the "
                            "study folder)"),
):
    """Check STUDY_FILE completely, then execute every run into DIR."""
    from rocklab.spec.loader import SpecError
    from rocklab.study.runner import run_study
    from rocklab.study.spec import load_study

    study = study_file
    if settings:
        try:
            study = load_study(study_file, settings)
        except SpecError as exc:
            _bad_input(str(exc))
    _execute(run_study, out_dir, study=study, out=out_dir, scheduler=scheduler,
             workers=_runner_workers(workers), quiet=quiet, console=err)


@study_app.command("resume")
def resume_cmd(
    study_dir: Path = typer.Argument(..., help="study folder (made by `rocklab study run`)"),
    scheduler: Optional[str] = SCHEDULER,
    workers: Optional[int] = WORKERS,
    quiet: bool = QUIET,
    retry_failed: bool = typer.Option(False, "--retry-failed",
                                      help="also re-run the runs recorded as failed"),
):
    """Continue a study: execute only the runs that have no record yet."""
    from rocklab.study.runner import resume_study

    _execute(resume_study, study_dir, out=study_dir, scheduler=scheduler,
             workers=_runner_workers(workers),
             quiet=quiet, retry_failed=retry_failed, console=err)


@study_app.command("status")
def status_cmd(
    study_dir: Path = typer.Argument(..., help="study folder"),
    as_json: bool = typer.Option(False, "--json", help="print the status as JSON"),
):
    """Counts of planned, finished, failed and pending runs (rebuilds results.csv)."""
    from rocklab.study.runner import study_status
    from rocklab.study.store import StudyStoreError

    try:
        st = study_status(study_dir)
    except StudyStoreError as exc:
        _bad_input(str(exc))
    from rich.table import Table

    if as_json:
        typer.echo(json.dumps(st, indent=1))
        return
    table = Table(title=f"study {st['study']} ({st['root']})")
    for col in ("planned", "ok", "failed", "pending", "running", "run time s"):
        table.add_column(col, justify="right")
    table.add_row(str(st["planned"]), str(st["ok"]), str(st["failed"]), str(st["pending"]),
                  "yes" if st["running"] else "no", f"{st['wall_s_total']:.1f}")
    out.print(table)
    if st["failed_runs"]:
        ft = Table(title="failed runs")
        ft.add_column("run_id")
        ft.add_column("error")
        for k, v in st["failed_runs"].items():
            ft.add_row(k, str(v))
        out.print(ft)
