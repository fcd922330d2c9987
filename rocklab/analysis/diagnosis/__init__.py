"""Diagnosis: which known bonded-particle-model deficiency explains the misfit to a data set.

The package, in the order the data flow through it:

* :mod:`.measured` — :class:`MeasuredView`, what the checks need from a data set;
* :mod:`.simulation` — :func:`simulate_seed` (the lab programme of one packing seed) and
  :class:`SimulatedSet`;
* :mod:`.material` — the base material from a run spec, the exact re-scalings;
* :mod:`.effects` — the statistics of each effect and :class:`EffectResult`;
* :mod:`.checks` — one check per effect, and the Holm adjustment across them;
* :mod:`.gain` — the cross-validated gain of an extension;
* :mod:`.extension_fits` — :class:`ExtensionRun` and the extension fits;
* :mod:`.catalogue` — one :class:`Effect` per deficiency: check, cause, extension;
* :mod:`.pipeline` — :func:`diagnose` and :class:`Diagnosis`;
* :mod:`.report` — ``findings.json``, ``report.md`` and the figures of a :class:`Diagnosis`.

Each module imports only those above it.
"""
from __future__ import annotations

from rocklab.analysis.diagnosis.catalogue import (CATALOGUE, FLAT_JOINT, Effect, Extension,
                                                  get_effect, register_effect)
from rocklab.analysis.diagnosis.checks import CheckContext
from rocklab.analysis.diagnosis.extension_fits import CLOSURE_CRACK_FRACTION, ExtensionRun
from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.pipeline import (DEFAULT_SEEDS, Diagnosis, DiagnosisOptions,
                                                 diagnose, run_effects)
from rocklab.analysis.diagnosis.report import report_markdown, write_diagnosis, write_figures
from rocklab.analysis.diagnosis.simulation import SimulatedSet, simulate_seed

__all__ = ["simulate_seed", "SimulatedSet", "MeasuredView", "Diagnosis", "DiagnosisOptions",
           "diagnose",
           "run_effects", "DEFAULT_SEEDS", "CATALOGUE", "Effect",
           "Extension", "ExtensionRun", "FLAT_JOINT", "get_effect",
           "register_effect", "CheckContext", "CLOSURE_CRACK_FRACTION", "report_markdown",
           "write_diagnosis", "write_figures"]
