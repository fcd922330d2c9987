"""``rocklab diagnose``: name the bonded-particle-model deficiency behind a misfit.

Registered by :mod:`rocklab.cli`. Exit codes as for every command: 0 ok (findings or not),
1 the run failed, 2 bad input.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from rocklab.cli.common import bad_input as _bad_input
from rocklab.cli.common import err, input_errors, out, validated_options
from rocklab.cli.common import failed as _failed


def diagnose(
    dataset: Path = typer.Argument(..., help="measured data set (folder or dataset.yaml)"),
    material: Optional[Path] = typer.Option(
        None, "--material", help="run-spec YAML whose material: (any contact model) is the base "
        "model, simulated on specimens of its specimens' genesis options (else calibrate)"),
    extend: bool = typer.Option(False, "--extend",
                                help="switch on the extension of each finding, fit it, report the gain"),
    fidelity: str = typer.Option("fast", "--fidelity", help="tiny | fast | standard | paper"),
    out_dir: Optional[Path] = typer.Option(None, "--out", help="writes findings.json, report.md, figures"),
    seeds: Optional[int] = typer.Option(None, "--seeds", min=2, max=32,
                                        help="packing seeds (simulated replicates, 2 to 32)"),
    rescale: bool = typer.Option(True, "--rescale/--no-rescale",
                                 help="apply the exact E/strength scalings to a given material first"),
    alpha: float = typer.Option(0.01, "--alpha",
                                help="family-wise significance level (Holm across the effects checked)"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output"),
):
    """Compare DATASET with the simulated base model; report which known deficiency shows."""
    from rocklab.analysis.diagnosis.pipeline import DiagnosisOptions

    # the options' one check: the model the diagnosis takes (exit 2 naming the option)
    options = dict(fidelity=fidelity, seeds=seeds, extend=extend, rescale=rescale, alpha=alpha)
    validated_options(DiagnosisOptions, options, {})
    if out_dir is not None:
        if out_dir.exists() and not out_dir.is_dir():
            _bad_input("names an existing file, not a folder", field="--out", value=str(out_dir))
        if (out_dir / "findings.json").exists() and not force:
            _bad_input(f"{out_dir / 'findings.json'} exists; use --force to overwrite it")
    with input_errors():
        from rocklab.data.dataset import load_dataset

        ds = load_dataset(dataset)
    mat, model, genesis = None, None, None
    if material is not None:
        with input_errors("--material"):
            from rocklab.analysis.diagnosis.material import spec_material

            mat, model, genesis = spec_material(material)
        if genesis:
            err.print("specimen genesis options (from --material): " + ", ".join(
                f"{k} = {v:g}" for k, v in genesis.items()), highlight=False, markup=False)
    from rich.table import Table

    from rocklab.analysis.diagnosis.pipeline import diagnose as run_diagnosis
    from rocklab.analysis.diagnosis.report import write_diagnosis
    from rocklab.engine.model import EngineInstability, ParameterError

    try:
        diag = run_diagnosis(ds, mat, DiagnosisOptions(**options, model=model, genesis=genesis),
                             log=lambda m: err.print(m, highlight=False))
    except ValueError as exc:
        _bad_input(str(exc))
    except (EngineInstability, ParameterError, RuntimeError) as exc:
        _failed(str(exc))
    if material is not None:
        diag.material_source = f"material of {material}"
    table = Table(title=f"diagnosis of {ds.name} ({fidelity} fidelity, seeds {diag.seeds})")
    for col in ("effect", "result", "evidence / reason"):
        table.add_column(col)
    label = {True: "[bold red]FOUND[/]", False: "not found", None: "[yellow]not testable[/]"}
    for r in diag.results:
        table.add_row(r.effect, label[r.detected], r.reason)
    out.print(table)
    for e in diag.extensions:
        out.print(f"extension for {e['effect']}: {e['parameters']}; {e['verdict']}")
    if out_dir is not None:
        files = write_diagnosis(diag, out_dir)
        from rocklab.cli.report import write_report_beside  # report.html beside the results
        files += [p for p in [write_report_beside(out_dir)] if p is not None]
        out.print(f"wrote {', '.join(str(f) for f in files)}")
