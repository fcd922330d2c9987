"""Rate-halving check of the default platen velocity on the paper's specimens (Table 3).

Runs UCS (80 x 40 mm) and Brazilian (D 40 mm) with the paper's step-6 micro-parameters at the
default platen velocity v, at v/2 and at 2v, and writes ``rate_halving.json`` and
``rate_halving.md`` beside this script: the change of UCS, E, nu and TS when v is halved. The
acceptance rule (notes-performance §5.5, check 5): |dUCS| < 2 %, |dE| < 1 %.

Usage: python validation/quasistatic/rate_halving.py [--velocities 0.1 0.05 0.025]
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.labtests.base import LabTestParams, TestContext
from rocklab.labtests.brazilian import BrazilianTest
from rocklab.labtests.ucs import UCSTest

HERE = Path(__file__).resolve().parent
STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
             strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0,
             pb_radius_multiplier=1.3)


def main() -> None:
    ap = argparse.ArgumentParser()
    default = LabTestParams.model_fields["platen_velocity_m_s"].default
    ap.add_argument("--velocities", type=float, nargs="+", default=[2 * default, default, default / 2])
    args = ap.parse_args()
    ctx = TestContext({"rect": SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, seed=1),
                       "disk": SpecimenSpec(shape="disk", diameter_mm=40, seed=1)},
                      MODEL.material(ParallelBondParams(**STEP6)))
    rows = []
    for v in args.velocities:
        t0 = time.perf_counter()
        u = UCSTest().run(ctx, UCSTest.Params(specimen="rect", platen_velocity_m_s=v))
        b = BrazilianTest().run(ctx, BrazilianTest.Params(specimen="disk", platen_velocity_m_s=v))
        rows.append({"platen_velocity_m_s": v, "ucs_mpa": u.summary["ucs_mpa"],
                     "young_gpa": u.summary["young_gpa"], "poisson": u.summary["poisson"],
                     "tensile_strength_mpa": b.summary["tensile_strength_mpa"],
                     "ucs_checks": u.checks, "ucs_steps": u.steps, "wall_s": time.perf_counter() - t0})
        print(json.dumps(rows[-1]), flush=True)
    by_v = {r["platen_velocity_m_s"]: r for r in rows}
    changes = []
    for v in sorted(by_v):
        if 2 * v in by_v:
            slow, fast = by_v[v], by_v[2 * v]
            changes.append({"from_m_s": 2 * v, "to_m_s": v, **{
                f"change_{k}_percent": 100 * (slow[k] - fast[k]) / fast[k]
                for k in ("ucs_mpa", "young_gpa", "poisson", "tensile_strength_mpa")}})
    doc = {"machine": platform.processor() or platform.machine(), "rows": rows, "halving": changes,
           "rule": "|dUCS| < 2 %, |dE| < 1 % when the platen velocity is halved"}
    (HERE / "rate_halving.json").write_text(json.dumps(doc, indent=2))
    lines = ["# Rate-halving check of the platen velocity (paper specimens, Table 6 step 6)", "",
             "| v (m/s) | UCS (MPa) | E (GPa) | nu | TS (MPa) | UCS steps | force imbalance at 50 % |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['platen_velocity_m_s']:g} | {r['ucs_mpa']:.2f} | {r['young_gpa']:.3f} | "
                     f"{r['poisson']:.3f} | {r['tensile_strength_mpa']:.3f} | {r['ucs_steps']} | "
                     f"{100 * r['ucs_checks']['force_imbalance_at_half_peak']:.2f} % |")
    lines += ["", "| halving | dUCS % | dE % | dnu % | dTS % | rule met |", "|---|---|---|---|---|---|"]
    for c in changes:
        ok = abs(c["change_ucs_mpa_percent"]) < 2 and abs(c["change_young_gpa_percent"]) < 1
        lines.append(f"| {c['from_m_s']:g} -> {c['to_m_s']:g} | {c['change_ucs_mpa_percent']:+.2f} | "
                     f"{c['change_young_gpa_percent']:+.2f} | {c['change_poisson_percent']:+.2f} | "
                     f"{c['change_tensile_strength_mpa_percent']:+.2f} | {'yes' if ok else 'no'} |")
    (HERE / "rate_halving.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
