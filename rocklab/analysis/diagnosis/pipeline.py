"""The diagnosis pipeline: data set -> base material -> simulation -> checks -> extensions.

Pipeline (notes §3.1): load the data set → take or calibrate the base material → simulate the
tests the data set holds (same confinements, replicates over packing seeds) → run the check of
every effect of :mod:`.catalogue` on measured vs simulated (:func:`run_effects`) → optionally
(``extend=True``) switch on the extension of each finding, fit its parameter by a 1-D search
(base parameters re-scaled by the exact scalings) and report the gain on the data used to fit
and on held-out data, with the added parameters counted (AIC/BIC).

:func:`diagnose` returns a :class:`Diagnosis`; :func:`.report.write_diagnosis` writes its
``findings.json``, ``report.md`` and figures.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator

from rocklab.analysis.calibration import FIDELITY, CalibrationOptions, Calibrator
from rocklab.analysis.diagnosis.catalogue import CATALOGUE, get_effect
from rocklab.analysis.diagnosis.checks import CheckContext, holm
from rocklab.analysis.diagnosis.effects import EffectResult
from rocklab.analysis.diagnosis.extension_fits import ExtensionRun
from rocklab.analysis.diagnosis.material import rescale as rescale_material
from rocklab.analysis.diagnosis.material import spec_material
from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.simulation import SimulatedSet, sim_summary, simulate, tests_simulated
from rocklab.data.dataset import LabDataset, load_dataset
from rocklab.jsonio import jsonable

__all__ = ["DEFAULT_SEEDS", "Diagnosis", "dataset_label", "diagnose", "run_effects",
           "fit_extensions"]

DEFAULT_SEEDS = {"tiny": 6, "fast": 5, "standard": 4, "paper": 3}
"""Packing seeds per fidelity when none are given."""


def dataset_label(ds: LabDataset) -> str:
    """The data set's folder relative to the working directory (the repository root when run
    from there), or its name when it lies elsewhere: reports name no machine path."""
    path = getattr(ds, "manifest_path", None)
    if path is None:
        return ds.name
    folder = Path(path).resolve()
    folder = folder.parent if folder.is_file() else folder
    try:
        return folder.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return ds.name


def run_effects(meas: MeasuredView, sim: SimulatedSet, alpha: float = 0.01,
                design_ranges: dict | None = None) -> list[EffectResult]:
    """The check of every effect in :data:`~.catalogue.CATALOGUE` for one measured/simulated
    pair; detection on the Holm-adjusted p-values across the effects checked, so ``alpha`` is
    the family-wise level of the diagnosis of the data set (:func:`~.checks.holm`). The reach
    of the model family is that of ``sim``'s contact model and genesis
    (:func:`~.checks.family_reach`) unless ``design_ranges`` are given."""
    ctx = CheckContext(alpha=alpha, design_ranges=design_ranges, model=sim.model,
                       genesis=sim.genesis)
    out = [eff.check(meas, sim, ctx) for eff in CATALOGUE.values()]
    holm(out, alpha)
    return out


def fit_extensions(findings: Sequence[EffectResult], run: ExtensionRun,
                   simulated: dict[str, dict[str, SimulatedSet]] | None = None) -> list[dict]:
    """Fit the extension of each finding once (findings sharing an extension fit it together);
    an extension without a fit yet (``fit=None``) is reported as named, not fitted. The
    simulations before/after of each fit go to ``simulated`` (keyed by the finding), not into
    the records, which stay JSON."""
    found = [r.effect for r in findings]
    resolved = {r.effect: get_effect(r.effect).resolve(r)[1] for r in findings}
    done: dict[str, dict] = {}
    for name in found:
        ext = resolved[name]
        if ext is None or ext.key in done:
            continue
        if ext.fit is None:
            why = ("no extension in rocklab addresses this: a declared discrepancy, no gain to "
                   "measure" if ext.contact_model == "none"
                   else f"not fitted: {ext.contact_model} is not available yet")
            done[ext.key] = {"effect": name, "parameters": {}, "contact_model": ext.contact_model,
                             "findings": [name], "verdict": why}
            continue
        run.log(f"extension: {ext.contact_model} ...")
        rec = ext.fit(run, found)
        sims = rec.pop("_simulated", None)
        rec.setdefault("contact_model", ext.contact_model)
        rec["findings"] = [n for n in found if resolved[n] is not None and resolved[n].key == ext.key]
        if simulated is not None and sims:
            for n in rec["findings"]:
                simulated[n] = sims
        done[ext.key] = rec
    return list(done.values())


@dataclass
class Diagnosis:
    """Everything :func:`diagnose` found, with what it simulated."""

    dataset: str
    fidelity: str
    seeds: list[int]
    material: dict[str, float]
    material_source: str
    results: list[EffectResult]
    simulated: SimulatedSet
    measured: MeasuredView
    extensions: list[dict] = field(default_factory=list)
    extended: dict[str, dict[str, SimulatedSet]] = field(default_factory=dict)
    """Per finding, the simulations before and after its extension (for the figures)."""
    calibration: dict | None = None
    wall_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    n_simulated_tests: int = 0

    @property
    def findings(self) -> list[EffectResult]:
        return [r for r in self.results if r.detected]

    def to_json(self) -> dict:
        findings = []
        for r in self.findings:
            cause, extension = get_effect(r.effect).resolve(r)
            ext = extension.as_dict() if extension else {}
            findings.append({"effect": r.effect, "evidence": r.as_dict()["evidence"],
                             "where": r.where, "reason": r.reason, "cause": cause,
                             "extension": ext.get("text"),
                             "extension_contact_model": ext.get("contact_model"),
                             "extension_parameters": ext.get("parameters")})
        doc = {"findings": findings,
               "checked": [r.effect for r in self.results if r.detected is False],
               "not_testable": [{"effect": r.effect, "reason": r.reason}
                                for r in self.results if r.detected is None],
               "fidelity": self.fidelity,
               "dataset": self.dataset, "seeds": self.seeds, "material": self.material,
               "material_source": self.material_source, "model": self.simulated.model,
               "genesis": self.simulated.genesis,
               "checks": {r.effect: {"detected": r.detected, "reason": r.reason,
                                     "evidence": r.as_dict()["evidence"]} for r in self.results},
               "simulated_summary": sim_summary(self.simulated),
               "extensions": self.extensions, "notes": self.notes,
               "wall_s": self.wall_s, "n_simulated_tests": self.n_simulated_tests}
        if self.calibration is not None:
            doc["calibration"] = self.calibration
        return jsonable(doc)


class DiagnosisOptions(BaseModel):
    """How a diagnosis simulates and tests: validated once, where a user gives them (the
    ``diagnose`` command's options, or a caller's), then trusted by :func:`diagnose`.

    Field names are the command's options (``--fidelity`` is ``fidelity``), so an error names
    the option at fault.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    fidelity: str = Field("fast", description="specimen size of the simulations: tiny, fast, "
                                              "standard or paper")
    seeds: Optional[Union[int, tuple[int, ...]]] = Field(
        None, description="packing seeds (replicates of the simulation); an int is a count. "
                          "Default DEFAULT_SEEDS for the fidelity (at least as many as the "
                          "largest replicate group)")
    extend: bool = Field(False, description="for each finding switch its extension on, fit its "
                                            "parameter and report the gain")
    rescale: bool = Field(True, description="with a given material, first apply the exact "
                                            "scalings (moduli to E, bond strengths to the UCS) "
                                            "from one simulation round, so calibration level "
                                            "does not pose as an effect")
    alpha: float = Field(0.01, description="family-wise significance level of the diagnosis "
                                           "(Holm across the effects checked) [-], in (0, 0.5)")
    calibration_iterations: int = Field(6, ge=1, description="Newton iterations of the "
                                                             "calibration without a material")
    design_ranges: Optional[dict] = Field(None, description="the reach of the simulated "
                                                            "designs per effect (default: the "
                                                            "measured reach tables)")
    model: Optional[str] = Field(None, description="contact model of a material dict (default "
                                                   "parallel_bond); a run spec names its own")
    genesis: Optional[dict] = Field(
        None, description="specimen genesis options (rocklab.genesis.specimen.GENESIS_FIELDS) "
                          "of every simulated seed; a run spec gives its specimens'. With "
                          "options other than the defaults the measured reach tables (default "
                          "genesis) are not used: only the simulation decides")

    @field_validator("fidelity")
    @classmethod
    def _fidelity(cls, v: str) -> str:
        if v not in FIDELITY:
            raise ValueError(f"must be one of {', '.join(FIDELITY)}")
        return v

    @field_validator("alpha")
    @classmethod
    def _alpha(cls, v: float) -> float:
        if not 0 < v < 0.5:
            raise ValueError("must be in (0, 0.5)")
        return v


