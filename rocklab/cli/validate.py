"""``rocklab validate``: cross-checks against other codes, and the staleness check of every
committed validation report.

Mounted by :mod:`rocklab.cli` as ``app.add_typer(validate_app, name="validate")``::

    rocklab validate yade [--size ci|full] [--out DIR] [--keep-raw] [--yade-workers K]
                          [--check COMMITTED/results.json]

``yade`` runs the three issue-4 cases (two bonded particles, unbonded assemblies, bonded elastic
specimens) in rocklab and in YADE 2023.02a, and writes the raw file ``DIR/results.json`` (rows and
the commit the run was made on), ``DIR/results.md`` and ``DIR/results.csv`` rendered from it, and
``DIR/fig_*.png`` (see :mod:`rocklab.crosscheck.yade`). ``DIR`` defaults to
``runs/validate-yade``, never to the committed results. ``--check FILE`` also compares the fresh
run with a committed raw file (e.g. ``validation/yade/ci/results.json``) and fails, naming the row,
both values and the tolerance, where a committed figure is not reproduced within its tolerance.

Exit codes: 0 every check within its tolerance (and, with ``--check``, every committed figure
reproduced); 1 at least one check failed, a committed figure is stale, or a run failed;
2 bad input or YADE not installed.

::

    rocklab validate all [--size ci|full] [--render-only] [--only NAME ...] [--manifest PATH]
                         [--json FILE]

``all`` checks every committed report listed in ``validation/manifest.yaml`` (issue 15) with
the checkout's runner ``validation/manifest.py``, found from the current folder up (exit 2
outside a checkout): each ``rendered`` entry is re-rendered from its committed
raw files in the repository (cwd = the folder holding ``validation/``) and compared byte for
byte with the committed report, whose bytes are always put back; ``no_raw`` entries are listed
in the summary with their reason; without ``--render-only`` each entry with a fresh command at
``--size`` (and a stated tolerance) recomputes into a temporary folder and compares with its
committed raw file. Prints ``ok`` / ``STALE`` (with the first differing lines) / ``ERROR``
(with the command's stderr tail) / ``NO RAW`` per entry. Exit codes: 0 nothing stale, failed
or out of tolerance (NO RAW entries do not fail); 1 something is; 2 bad input (unknown
``--only`` name, bad ``--size``, manifest missing or malformed: file, field and value named).
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from rocklab.cli.common import bad_input, check_output_dir, failed

validate_app = typer.Typer(no_args_is_help=True,
                           help="Cross-check the engine against other DEM codes, and check that "
                                "no committed validation report is stale.")


@validate_app.command("yade")
def yade(
    size: str = typer.Option("ci", "--size", help="case sizes: ci (minutes) or full"),
    out: Path = typer.Option(Path("runs/validate-yade"), "--out", help="output folder"),
    keep_raw: bool = typer.Option(False, "--keep-raw",
                                  help="keep the YADE inputs/outputs/logs in OUT/raw"),
    yade_workers: Optional[int] = typer.Option(None, "--yade-workers", min=1,
                                               help="YADE processes run at once, each single-threaded "
                                                    "(default: min(2, CPUs))"),
    check: Optional[Path] = typer.Option(None, "--check",
                                         help="a committed results.json: fail where a fresh run "
                                              "does not reproduce one of its figures"),
):
    """Run rocklab and YADE on identical specimens and compare (YADE 2023.02a)."""
    from rocklab.crosscheck import yade as V

    if size not in V.SIZES:
        bad_input(f"must be one of {', '.join(sorted(V.SIZES))}", field="--size", value=size)
    committed = None
    if check is not None:
        try:
            committed = V.load_results(check)
        except (OSError, ValueError) as exc:
            bad_input(str(exc), field="--check", value=str(check))
        if committed["meta"].get("sizes") != size:
            bad_input(f"{check} was written at --size {committed['meta'].get('sizes')}, not {size}",
                      field="--size", value=size)
    check_output_dir(out)
    try:
        V.find_yade()
    except V.YadeNotFoundError as exc:
        bad_input(str(exc))
    try:
        rows = V.run_all(size, out, keep_raw=keep_raw, yade_workers=yade_workers,
                         log=lambda s: typer.echo(s, err=True))
    except V.YadeRunError as exc:
        failed(str(exc))
    except OSError as exc:
        bad_input(f"cannot write: {exc}", field="--out", value=str(out))
    bad_rows = V.failed_rows(rows)
    width = max(len(r["case"]) for r in rows)
    for r in rows:
        diff = r["difference_percent"]
        tol = r["tolerance_percent"]
        typer.echo(f"{'ok  ' if r['passed'] else 'FAIL'} {r['case']:<{width}}  {r['quantity']}: "
                   f"diff {'n/a' if diff is None else f'{diff:+.3f}'} % (tol "
                   f"{'n/a' if tol is None else f'{tol:g}'} %)")
    typer.echo(f"{len(rows) - len(bad_rows)}/{len(rows)} checks passed; results in {out}/results.md")
    stale = []
    if committed is not None:
        stale = V.check_against(committed, V.load_results(out / "results.json"))
        for msg in stale:
            typer.echo(f"STALE {msg}")
        typer.echo(f"{check}: " + (f"{len(stale)} committed figure(s) not reproduced" if stale else
                                   f"all {len(committed['rows'])} committed rows reproduced within "
                                   "their tolerances"))
    if bad_rows or stale:
        raise typer.Exit(1)


def _checkout(start: Path) -> Path:
    """The rocklab checkout holding ``start``: the nearest folder, ``start`` or above, with
    ``validation/manifest.yaml`` and its runner ``validation/manifest.py`` (exit 2: none)."""
    start = start.resolve()
    for folder in (start, *start.parents):
        if (folder / "validation" / "manifest.yaml").is_file() \
                and (folder / "validation" / "manifest.py").is_file():
            return folder
    bad_input(f"validate all needs a rocklab checkout (validation/manifest.yaml not found under "
              f"{start} or above)")


def _runner(root: Path):
    """The manifest runner of the checkout at ``root`` (``validation/manifest.py``), loaded from
    its file: the checkout need not be on the path, and an installed rocklab ships no runner."""
    import importlib.util
    import sys

    name = "validation.manifest"
    path = root / "validation" / "manifest.py"
    loaded = sys.modules.get(name)
    if loaded is not None and Path(loaded.__file__).resolve() == path:
        return loaded  # the same file already imported (the tests import it as a package)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses resolve their annotations through sys.modules
    spec.loader.exec_module(module)
    return module


_MARK = {"ok": "ok    ", "STALE": "STALE ", "ERROR": "ERROR ", "FAIL": "FAIL  ", "NO RAW": "NO RAW",
         "SKIP": "SKIP  ", "FRESH ONLY": "FRESH "}


@validate_app.command("all")
def all_(
    size: str = typer.Option("ci", "--size", help="size of the fresh runs: ci or full"),
    render_only: bool = typer.Option(False, "--render-only",
                                     help="only re-render from the committed raw files (no fresh run)"),
    only: Optional[List[str]] = typer.Option(None, "--only",
                                             help="entry name(s) to check (repeat or comma-separate)"),
    manifest: Optional[Path] = typer.Option(None, "--manifest",
                                            help="the manifest; paths in it are relative to its "
                                                 "../.. (default: validation/manifest.yaml of the "
                                                 "checkout holding the current folder)"),
    json_out: Optional[Path] = typer.Option(None, "--json", help="write a JSON summary here"),
):
    """Re-render every committed validation report from its raw files and flag stale ones."""
    import json

    from rocklab.cli.common import check_output_file

    root = _checkout(Path.cwd())
    M = _runner(root)
    if manifest is None:
        manifest = root / "validation" / "manifest.yaml"
    if size not in M.SIZES:
        bad_input(f"must be one of {', '.join(M.SIZES)}", field="--size", value=size)
    if json_out is not None:
        check_output_file(json_out, "--json")
    try:
        man = M.load(manifest)
        entries = M.select(man, only)
    except M.ManifestError as exc:
        bad_input(exc.message, file=exc.file, field=exc.field,
                  **({} if exc.value is M.NO_VALUE else {"value": exc.value}))
    width = max((len(e.name) for e in entries), default=0)

    def show(o):
        head = f"{_MARK.get(o.state, o.state)} {o.name:<{width}}  [{o.kind}]"
        if o.state in ("ok",):
            typer.echo(f"{head}  {o.seconds:.0f} s")
        else:
            first, *rest = (o.detail or "").splitlines() or [""]
            typer.echo(f"{head}  {first}")
            for ln in rest:
                typer.echo(f"        {ln}")

    try:
        outcomes = M.run(man, entries, size=size, render_only=render_only, log=show)
    except KeyboardInterrupt:
        typer.echo("interrupted: the committed files of the entry being checked were restored",
                   err=True)
        raise typer.Exit(130)
    except M._Terminated:
        typer.echo("terminated: the committed files of the entry being checked were restored",
                   err=True)
        raise typer.Exit(143)
    counts = {}
    for o in outcomes:
        counts[o.state] = counts.get(o.state, 0) + 1
    typer.echo("")
    typer.echo("summary: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    no_raw = [o for o in outcomes if o.state == "NO RAW"]
    if no_raw:
        typer.echo(f"{len(no_raw)} report(s) have NO RAW file behind them (not checkable):")
        for o in no_raw:
            typer.echo(f"  - {o.name}: {o.detail}")
    bad = [o for o in outcomes if o.bad]
    if bad:
        typer.echo(f"{len(bad)} check(s) failed: " + ", ".join(f"{o.name} ({o.state})" for o in bad))
    if json_out is not None:
        json_out.write_text(json.dumps(M.summary_json(man, outcomes, size, render_only), indent=2)
                            + "\n")
    if bad:
        raise typer.Exit(1)
