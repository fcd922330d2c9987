"""``rocklab run | show | plot | export vtk | schema | plugins | calibrate``.

Heavy modules (numba, h5py, scipy, pandas, matplotlib, dask) are imported inside the commands.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import NamedTuple, Optional

import typer

from rocklab.cli.common import (bad_input, check_output_dir, err, failed, input_errors, out,
                                validated_options, warn, workers_option)

export_app = typer.Typer(no_args_is_help=True, help="Export results for other tools.")


# --------------------------------------------------------------------------------------------
# progress
class LineProgress:
    """Progress as plain lines with elapsed time, for a log file or a pipe.

    One line when a specimen is prepared, when a lab test or a stage (``triaxial 10 MPa``)
    starts and when a test ends, and at most one heartbeat line every ``every_s`` seconds.
    Every line is flushed.
    """

    def __init__(self, stream=None, n_tests: int = 0, every_s: float = 60.0, clock=time.perf_counter):
        self.stream = stream if stream is not None else sys.stderr
        self.n_tests = n_tests
        self.every_s = every_s
        self.clock = clock
        self.t0 = clock()
        self.started: set[str] = set()  # stages already announced (parallel stages interleave)
        self.last = self.t0
        self.done = 0

    def line(self, text: str) -> None:
        now = self.clock()
        self.last = now
        self.stream.write(f"[{now - self.t0:8.1f} s] {text}\n")
        self.stream.flush()

    def specimen(self, name: str) -> None:
        self.line(f"specimen {name}: preparing (packing, or read from the cache)")

    def update(self, test: str, axial_strain: float, stress_mpa: float) -> None:
        if test not in self.started:
            self.started.add(test)
            self.line(f"stage {test}: started (test {self.done + 1}/{self.n_tests})")
        elif self.clock() - self.last >= self.every_s:
            self.line(f"stage {test}: axial strain {100 * axial_strain:.3f} %, "
                      f"stress {stress_mpa:.2f} MPa")

    def test_done(self, result) -> None:
        self.done += 1
        # the test's stages may run again (the next packing seed): announce them again then
        self.started = {s for s in self.started
                        if s != result.test and not s.startswith(f"{result.test} ")}
        peak = result.summary.get("peak_stress_mpa") if hasattr(result, "summary") else None
        extra = f", peak {peak:.4g} MPa" if isinstance(peak, (int, float)) else ""
        self.line(f"test {self.done}/{self.n_tests} {result.test}: done in "
                  f"{getattr(result, 'wall_s', 0.0):.1f} s{extra}")


class _RichProgress:
    """Live display on a terminal: test, axial strain and stress of the current measurement."""

    def __init__(self, progress, task, lines: LineProgress):
        self.progress = progress
        self.task = task
        self.lines = lines

    def update(self, test: str, axial_strain: float, stress_mpa: float) -> None:
        self.progress.update(self.task, description=(
            f"{test:<16} strain {100 * axial_strain:6.3f} %  stress {stress_mpa:8.2f} MPa"))
        self.progress.advance(self.task)


# --------------------------------------------------------------------------------------------
# run
def _measured(spec, spec_file: Path) -> dict:
    """Measured properties of ``measured.dataset`` (relative to the spec's folder)."""
    from rocklab.data.dataset import DatasetError, load_dataset
    from rocklab.spec.loader import load_yaml

    if spec.measured is None:
        return {}
    rel = spec.measured.dataset
    ds_path = spec_file.parent / rel
    _, lines = load_yaml(spec_file)
    line = lines.nearest(("measured", "dataset"))
    if not ds_path.exists():
        bad_input(f"no data set at this path (relative to the spec's folder {spec_file.parent})",
                  file=spec_file, line=line, field="measured.dataset", value=rel)
    try:
        return load_dataset(ds_path).properties.as_dict()
    except DatasetError as exc:
        bad_input(f"{spec_file}:{line}: measured.dataset {rel!r} is not a valid data set:\n{exc}")


def _check_run_output(out_dir: Path, force: bool) -> tuple[Path, Path]:
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        bad_input("names an existing file, not a folder", field="--out", value=str(out_dir))
    result_path, summary_path = out_dir / "result.h5", out_dir / "summary.json"
    existing = [p for p in (result_path, summary_path) if p.exists()]
    if existing and not force:
        bad_input(f"{', '.join(map(str, existing))} exists; use --force to overwrite it")
    return result_path, summary_path


def run(
    spec_file: Path = typer.Argument(..., help="run spec (YAML)"),
    out_dir: Path = typer.Option(..., "--out", help="output folder"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
    workers: Optional[int] = workers_option(
        "worker processes for the lab tests (and triaxial confinements): 1 runs in this "
        "process, N > 1 in N processes; default: one per core (one per THREADS cores). "
        "Results are the same numbers for any count"),
    threads: Optional[int] = typer.Option(
        None, "--threads", min=1, max=1024,
        help="engine threads per lab test (overrides the spec's run.threads; default 1, the "
             "serial kernel): for one large specimen. The same numbers for any count > 1"),
):
    """Run the lab tests of SPEC_FILE; writes DIR/result.h5 and DIR/summary.json.

    Progress goes to stderr: a live display on a terminal, else one line per specimen, lab
    test and stage with the elapsed time.
    """
    result_path, summary_path = _check_run_output(out_dir, force)
    with input_errors():
        from rocklab.spec.models import load_run_spec

        spec = load_run_spec(spec_file)
        if threads is not None:
            spec = spec.model_copy(update={"run": spec.run.model_copy(
                update={"threads": int(threads)})})
        measured = _measured(spec, spec_file)
    check_output_dir(out_dir)

    from rocklab.engine.model import EngineInstability, ParameterError
    from rocklab.labtests.base import load_specimen
    from rocklab.results.store import RunWriter
    from rocklab.results.store import write_summary_json
    from rocklab.runner import comparison_table, default_workers, run_provenance, run_spec
    from rocklab.spec.models import spec_hash

    if force and summary_path.exists():
        summary_path.unlink()  # never an old summary beside a new (maybe failed) result
    names = {s.key(): name for name, s in spec.specimens.items()}
    # with run.packing_seeds the programme runs once per seed
    lines = LineProgress(n_tests=len(spec.tests) * len(spec.run.packing_seeds or [None]))
    try:
        writer = RunWriter(result_path, force=force, spec_resolved=spec.model_dump(mode="json"),
                           spec_hash=spec_hash(spec), seed=spec.run.seed,
                           provenance=run_provenance(spec))
    except FileExistsError as exc:
        bad_input(str(exc))
    stored: set[str] = set()
    n_workers = workers if workers is not None else default_workers(spec.run.threads)

    def loader(sspec):
        name = names.get(sspec.key(), sspec.key())
        if not quiet and name not in stored:
            lines.specimen(name)
        specimen = load_specimen(sspec)
        if name not in stored:
            writer.add_specimen(name, specimen.info, specimen.x, specimen.y, specimen.radius,
                                specimen.bond_pairs, getattr(specimen, "z", None))
            stored.add(name)
        return specimen

    def test_done(result):
        writer.add_test(result)
        if not quiet:
            lines.test_done(result)

    try:
        with writer:
            if quiet:
                outcome = run_spec(spec, on_test_done=test_done, specimen_loader=loader,
                                   workers=n_workers)
            elif not err.is_terminal:
                outcome = run_spec(spec, progress=lines, on_test_done=test_done,
                                   specimen_loader=loader, workers=n_workers)
            else:
                from rich.progress import BarColumn, Progress, SpinnerColumn, TimeElapsedColumn

                with Progress(SpinnerColumn(), "{task.description}", BarColumn(),
                              TimeElapsedColumn(), console=err, transient=True) as prog:
                    lines.stream = _ConsoleStream(prog.console)
                    task = prog.add_task("starting", total=None)
                    outcome = run_spec(spec, progress=_RichProgress(prog, task, lines),
                                       on_test_done=test_done, specimen_loader=loader,
                                       workers=n_workers)
            writer.set_summary({**outcome.properties,
                                **{f"{k}_sd": v for k, v in outcome.properties_sd.items()}})
            # what only the finished run knows goes into the file's provenance too
            writer.provenance.update(workers=outcome.provenance.get("workers"),
                                     wall_s=outcome.provenance.get("wall_s"))
    except (ParameterError, ValueError, RuntimeError) as exc:
        if isinstance(exc, EngineInstability):
            failed(f"{exc} (the result file is marked failed; nothing was written as a result)")
        failed(f"{type(exc).__name__}: {exc} (the result file is marked failed)")
    except KeyboardInterrupt:
        err.print("interrupted: the result file is marked incomplete")
        raise typer.Exit(130)
    comparison = comparison_table(measured, outcome.properties) if measured else None
    for row in comparison or ():
        row["simulated_sd"] = outcome.properties_sd.get(row["property"])
    write_summary_json(result_path, summary_path, comparison)
    from rocklab.cli.report import write_report_beside  # report.html beside the results
    write_report_beside(out_dir)
    _print_outcome(outcome, comparison)
    out.print(f"wall time {outcome.wall_s:.1f} s; results in {out_dir}/")


class _ConsoleStream:
    """A write/flush stream that prints above a live rich display."""

    def __init__(self, console):
        self.console = console

    def write(self, text: str) -> None:
        self.console.print(text.rstrip("\n"), highlight=False, markup=False)

    def flush(self) -> None:
        pass


def _print_outcome(outcome, comparison) -> None:
    from rich.table import Table

    from rocklab.labels import label
    from rocklab.runner import property_sources

    if comparison:
        table = Table(title=f"{outcome.spec.name}: measured vs simulated (cf. Dang et al. 2021 Table 7)")
        table.add_column("property")
        table.add_column("measured", justify="right")
        seeds = outcome.spec.run.packing_seeds
        table.add_column(f"simulated (mean ± sd, {len(seeds)} seeds)" if seeds else "simulated",
                         justify="right")
        table.add_column("error %", justify="right")
        for row in comparison:
            f = (lambda v: "—" if v is None else f"{v:.4g}")
            sim = f(row["simulated"])
            if row.get("simulated_sd") is not None and row["simulated"] is not None:
                sim = f"{row['simulated']:.4g} ± {row['simulated_sd']:.2g}"
            table.add_row(label(row["property"]), f(row["measured"]), sim,
                          "—" if row["error_percent"] is None else f"{row['error_percent']:.2f}")
        out.print(table)
    else:
        table = Table(title=f"{outcome.spec.name}: simulated properties")
        table.add_column("property")
        table.add_column("value", justify="right")
        for key in property_sources():
            if key in outcome.properties:
                table.add_row(label(key), f"{outcome.properties[key]:.4g}")
        out.print(table)
    for res in outcome.tests:
        line = failure_line(res.summary) if res.test == "ucs" else None
        if line:
            out.print(f"{res.test}: {line}")
    for res in outcome.tests:
        for w in res.warnings:
            warn(f"{res.test}: {w}")


def failure_line(summary: dict) -> str | None:
    """The UCS failure pattern in words (``failure_pattern``'s keys), or None without them."""
    from rocklab.labtests.base import LOCALIZED_INDEX

    post = summary.get("crack_localization_post_peak")
    if post is None:
        return None
    kind = "localized" if post >= LOCALIZED_INDEX else "diffuse"
    return (f"failure {kind} after the peak: localization index {post:.2f} (at least "
            f"{LOCALIZED_INDEX:g} counts as a band or split), band at "
            f"{summary.get('crack_band_angle_deg_post_peak', math.nan):.0f} deg from the "
            f"horizontal, {summary.get('n_cracks_post_peak', 0):.0f} cracks after the peak; all "
            f"cracks {summary.get('crack_localization', math.nan):.2f}; "
            f"{summary.get('n_cracks_tensile', 0):.0f} tensile, "
            f"{summary.get('n_cracks_shear', 0):.0f} shear")


# --------------------------------------------------------------------------------------------
# schema, plugins
def schema():
    """Print the JSON Schema of run specs (for YAML editors)."""
    from rocklab.spec.models import run_schema

    out.print_json(json.dumps(run_schema()))


def list_plugins():
    """List the installed lab tests, contact models and analyses with package and version."""
    from rich.table import Table

    from rocklab import plugins

    table = Table(title="rocklab plugins")
    for col in ("group", "name", "package", "version"):
        table.add_column(col)
    for kind, reg in plugins.REGISTRIES.items():
        for name, info in sorted(reg.all().items()):
            table.add_row(kind, name, info.dist, info.version)
    out.print(table)


# --------------------------------------------------------------------------------------------
# result files
def read_result(path: Path):
    """The run record of a result file; exit 2 when it is missing or not a rocklab result."""
    path = Path(path)
    if not path.exists():
        bad_input("no such file", file=path)
    if path.is_dir():
        bad_input("is a folder; give the result.h5 file of a run", file=path)
    import h5py

    from rocklab.results.store import read_run

    try:
        if not h5py.is_hdf5(path):
            bad_input("not an HDF5 file (empty, truncated or another format); "
                      "give the result.h5 of a run", file=path)
        return read_run(path)
    except typer.Exit:
        raise
    except (OSError, KeyError, ValueError, TypeError, AttributeError, IndexError) as exc:
        bad_input(f"not a readable rocklab result file ({type(exc).__name__}: "
                  f"{str(exc)[:200] or 'a required part is missing'})", file=path)


def _notice_incomplete(record, path: Path) -> None:
    if record.status != "complete":
        warn(f"{path} is marked {record.status!r}"
             + (f" ({record.error})" if record.error else "")
             + "; what follows shows only the part that was recorded")


def show(result: Path = typer.Argument(..., help="result.h5 of a run")):
    """Print the summary of a result file."""
    from rocklab.results.store import format_summary

    out.print(format_summary(read_result(result)), highlight=False, markup=False)


def export_vtk_cmd(result: Path = typer.Argument(..., help="result.h5 of a run (`rocklab run`)"),
                   out_dir: Optional[Path] = typer.Option(
                       None, "--out", help="folder for the .vtu/.pvd files (default: vtk/ "
                                           "beside RESULT)")):
    """Write particle and bond states as .vtu/.pvd for ParaView."""
    record = read_result(result)
    target = check_output_dir(out_dir or result.parent / "vtk")
    _notice_incomplete(record, result)
    from rocklab.results.vtk import export_vtk

    files = export_vtk(record, target)
    out.print(f"wrote {len(files)} files to {target}")


def plot(result: Path = typer.Argument(..., help="result.h5 of a run (`rocklab run`)"),
         out_dir: Optional[Path] = typer.Option(
             None, "--out", help="folder for the figures (default: figures/ beside RESULT)")):
    """Write the figures of a result (PNG and SVG)."""
    record = read_result(result)
    target = check_output_dir(out_dir or result.parent / "figures")
    _notice_incomplete(record, result)
    from rocklab.results.figures import plot_run

    files = plot_run(record, target, measured=_measured_of_summary(result.parent / "summary.json"))
    out.print(f"wrote {len(files)} figures to {target}")


def _measured_of_summary(path: Path) -> dict | None:
    """The measured values ``rocklab run`` wrote beside a result (summary.json's comparison),
    or None."""
    if not path.is_file():
        return None
    try:
        rows = json.loads(path.read_text()).get("comparison") or []
    except (OSError, ValueError, AttributeError):
        return None
    return {r["property"]: r["measured"] for r in rows
            if isinstance(r, dict) and r.get("measured") is not None} or None


# --------------------------------------------------------------------------------------------
# calibrate
def calibrate(
    dataset: Path = typer.Argument(..., help="measured data set (folder or dataset.yaml)"),
    out_dir: Optional[Path] = typer.Option(None, "--out", help="writes material.yaml, calibration.json"),
    model: str = typer.Option("parallel_bond", "--model",
                              help="contact model family: parallel_bond | flat_joint | auto "
                                   "(auto: each family's design on one budget, then the one "
                                   "predicted best goes on alone)"),
    seeds: int = typer.Option(3, "--seeds", min=1, max=32,
                              help="packing seeds averaged per evaluation (1 to 32)"),
    fidelity: str = typer.Option("fast", "--fidelity", help="search at: tiny | fast | standard | paper"),
    verify: str = typer.Option(
        "dataset", "--verify",
        help="verify the result at: dataset (the data set's own specimen sizes: its "
             "specimen_sizes, or its specimens' sizes) | paper (Dang et al. 2021 Table 3) | "
             "standard | fast | tiny | none"),
    # the iteration counts are checked once, by CalibrationOptions (1-1000 and 0-100)
    max_iterations: Optional[int] = typer.Option(
        None, "--max-iterations", help="search evaluations at most, 1 to 1000 (default: the "
                                       "surrogate's design plus 3 batches; newton: 8)"),
    verify_iterations: int = typer.Option(
        2, "--verify-iterations",
        help="corrections after the first verification at the --verify geometry, 0 to 100 "
             "(surrogate: the measured offset corrects the surrogate; newton: the exact "
             "scalings); it stops sooner once the tolerance holds"),
    bridge: str = typer.Option(
        "auto", "--bridge",
        help="a rung where the corrections iterate before the --verify geometry: auto (fast "
             "when the search is at tiny and the verification geometry is larger) | tiny | "
             "fast | standard | paper | none"),
    bridge_iterations: int = typer.Option(
        2, "--bridge-iterations",
        help="corrections at the --bridge rung, 0 to 100, on the first verification's seeds "
             "(none added: the bridge only steers); it moves on sooner once every target's "
             "mean is within the tolerance there"),
    tolerance: float = typer.Option(5.0, "--tolerance", help="target error [%], > 0"),
    search: str = typer.Option(
        "surrogate", "--search",
        help="surrogate (a space-filling design over the family's shape and genesis "
             "parameters, Gaussian-process surrogates, batches where the worst error is "
             "expected lowest, a multi-fidelity correction at the verification) | newton "
             "(trust-region Newton steps from one start)"),
    workers: Optional[int] = workers_option(
        "worker processes of the search (a local dask cluster): 1 runs in this process, "
        "N > 1 in N processes; default: one per core"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="dask scheduler address"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing calibration in --out"),
    resume: bool = typer.Option(
        False, "--resume",
        help="continue a calibration killed in --out: every lab test it finished (kept in "
             "DIR/labtests) is read, not run again; the same options give the same search"),
    start: Optional[Path] = typer.Option(
        None, "--start", help="run or material spec whose material starts the search (its "
                              "model must be the family searched; default: the family's start); "
                              "a run spec's specimen genesis options (installation gap, stress, "
                              "porosity) are kept at every fidelity"),
    max_seeds: int = typer.Option(
        8, "--max-seeds", min=1, max=32,
        help="packing seeds a verification may grow to while the standard error of a mean "
             "exceeds half the tolerance (1 to 32)"),
    run_seeds: int = typer.Option(
        3, "--run-seeds", min=1, max=32,
        help="packing seeds the written material.yaml runs (run.packing_seeds): the first N "
             "of those the result was verified on, whose numbers it reproduces (1 to 32; "
             "calibration.json keeps every seed)"),
):
    """Find micro-parameters whose simulated UCS, TS, E, nu, theta and C match DATASET."""
    import time

    from rocklab.analysis.calibration import FAMILIES, CalibrationOptions

    t_start = time.perf_counter()

    if model != "auto" and model not in FAMILIES:
        bad_input(f"must be auto or one of {', '.join(FAMILIES)}", field="--model", value=model)
    flags = {"verify_fidelity": "--verify", "tolerance_percent": "--tolerance",
             "bridge_fidelity": "--bridge", "bridge_iterations": "--bridge-iterations",
             "seeds": "--seeds", "max_seeds": "--max-seeds"}
    # the options' one check: the model the calibrator takes (exit 2 naming the option)
    options = validated_options(CalibrationOptions, dict(
        store=None if out_dir is None else str(out_dir.resolve() / "labtests"),
        seeds=tuple(range(1, seeds + 1)), fidelity=fidelity,
        verify_fidelity=None if verify in ("none", "dataset") else verify,
        max_iterations=max_iterations, verify_iterations=verify_iterations,
        bridge_fidelity=None if bridge == "none" else bridge,
        bridge_iterations=bridge_iterations,
        tolerance_percent=tolerance, search=search, max_seeds=max_seeds), flags)
    if out_dir is not None:
        if out_dir.exists() and not out_dir.is_dir():
            bad_input("names an existing file, not a folder", field="--out", value=str(out_dir))
        if (out_dir / "calibration.json").exists() and not (force or resume):
            bad_input(f"{out_dir / 'calibration.json'} exists; use --force to overwrite it")
    if resume and out_dir is None:
        bad_input("needs --out (the folder of the calibration to continue)", field="--resume")
    if force and not resume and out_dir is not None and (out_dir / "labtests").is_dir():
        import shutil

        shutil.rmtree(out_dir / "labtests")  # a new calibration: no lab test of an older one
    with input_errors():
        from rocklab.data.dataset import load_dataset

        ds = load_dataset(dataset)
    targets = {k: v for k, v in ds.properties.as_dict().items() if v is not None}
    if not targets:
        bad_input("the data set holds no summary properties to calibrate to", file=dataset)
    if verify == "dataset":
        sizes = ds.geometry_mm()
        if sizes is None:
            bad_input("the data set states no specimen sizes (specimen_sizes, or the sizes of "
                      "its specimens); add them, or name a geometry: --verify "
                      "tiny|fast|standard|paper|none", field="--verify", value=verify,
                      file=dataset)
        options = options.model_copy(update=dict(verify_fidelity="dataset", verify_sizes_mm=(
            sizes["rect_width_mm"], sizes["rect_length_mm"], sizes["disk_diameter_mm"])))
    models = list(FAMILIES) if model == "auto" else [model]
    start_params = None
    start_model = None
    if start is not None:
        with input_errors("--start"):
            from rocklab.spec.models import load_material_spec, material_model, spec_genesis

            start_model = material_model(start)
            start_params = load_material_spec(start, start_model)
        if start_model not in models:
            bad_input(f"material.model is {start_model!r}, but --model searches "
                      f"{', '.join(models)}", field="--start", value=str(start))
        with input_errors("--start"):
            genesis = spec_genesis(start)
    else:
        genesis = {}
    from rocklab.genesis.specimen import SpecimenSpec

    if (ds.density_kg_m3 is not None and "density_kg_m3" not in genesis
            and ds.density_kg_m3 != SpecimenSpec.model_fields["density_kg_m3"].default):
        # every lab test runs at the rock's density, so the spec written at the end is the one
        # verified; at the default density the field is left out, which keeps the spec data
        # (and so a store's lab-test keys) of runs made before this option existed
        genesis["density_kg_m3"] = float(ds.density_kg_m3)
    if genesis:
        err.print("specimen genesis options (from --start): " + ", ".join(
            f"{k} = {v}" for k, v in genesis.items()), highlight=False, markup=False)
    if out_dir is not None:
        check_output_dir(out_dir)

    from rocklab.analysis.calibration import Calibrator

    confining = sorted({float(s.confining_mpa) for s in ds.specimens
                        if s.test == "triaxial" and s.confining_mpa}) or [5.0, 10.0, 20.0]
    executor, closer, n_workers = _executor(workers, scheduler)
    results, not_chosen = {}, {}
    log = progress_line(t_start)
    try:
        cals = {name: Calibrator(targets, options.model_copy(update=dict(
            model=name, start=start_params if name == start_model else None,
            confining_mpa=tuple(confining), genesis=dict(genesis))),
            executor=executor, log=log, workers=n_workers) for name in models}
        if len(cals) > 1 and options.search == "surrogate":
            # one budget: the families' designs are compared, and only the best one goes on
            from rocklab.analysis.calibration import choose_family

            chosen, rows = choose_family(cals, log=log)
            results[chosen] = cals[chosen].finish()
            results[chosen].model_choice = rows
            not_chosen = {n: c.design_result() for n, c in cals.items() if n != chosen}
        else:
            for name, cal in cals.items():
                results[name] = cal.run()
    finally:
        closer()
    best = _report_calibration(results, fidelity, seeds, ds, dataset, out_dir,
                               wall_s=time.perf_counter() - t_start, workers=n_workers,
                               tolerance_percent=options.tolerance_percent,
                               not_chosen=not_chosen, written=_WrittenSpec(
                                   {n: c.programme() for n, c in cals.items()}, run_seeds))
    if not best.converged:
        raise typer.Exit(1)


def progress_line(t0: float):
    """The calibrator's log: each line to stderr whole (no wrapping at the console's width,
    also when stderr is a file), after the time since ``t0`` (``time.perf_counter()``) as
    ``[h:mm:ss]``; rich's console flushes every line, so a redirected log grows as the
    calibration goes."""
    import time

    def line(message: str) -> None:
        s = int(time.perf_counter() - t0)
        err.print(f"[{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}] {message}", highlight=False,
                  markup=False, soft_wrap=True)

    return line


class _WrittenSpec(NamedTuple):
    """What ``material.yaml`` is made of besides the result: each family's lab programme and
    how many of the verified packing seeds it runs."""
    programmes: dict
    run_seeds: int


def _report_calibration(results: dict, fidelity: str, seeds: int, ds, dataset: Path,
                        out_dir: Optional[Path], wall_s: float | None = None,
                        workers: int = 1, tolerance_percent: float | None = None,
                        not_chosen: dict | None = None, *, written: _WrittenSpec):
    """Print each family's Table 6 and Table 7, pick the best family, write the files;
    ``wall_s``: the whole command's wall time so far [s] (calibration.json's ``cost``);
    ``not_chosen``: the design-only results of the families ``--model auto`` left;
    ``written``: the programmes and seeds of ``material.yaml``."""
    not_chosen = not_chosen or {}
    from rich.table import Table

    from rocklab.analysis.calibration import (comparison_rows, cost_record, iteration_table,
                                              material_spec, verification_record)
    from rocklab.programme import Fidelity
    from rocklab.jsonio import jsonable
    from rocklab.labels import label
    from rocklab.spec.loader import dump_yaml

    def rank(res):
        # the deciding targets first (those not shown unreachable), then every target
        err_all = res.errors_percent()
        deciding = [v for k, v in err_all.items() if k not in res.unreachable]
        return (max(deciding) if deciding else math.inf,
                max(err_all.values()) if err_all else math.inf)

    for name, result in results.items():
        table = Table(title=f"{name}: calibration iterations (cf. Dang et al. 2021 Table 6)")
        it = iteration_table(result)
        for col in it.columns:
            table.add_column(col if col in ("step", "stage", "fidelity") else label(col),
                             justify="right")
        for _, row in it.iterrows():
            table.add_row(*[f"{v:.4g}" if isinstance(v, float) else str(v) for v in row.values])
        out.print(table)
        ev = result.verified or result.final
        comp = Table(title=f"{name}: measured vs calibrated ({ev.fidelity} geometry, "
                           f"{len(ev.seeds) or seeds} seeds, mean +- sd; cf. Table 7)")
        for col in ("property", "measured", "simulated", "seed sd", "error %"):
            comp.add_column(col, justify="right")
        for r in comparison_rows(result):
            comp.add_row(label(r["property"]) + ("" if r["decides"] else " (unreachable)"),
                         f"{r['measured']:.4g}", f"{r['simulated']:.4g}",
                         f"{r['seed_std']:.3g}", f"{r['error_percent']:.2f}")
        out.print(comp)
        if ev.failure:
            f = ev.failure
            out.print(f"{name}: UCS failure {'localized' if f.get('localized') else 'diffuse'} "
                      f"after the peak (localization index "
                      f"{f.get('crack_localization_post_peak', math.nan):.2f}, band "
                      f"{f.get('crack_band_angle_deg_post_peak', math.nan):.0f} deg; all cracks "
                      f"{f.get('crack_localization', math.nan):.2f}; cracks "
                      f"{f.get('n_cracks_tensile', 0):.0f} tensile, "
                      f"{f.get('n_cracks_shear', 0):.0f} shear)")
        if result.on_bounds:
            out.print(f"{name}: parameters on a physical bound: " + ", ".join(
                f"{k} = {v[0]:g} (bounds {v[1]:g}-{v[2]:g})" for k, v in result.on_bounds.items()))
        out.print(f"{name}: simulated tests used: {result.n_simulated_tests}; converged: "
                  f"{result.converged}")
    best_name = min(results, key=lambda n: rank(results[n]))
    best = results[best_name]
    if len(results) > 1:
        out.print(f"best family: {best_name} (worst error "
                  f"{rank(best)[0]:.1f} % over the deciding targets)")
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        ev = best.verified or best.final
        import os

        folder = dataset if dataset.is_dir() else dataset.parent
        spec = material_spec(
            written.programmes[best_name], best_name, ev.params,
            (tuple(ev.seeds) or (1,))[:written.run_seeds],
            Fidelity(ev.fidelity, **ev.geometry_mm), dict(ev.genesis),
            name=f"{ds.name}-calibrated",
            description=f"calibrated by rocklab calibrate --model {best_name} ({fidelity} "
                        f"fidelity, verified at {ev.fidelity}) to the data set {ds.name}",
            dataset_ref=os.path.relpath(folder.resolve(), out_dir.resolve()))
        (out_dir / "material.yaml").write_text(dump_yaml(spec))
        families = {}
        for name, res in results.items():
            ev = res.verified or res.final
            families[name] = {
                "converged": res.converged, "n_simulated_tests": res.n_simulated_tests,
                "final_params": ev.params, "final_properties": ev.mean,
                "seed_spread": ev.spread, "failure": ev.failure,
                "comparison": comparison_rows(res), "reachability": res.reachability,
                "unreachable": list(res.unreachable), "on_bounds": res.on_bounds,
                "verified_at": None if res.verified is None else res.verified.fidelity,
                "tradeoff": res.tradeoff, "sensitivities": res.sensitivities,
                "cost": cost_record(res),
                "evaluations": [e.record(res.targets) for e in res.history],
                "iterations": iteration_table(res).to_dict(orient="records")}
        for name, res in not_chosen.items():
            # --model auto: a family that stopped after its design (model_choice says why)
            families[name] = {
                "chosen": False, "stopped_after": "design", "converged": False,
                "n_simulated_tests": res.n_simulated_tests, "reachability": res.reachability,
                "unreachable": list(res.unreachable), "cost": cost_record(res),
                "evaluations": [e.record(res.targets) for e in res.history]}
        ev = best.verified or best.final
        doc = {"dataset": str(dataset), "targets": best.targets, "fidelity": fidelity,
               "seeds": list(best.seeds), "model": best_name, "converged": best.converged,
               "tolerance_percent": tolerance_percent,
               "genesis": best.genesis,
               "n_simulated_tests": sum(r.n_simulated_tests for r in results.values())
               + sum(r.n_simulated_tests for r in not_chosen.values()),
               "model_choice": best.model_choice,
               "final_params": ev.params, "final_properties": ev.mean,
               "seed_spread": ev.spread, "comparison": comparison_rows(best),
               "verification": verification_record(best), "tradeoff": best.tradeoff,
               "reachability": best.reachability, "sensitivities": best.sensitivities,
               "cost": _total_cost(families, wall_s, workers), "families": families}
        (out_dir / "calibration.json").write_text(json.dumps(jsonable(doc), indent=2))
        from rocklab.cli.report import write_report_beside  # report.html beside the results
        write_report_beside(out_dir)
        out.print(f"wrote {out_dir / 'material.yaml'} and {out_dir / 'calibration.json'}")
    return best


def _total_cost(families: dict, wall_s: float | None, workers: int) -> dict:
    """calibration.json's ``cost``: the families' lab tests and CPU time summed (each family's
    own under ``families.<name>.cost``), the command's wall time [s] and its workers."""
    costs = {n: f["cost"] for n, f in families.items()}
    cpu = sum(c["cpu_s"] for c in costs.values())
    total = {"n_lab_tests": sum(c["n_lab_tests"] for c in costs.values()), "cpu_s": cpu,
             "cpu_hours": cpu / 3600.0,
             "programme_wall_s": sum(c["programme_wall_s"] for c in costs.values()),
             "process_cpu_s": sum(c.get("process_cpu_s", 0.0) for c in costs.values()),
             "wall_s": float(wall_s) if wall_s is not None
             else sum(c["wall_s"] for c in costs.values()),
             "workers": int(workers), "rows": [], "by_stage": {}, "by_fidelity": {},
             "by_family": {n: {k: c[k] for k in ("n_lab_tests", "cpu_s", "wall_s")}
                           for n, c in costs.items()}}
    for name, c in costs.items():
        total["rows"] += [dict(r, family=name) for r in c["rows"]]
        for key in ("by_stage", "by_fidelity"):
            for k, v in c[key].items():
                total[key][k] = total[key].get(k, 0) + v
    return total


def _executor(workers: Optional[int], scheduler: Optional[str]):
    """A dask executor: the given scheduler, or a LocalCluster of ``workers`` single-threaded
    workers (default one per core); none (this process) for one worker. Returns the executor,
    its closer and how many lab tests it runs at once."""
    import os

    from rocklab.runner import default_workers

    n = workers if workers is not None else default_workers()
    if n == 1 and scheduler is None:
        return None, (lambda: None), 1
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        return client.get_executor(), client.close, max(1, sum(client.nthreads().values()))
    os.environ["NUMBA_NUM_THREADS"] = "1"  # numba threads x workers must not exceed the cores
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()

    return client.get_executor(), close, n
