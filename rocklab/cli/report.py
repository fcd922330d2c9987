"""``rocklab report PATH``: one self-contained HTML page of a run, calibration, diagnosis or
study folder (:mod:`rocklab.results.report`); and :func:`write_report_beside`, the hook with
which ``run``, ``calibrate`` and ``diagnose`` write ``report.html`` beside their results.

Registered by :mod:`rocklab.cli`. Exit codes: 0 written, 2 not such a folder.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from rocklab.cli.common import bad_input, out, warn


def report(
    path: Path = typer.Argument(..., help="a run folder (result.h5, summary.json), a calibration "
                                          "folder (calibration.json), a diagnosis folder "
                                          "(findings.json) or a study folder"),
    out_path: Optional[Path] = typer.Option(None, "--out",
                                            help="HTML file to write (default PATH/report.html)"),
):
    """Write one self-contained HTML page of a result: spec, properties with units, measured
    against simulated with the seed spread, checks and warnings, every figure (inline SVG) and
    the provenance."""
    from rocklab.results.report import ReportError, write_report

    if not path.exists():
        bad_input("no such file or folder", file=path)
    try:
        target = write_report(path, out_path)
    except ReportError as exc:
        bad_input(str(exc))
    out.print(f"wrote {target}")


def write_report_beside(folder: Path) -> Path | None:
    """Write ``folder/report.html``; a report that cannot be written is a warning, never a
    failed command (the results are already on disk)."""
    try:
        from rocklab.results.report import write_report

        return write_report(folder)
    except Exception as exc:  # noqa: BLE001 - the command's results stand without the page
        warn(f"report.html not written ({type(exc).__name__}: {str(exc)[:200]})")
        return None
