"""Rate-halving check of the platen-velocity schedule on the paper's specimens (Table 3).

Runs UCS (80 x 40 mm) and Brazilian (D 40 mm) with the paper's step-6 micro-parameters
(``--material step6``, default) or the main job's (``--material barun``, specs/barun_dolomite.yaml)
under the loading schedule ``--loading`` (``adaptive``, the default, or ``constant``) at each
base platen velocity of ``--velocities`` (default: the default v and v/2), and writes
``rate_halving_<loading>[_<material>].json`` / ``.md`` beside this script: the change of UCS, E,
nu and TS when the whole schedule is halved. The acceptance rule (notes-performance §5.5,
check 5, and issue 16): |dUCS| < 2 %, |dE| < 1 %, |dnu| < 2 %.

Usage: python -m validation.quasistatic.rate_halving [--loading adaptive] [--velocities 0.05 0.025]
       [--material step6] [--tests ucs brazilian]
       python -m validation.quasistatic.rate_halving --render validation/quasistatic/rate_halving*.json
           (re-writes each .md from its committed raw .json, no simulation)
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.engine.state import RunControl
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.labtests.base import LabTestParams, TestContext
from rocklab.labtests.brazilian import BrazilianTest
from rocklab.labtests.ucs import UCSTest

HERE = Path(__file__).resolve().parent
STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
             strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0,
             pb_radius_multiplier=1.3)
# specs/barun_dolomite.yaml (the main job's calibrated material)
BARUN = dict(emod_gpa=22.3195, kratio=1.25, pb_emod_gpa=13.3917, pb_kratio=1.25,
             pb_tensile_mpa=270.498, strength_ratio=4, friction=0.5, pb_friction_angle_deg=89,
             pb_radius_multiplier=1)
MATERIALS = {"step6": STEP6, "barun": BARUN}
# the specs' specimens (Table 3) and run options (damping 0.7, seed 1)
SPECIMENS = {
    "rect": SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, r_min_mm=0.3,
                         r_ratio=1.66, density_kg_m3=2950, seed=1),
    "disk": SpecimenSpec(shape="disk", diameter_mm=40, r_min_mm=0.3, r_ratio=1.66,
                         density_kg_m3=2950, seed=1),
}
KEYS = ("ucs_mpa", "young_gpa", "poisson", "tensile_strength_mpa")
LIMITS = {"ucs_mpa": 2.0, "young_gpa": 1.0, "poisson": 2.0}


def main() -> None:
    ap = argparse.ArgumentParser()
    default = LabTestParams.model_fields["platen_velocity_m_s"].default
    ap.add_argument("--loading", default=LabTestParams.model_fields["loading"].default,
                    choices=["adaptive", "constant"])
    ap.add_argument("--material", default="step6", choices=sorted(MATERIALS))
    ap.add_argument("--velocities", type=float, nargs="+", default=[default, default / 2])
    ap.add_argument("--tests", nargs="+", default=["ucs", "brazilian"],
                    choices=["ucs", "brazilian"])
    ap.add_argument("--render", type=Path, nargs="+", metavar="RAW.json",
                    help="only re-write each raw file's .md from it (no simulation)")
    args = ap.parse_args()
    if args.render:
        for raw in args.render:
            render(raw)
        return
    ctx = TestContext(SPECIMENS, MODEL.material(ParallelBondParams(**MATERIALS[args.material])),
                      RunControl(damping=0.7), seed=1)
    rows = []
    for v in args.velocities:
        t0 = time.perf_counter()
        row = {"loading": args.loading, "platen_velocity_m_s": v}
        if "ucs" in args.tests:
            u = UCSTest().run(ctx, UCSTest.Params(specimen="rect", platen_velocity_m_s=v,
                                                  loading=args.loading))
            row.update(ucs_mpa=u.summary["ucs_mpa"], young_gpa=u.summary["young_gpa"],
                       poisson=u.summary["poisson"], ucs_checks=u.checks, ucs_steps=u.steps,
                       ucs_wall_s=u.wall_s)
        if "brazilian" in args.tests:
            b = BrazilianTest().run(ctx, BrazilianTest.Params(specimen="disk",
                                                              platen_velocity_m_s=v,
                                                              loading=args.loading))
            row.update(tensile_strength_mpa=b.summary["tensile_strength_mpa"],
                       brazilian_steps=b.steps, brazilian_wall_s=b.wall_s)
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
        print(json.dumps(row), flush=True)
    by_v = {r["platen_velocity_m_s"]: r for r in rows}
    changes = []
    for v in sorted(by_v):
        if 2 * v in by_v:
            slow, fast = by_v[v], by_v[2 * v]
            changes.append({"from_m_s": 2 * v, "to_m_s": v, **{
                f"change_{k}_percent": 100 * (slow[k] - fast[k]) / fast[k]
                for k in KEYS if k in slow}})
    for c in changes:
        c["rule_met"] = all(abs(c[f"change_{k}_percent"]) < lim for k, lim in LIMITS.items()
                            if f"change_{k}_percent" in c)
    stem = f"rate_halving_{args.loading}" + ("" if args.material == "step6" else
                                             f"_{args.material}")
    doc = {"machine": platform.processor() or platform.machine(), "material": args.material,
           "loading": args.loading, "rows": rows, "halving": changes,
           "rule": "|dUCS| < 2 %, |dE| < 1 %, |dnu| < 2 % when the velocity schedule is halved"}
    (HERE / f"{stem}.json").write_text(json.dumps(doc, indent=2))
    text = markdown(doc)
    (HERE / f"{stem}.md").write_text(text)
    print(text, end="")


def markdown(doc: dict) -> str:
    """The ``.md`` table of one raw ``rate_halving*.json`` (no simulation).

    A raw file without ``loading`` is the first run's (commit 72ef7ab, ``rate_halving.json``):
    it is rendered in that run's layout and with its rule (|dUCS| < 2 %, |dE| < 1 %), so the
    committed ``rate_halving.md`` can be re-rendered from its raw file as well.
    """
    rows, changes = doc["rows"], doc["halving"]
    if "loading" not in doc:
        return _legacy_markdown(rows, changes)
    f = (lambda r, k, fmt: format(r[k], fmt) if k in r else "—")
    lines = [f"# Rate-halving check, {doc['loading']} loading ({doc['material']} material, paper "
             f"specimens)", "",
             "| v (m/s) | UCS (MPa) | E (GPa) | nu | TS (MPa) | UCS steps | Brazilian steps | "
             "force imbalance at 50 % |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        imb = (f"{100 * r['ucs_checks']['force_imbalance_at_half_peak']:.2f} %"
               if "ucs_checks" in r else "—")
        lines.append(f"| {r['platen_velocity_m_s']:g} | {f(r, 'ucs_mpa', '.2f')} | "
                     f"{f(r, 'young_gpa', '.3f')} | {f(r, 'poisson', '.4f')} | "
                     f"{f(r, 'tensile_strength_mpa', '.3f')} | {f(r, 'ucs_steps', 'd')} | "
                     f"{f(r, 'brazilian_steps', 'd')} | {imb} |")
    lines += ["", "| halving | dUCS % | dE % | dnu % | dTS % | rule met |",
              "|---|---|---|---|---|---|"]
    for c in changes:
        lines.append(f"| {c['from_m_s']:g} -> {c['to_m_s']:g} | "
                     f"{f(c, 'change_ucs_mpa_percent', '+.2f')} | "
                     f"{f(c, 'change_young_gpa_percent', '+.2f')} | "
                     f"{f(c, 'change_poisson_percent', '+.2f')} | "
                     f"{f(c, 'change_tensile_strength_mpa_percent', '+.2f')} | "
                     f"{'yes' if c['rule_met'] else 'no'} |")
    return "\n".join(lines) + "\n"


def _legacy_markdown(rows: list, changes: list) -> str:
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
    return "\n".join(lines) + "\n"


def render(raw: Path) -> Path:
    """Re-write ``raw``'s ``.md`` beside it from the raw file alone; returns the ``.md``."""
    raw = Path(raw)
    md = raw.with_suffix(".md")
    md.write_text(markdown(json.loads(raw.read_text())))
    return md


if __name__ == "__main__":
    main()
