"""One-seed probes at fast fidelity (16 x 32 mm, 20 mm disk) behind the Barun calibrations of
2026-12-17 (issue 11); each writes JSON lines to stdout.

    python -m validation.calibration.probes.probes gap 0.001 0.3 0.5
        # step-6 PB, installation gap g_i / R
    python -m validation.calibration.probes.probes nu 0.5 85 0.8
        # UCS only: nu along the curve, gauges and measurement circle, cracks
    python -m validation.calibration.probes.probes pb 0.5 40,2.0 60,1.5
        # step-6 PB at g_i with phi_bar,K_sigma
    python -m validation.calibration.probes.probes fj 0.5 kratio=1.8 fj_cohesion_mpa=392
        # flat joint at g_i, one change each

The committed outputs: ``gap_fast.jsonl`` (commit 71b5356, side-gauge nu), ``scan_fast.jsonl``
and ``nu_circle_fast.jsonl`` (circle nu), ``fj_gap05_fast.jsonl`` (circle nu). ``R`` in them is
the intercept ratio of the triaxial-only fit (the programme's fit at that commit).
"""
from __future__ import annotations

import json
import sys

import numpy as np

from rocklab.mechanics import envelope_intercept_ratio
from rocklab.programme import Programme, run_programme

#: Dang et al. 2021 Table 6 step 6
STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
             strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0,
             pb_radius_multiplier=1.3)
#: the flat-joint start of validation/calibration/start_barun_flat_joint_gap05.yaml, unscaled
FJ = {"emod_gpa": 31.4, "kratio": 1.8, "fj_tensile_mpa": 19.6, "fj_cohesion_mpa": 196.0,
      "friction": 0.75, "fj_friction_angle_deg": 30.0, "fj_radius_multiplier": 1.0,
      "fj_elements": 2, "slit_fraction": 0.0}


def programme(model: str, params: dict, gap: float, **extra) -> None:
    out = run_programme(Programme().spec_data(model, params, 1, "fast",
                                              {"installation_gap_ratio": gap}))
    q = out["properties"]
    print(json.dumps(dict(gap=gap, **extra, **q, ucs_ts=q["ucs_mpa"] / q["tensile_strength_mpa"],
                          R=float(envelope_intercept_ratio(q["ucs_mpa"], q["friction_angle_deg"],
                                                           q["cohesion_mpa"])),
                          fail=out["ucs_failure"], wall=out["wall_s"])), flush=True)


def nu_along_curve(gap: float, phi: float, k_sigma: float) -> None:
    params = dict(STEP6, pb_friction_angle_deg=phi, strength_ratio=k_sigma)
    out = run_programme(Programme(("ucs",)).spec_data("parallel_bond", params, 1, "fast",
                                                      {"installation_gap_ratio": gap}),
                        curves=True)
    c = {k: np.asarray(v) for k, v in out["ucs_curve"].items()}
    peak_at = int(c["axial_stress_mpa"].argmax())
    rows = []
    for f in (0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 1.0):
        k = min(int(np.searchsorted(c["axial_stress_mpa"][:peak_at + 1],
                                    f * c["axial_stress_mpa"][peak_at])), peak_at)
        rows.append((f, round(float(-c["lateral_strain"][k] / c["axial_strain"][k]), 3)))
    print(json.dumps(dict(gap=gap, phi=phi, ks=k_sigma, **out["properties"],
                          secant_nu_gauges=rows, fail=out["ucs_failure"])), flush=True)


def main(argv: list[str]) -> None:
    kind, gap, rest = argv[0], float(argv[1]), argv[2:]
    if kind == "gap":
        for g in [gap, *map(float, rest)]:
            programme("parallel_bond", STEP6, g)
    elif kind == "nu":
        nu_along_curve(gap, float(rest[0]), float(rest[1]))
    elif kind == "pb":
        for item in rest:
            phi, ks = map(float, item.split(","))
            programme("parallel_bond", dict(STEP6, pb_friction_angle_deg=phi, strength_ratio=ks),
                      gap, phi=phi, ks=ks)
    elif kind == "fj":
        for item in rest:
            key, value = item.split("=")
            p = dict(FJ, **{key: int(value) if key == "fj_elements" else float(value)})
            programme("flat_joint", p, gap, change={key: value})
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
