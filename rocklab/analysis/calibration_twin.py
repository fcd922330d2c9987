"""A closed-form twin rock for testing the calibrator without the engine (issue 28): a
simulator whose lab-programme responses are smooth, monotone closed forms of the parallel-bond
shape parameters and the installation gap, with the exact scalings (E ~ E_c, strengths ~
sigma_c), a packing-seed scatter and a size effect between the search and the verification
geometry. ``tests/analysis/test_surrogate.py`` patches it in for the engine
(``rocklab.analysis.calibration._evaluate_seed``); ``validation/calibration/
corrections_synthetic.py`` runs the corrections on it. The real-engine twins are
``validation/calibration/twins``."""
from __future__ import annotations

import math

import numpy as np

HIDDEN = {"kratio": 2.6, "strength_ratio": 1.4, "pb_friction_angle_deg": 38.0, "gap": 0.32}


def twin_properties(params: dict, gap: float, width_mm: float, seed: int) -> dict:
    """The twin rock's lab programme: smooth, monotone closed forms with the exact scalings
    (E ~ E_c, strengths ~ sigma_c), a +-2 % packing-seed scatter and a size effect (larger
    specimens: nu +0.015, UCS/TS x1.06)."""
    k, s, phi = params["kratio"], params["strength_ratio"], params["pb_friction_angle_deg"]
    big = width_mm > 10.0
    noise = 1.0 + 0.02 * math.sin(17.0 * seed + 3.0 * gap)
    nu = (0.08 + 0.09 * math.log(k) + 0.12 * gap + (0.015 if big else 0.0)) * noise
    ucs = params["pb_tensile_mpa"] * 1.8 * (1.0 + 0.4 * gap) * noise
    ratio = 6.0 * s ** 0.7 * (1.0 + 0.8 * gap) * (1.06 if big else 1.0)
    theta = 18.0 + 0.5 * phi + 12.0 * gap
    sq = math.sqrt((1 + math.sin(math.radians(theta))) / (1 - math.sin(math.radians(theta))))
    intercept = 0.8 + 0.3 * gap  # the envelope's intercept ratio R
    return {"ucs_mpa": ucs, "tensile_strength_mpa": ucs / ratio,
            "young_gpa": params["emod_gpa"] * 0.85 / (1.0 + 0.1 * math.log(k)) * noise,
            "poisson": nu, "friction_angle_deg": theta,
            "cohesion_mpa": intercept * ucs / (2.0 * sq)}


def hidden_material() -> dict:
    """The twin's micro-parameters: the parallel-bond family's start with HIDDEN's shape, an
    E_c of 31 GPa and a sigma_c of 72 MPa."""
    from rocklab.analysis.calibration import regression_start

    return dict(regression_start({}), kratio=HIDDEN["kratio"], pb_kratio=HIDDEN["kratio"],
                strength_ratio=HIDDEN["strength_ratio"],
                pb_friction_angle_deg=HIDDEN["pb_friction_angle_deg"], emod_gpa=31.0,
                pb_tensile_mpa=72.0)


def fake_seed(spec_data: dict, store=None) -> dict:
    """The twin's lab programme for one seed's programme spec (what the calibrator's
    ``_evaluate_seed`` returns: the properties)."""
    rect = spec_data["specimens"]["rect"]
    material = dict(spec_data["material"])
    return twin_properties(material, rect.get("installation_gap_ratio", 1e-3), rect["width_mm"],
                           spec_data["run"]["seed"])


def gap_graded_twin(nu_per_gap: float, ratio_per_gap: float, strength_per_gap: float = 0.0):
    """The twin whose size effect depends on where in the searched box a point lies: at the
    16 mm geometry nu gains ``nu_per_gap`` x the installation gap, UCS/TS x(1 + ``ratio_per_gap``
    gap) and UCS, TS and C x(1 + ``strength_per_gap`` gap), so an offset measured at one point is
    wrong at a far one (what the real flat-joint twin fj_gap04 showed: free corrections went
    from a verified 15.1 % worst error to 15.6 and 18.8 %). Returns the seed function."""
    def seed(spec_data: dict, store=None) -> dict:
        rect = spec_data["specimens"]["rect"]
        props = fake_seed(dict(spec_data, specimens=dict(spec_data["specimens"],
                                                          rect=dict(rect, width_mm=8.0))))
        if rect["width_mm"] <= 10.0:
            return props
        gap = rect.get("installation_gap_ratio", 1e-3)
        f = 1.0 + strength_per_gap * gap
        return dict(props, poisson=props["poisson"] + nu_per_gap * gap,
                    ucs_mpa=props["ucs_mpa"] * f, cohesion_mpa=props["cohesion_mpa"] * f,
                    tensile_strength_mpa=props["tensile_strength_mpa"] * f
                    / (1.0 + ratio_per_gap * gap))
    return seed


def graded_targets(seed) -> dict:
    """The hidden material's means over packing seeds 101-103 at the 16 mm geometry."""
    spec = {"specimens": {"rect": {"width_mm": 16.0, "installation_gap_ratio": HIDDEN["gap"]}},
            "material": hidden_material()}
    runs = [seed(dict(spec, run={"seed": s})) for s in (101, 102, 103)]
    return {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