def diagnose(dataset, material: dict | str | Path | None = None,
             options: DiagnosisOptions = DiagnosisOptions(), *, executor=None,
             log: Callable[[str], None] = lambda m: None) -> Diagnosis:
    """Diagnose a measured data set against the base bonded-particle model.

    Parameters
    ----------
    dataset : str, Path or LabDataset
        The measured data set.
    material : dict, str or Path, optional
        Parameters of the contact model ``options.model``, or a run-spec YAML whose
        ``material:`` (its ``model``) and specimen genesis options are used. Without it the base
        model (a parallel bond) is calibrated first
        (:class:`~rocklab.analysis.calibration.Calibrator`).
    options : DiagnosisOptions
        Fidelity, seeds, extensions, rescaling, significance level, calibration iterations,
        design ranges, and the model and genesis of a ``material`` dict.
    executor : concurrent.futures.Executor, optional
        Where the simulated seeds run (``None``: here, one after the other).
    log : callable
        Progress messages.
    """
    o = options
    fidelity, seeds, rescale, model, genesis = o.fidelity, o.seeds, o.rescale, o.model, o.genesis
    t0 = time.perf_counter()
    n0 = tests_simulated()
    ds = dataset if isinstance(dataset, LabDataset) else load_dataset(dataset)
    meas = MeasuredView.from_dataset(ds)
    tests, conf = meas.tests_and_confinements()
    notes: list[str] = []
    if meas.ucs_estimate_mpa is not None:
        notes.append(f"no UCS test: the unconfined strength is taken as "
                     f"{meas.ucs_estimate_mpa:.4g} MPa from the {meas.ucs_estimate_source}")
    if seeds is None or isinstance(seeds, int):
        n = seeds or max(DEFAULT_SEEDS[fidelity], max((len(v) for v in meas.groups.values()), default=0))
        seeds = list(range(1, n + 1))
    seeds = [int(s) for s in seeds]
    calibration = None
    if material is None:
        targets = meas.targets()
        if not targets:
            raise ValueError("the data set holds nothing to calibrate to (no summary values, no "
                             "specimens); pass a material")
        log(f"calibrating to {sorted(targets)} at {fidelity} fidelity ...")
        cal = Calibrator(targets, CalibrationOptions(
            seeds=tuple(seeds[:3]), fidelity=fidelity, confining_mpa=conf or (5.0, 10.0, 20.0),
            max_iterations=o.calibration_iterations, search="newton"), executor=executor,
            log=log)
        res = cal.run()
        params = dict(res.final.params)
        source = f"calibrated ({fidelity}, {len(res.history)} iterations, converged={res.converged})"
        calibration = {"converged": res.converged, "iterations": len(res.history),
                       "errors_percent": res.errors_percent(),
                       "n_simulated_tests": res.n_simulated_tests, "reachability": res.reachability}
        rescale = False
    elif isinstance(material, dict):
        params = dict(material)
        source = "given"
    else:
        params, spec_model, spec_genesis = spec_material(material)
        model = model or spec_model
        genesis = spec_genesis if genesis is None else genesis
        source = f"material of {material}"
    model, genesis = model or "parallel_bond", dict(genesis or {})
    if genesis:
        notes.append("specimen genesis options of every simulated seed: " + ", ".join(
            f"{k} = {v:g}" for k, v in genesis.items()) + " (not the default genesis, so no "
            "measured reach table applies: only the material's own simulation decides)")
    run_set = dict(seeds=seeds, fidelity=fidelity, tests=tests, confining=conf,
                   executor=executor, model=model, genesis=genesis)
    log(f"simulating {', '.join(tests)} ({model}) over seeds {seeds} at {fidelity} fidelity ...")
    sim = simulate(params, **run_set)
    if rescale:
        new = rescale_material(params, meas, sim, model)
        if new != params:
            notes.append("base material re-scaled by the exact scalings before the comparison: "
                         + ", ".join(f"{k} {params[k]:.4g} -> {new[k]:.4g}" for k in new
                                     if new[k] != params[k]))
            params = new
            sim = simulate(params, **run_set)
    results = run_effects(meas, sim, o.alpha, o.design_ranges)
    diag = Diagnosis(dataset_label(ds), fidelity, seeds, params,
                     source, results, sim, meas, calibration=calibration, notes=notes)
    if o.extend:
        run = ExtensionRun(meas, params, seeds, fidelity, tests, conf, executor, log, genesis,
                           sim, model)
        diag.extensions.extend(fit_extensions(diag.findings, run, diag.extended))
    diag.wall_s = time.perf_counter() - t0
    diag.n_simulated_tests = (tests_simulated() - n0
                              + (calibration["n_simulated_tests"] if calibration else 0))
    return diag


