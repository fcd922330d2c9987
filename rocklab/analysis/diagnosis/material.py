"""The base material: read from a run spec, and re-scaled by the exact scalings."""
from __future__ import annotations

from pathlib import Path

from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.simulation import SimulatedSet

__all__ = ["spec_material", "rescale"]


def spec_material(path: str | Path) -> tuple[dict[str, float], str, dict]:
    """The parameters, the contact model (``material.model``) and the specimen genesis options
    (:func:`rocklab.spec.models.spec_genesis`: those of its specimens that differ from the
    defaults; {} for a material spec) of a run spec."""
    from rocklab.spec.models import load_material_spec, material_model, spec_genesis

    # the material as its contact model's Params fields, through the spec loader (an error
    # names the file, line and field)
    return (load_material_spec(Path(path)), material_model(Path(path)),
            spec_genesis(Path(path)))


def rescale(params: dict, meas: MeasuredView, sim: SimulatedSet,
            model: str = "parallel_bond") -> dict:
    """Exact scalings of ``model``'s calibration family
    (:func:`rocklab.analysis.calibration.family`): its moduli by the E ratio, its strengths by
    the UCS (or TS) ratio."""
    from rocklab.analysis.calibration import family

    fam = family(model)
    p = dict(params)
    e = sim.young_values()
    if meas.young_gpa and e.size:
        _scale(p, fam.moduli, meas.young_gpa / float(e.mean()))
    u, t = sim.ucs_values(), sim.ts_values()
    if meas.ucs_for_scaling() is not None and u.size:
        _scale(p, fam.strengths, float(meas.ucs_for_scaling()) / float(u.mean()))
    elif meas.ts.size and t.size:
        _scale(p, fam.strengths, float(meas.ts.mean()) / float(t.mean()))
    return p


def _scale(p: dict, names, factor: float) -> None:
    for k in names:
        if k in p:
            p[k] *= factor


