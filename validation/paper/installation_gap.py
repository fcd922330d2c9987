"""The paper's step-6 material (Dang et al. 2021, Table 6) on the paper's geometry (Table 3,
80 x 40 mm rectangle and 40 mm disk, packing seed 1) for several bond installation gaps
g_i / R_mean: UCS, E and nu from one UCS test, TS from one Brazilian test per gap.

    python -m validation.paper.installation_gap run 0.001 0.05 0.1 0.2 0.3 0.4 0.5
    python -m validation.paper.installation_gap report       # the table, from the raw file

``run`` appends one JSON line per finished gap to ``installation_gap/runs.jsonl`` (the raw
file; gaps already there are skipped, so it resumes), with the commit it ran on. ``report``
prints the markdown table that ``engine_vs_pfc.py`` puts in ``engine_vs_pfc.md``.
The specimens are the servo genesis (rocklab's default) with only the gap changed.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from validation.report import pct

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RAW = HERE / "installation_gap" / "runs.jsonl"
STEP6 = ROOT / "specs" / "barun_dolomite_paper_step6.yaml"
def pfc_step6() -> dict:
    """Dang et al. 2021, Table 6, step 6 (PFC2D), under the response names
    (``rocklab.data.reference``: the paper's table as package data)."""
    from rocklab.data.reference import paper_table

    from validation.paper.reference_set import RESPONSES  # response -> the paper's column

    t6 = paper_table("table6")
    row = t6[t6["step"] == t6["step"].max()].iloc[0]
    return {r: float(row[c]) for r, c in RESPONSES.items()}


def step6_material() -> dict:
    from rocklab.spec.loader import load_yaml

    spec, _ = load_yaml(STEP6)
    return {k: v for k, v in spec["material"].items() if k != "model"}


def measure(gap: float) -> dict:
    """One gap: the UCS and Brazilian tests of the paper's geometry, bonded at ``gap``."""
    from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
    from rocklab.genesis.specimen import SpecimenSpec, get_specimen
    from rocklab.labtests.base import TestContext
    from rocklab.labtests.brazilian import BrazilianTest
    from rocklab.labtests.ucs import UCSTest

    cpu0, wall0 = time.process_time(), time.perf_counter()
    common = dict(r_min_mm=0.3, r_ratio=1.66, density_kg_m3=2950, seed=1,
                  installation_gap_ratio=gap)
    rect = SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, **common)
    disk = SpecimenSpec(shape="disk", diameter_mm=40, **common)
    info = get_specimen(rect).info
    ctx = TestContext({"rect": rect, "disk": disk},
                      MODEL.material(ParallelBondParams(**step6_material())))
    ucs = UCSTest().run(ctx, UCSTest.Params(specimen="rect"))
    bd = BrazilianTest().run(ctx, BrazilianTest.Params(specimen="disk"))
    s = ucs.summary
    return {"gap_ratio": gap, "profile": level_profile(ucs.curves), "bonds_per_particle": info["mean_coordination"],
            "floaters": info["n_floaters"], "n_particles": info["n_particles"],
            "ucs_mpa": s["ucs_mpa"], "young_gpa": s["young_gpa"], "poisson": s["poisson"],
            "poisson_gauges": s.get("poisson_gauges"),
            "tensile_strength_mpa": bd.summary["tensile_strength_mpa"],
            "ucs_cracks": {"tensile": s["n_cracks_tensile"], "shear": s["n_cracks_shear"]},
            "brazilian_cracks": {"tensile": bd.summary["n_cracks_tensile"],
                                 "shear": bd.summary["n_cracks_shear"]},
            "steps": {"ucs": ucs.steps, "brazilian": bd.steps},
            "cpu_s": time.process_time() - cpu0, "wall_s": time.perf_counter() - wall0}


#: stress levels (fractions of the peak) of the measurement profile: how E and nu read at a
#: lower level than the paper's 50 % would compare (a measurement hypothesis of issue 13)
LEVELS = (0.1, 0.2, 0.3, 0.4, 0.5)


def level_profile(curves: dict) -> dict:
    """Secant E (platens) and secant nu (measurement circle) from the origin at each of
    :data:`LEVELS` of the peak, read as the UCS test reads them at 50 %
    (:func:`rocklab.labtests.base.moduli_at_fraction_of_peak`), and the cracks by then."""
    import numpy as np

    from rocklab.labtests.base import moduli_at_fraction_of_peak

    sig = np.asarray(curves["axial_stress_mpa"], float)
    k = int(sig.argmax())
    cracks = np.asarray(curves["n_cracks_tensile"]) + np.asarray(curves["n_cracks_shear"])
    out = {"level": list(LEVELS), "young_gpa": [], "poisson": [], "cracks": []}
    for f in LEVELS:
        out["young_gpa"].append(moduli_at_fraction_of_peak(
            curves["axial_strain"], sig, fraction=f)["young_gpa"])
        out["poisson"].append(moduli_at_fraction_of_peak(
            curves["circle_axial_strain"], sig, curves["circle_lateral_strain"],
            fraction=f)["poisson"])
        # the measurement at or just above the level, as the interpolation takes it
        i = min(max(int(np.searchsorted(sig[: k + 1] >= f * sig[k], True)), 1), k)
        out["cracks"].append(int(cracks[i]))
    return out


def load_raw(path: Path = RAW) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def run(gaps: list[float]) -> None:
    from rocklab.results.store import source_commit

    done = {r["gap_ratio"] for r in load_raw()}
    RAW.parent.mkdir(parents=True, exist_ok=True)
    commit = source_commit()
    for g in gaps:
        if g in done:
            print(f"gap {g:g}: already in {RAW.relative_to(ROOT)}", flush=True)
            continue
        rec = measure(g)
        rec.update(commit=commit["short"], dirty=commit["dirty"])
        with RAW.open("a") as f:  # one line per finished gap: resumable
            f.write(json.dumps(rec) + "\n")
        print(f"gap {g:g}: UCS {rec['ucs_mpa']:.1f} TS {rec['tensile_strength_mpa']:.2f} "
              f"E {rec['young_gpa']:.2f} nu {rec['poisson']:.3f} ({rec['cpu_s']:.0f} s CPU)",
              flush=True)


def _pct(ours: float, pfc: float) -> str:
    return pct(ours / pfc - 1)


def table(records: list[dict]) -> str:
    """The markdown table of ``records`` (sorted by gap), with PFC2D's step 6 as last row."""
    pfc = pfc_step6()
    rows = ["| g_i / R̄ | bonds per particle | floaters | UCS (MPa) | TS (MPa) | UCS/TS | "
            "E (GPa) | ν (circle) | ν (side gauges) |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(records, key=lambda r: r["gap_ratio"]):
        gauges = "—" if r.get("poisson_gauges") is None else f"{r['poisson_gauges']:.3f}"
        rows.append(
            f"| {r['gap_ratio']:g} | {r['bonds_per_particle']:.2f} | {r['floaters']} | "
            f"{r['ucs_mpa']:.1f} ({_pct(r['ucs_mpa'], pfc['ucs_mpa'])}) | "
            f"{r['tensile_strength_mpa']:.2f} "
            f"({_pct(r['tensile_strength_mpa'], pfc['tensile_strength_mpa'])}) | "
            f"{r['ucs_mpa'] / r['tensile_strength_mpa']:.1f} | "
            f"{r['young_gpa']:.2f} ({_pct(r['young_gpa'], pfc['young_gpa'])}) | "
            f"{r['poisson']:.3f} ({_pct(r['poisson'], pfc['poisson'])}) | {gauges} |")
    p = pfc
    rows.append(f"| PFC2D (Table 6 step 6) | not published | not published | {p['ucs_mpa']} | "
                f"{p['tensile_strength_mpa']} | {p['ucs_mpa'] / p['tensile_strength_mpa']:.1f} | "
                f"{p['young_gpa']} | {p['poisson']} | — |")
    return "\n".join(rows)


def profile_table(records: list[dict]) -> str:
    """ν (measurement circle) and E (secant) read at each stress level, per gap, with the
    cracks by then; PFC2D's step 6 (read at 50 %) as the last row."""
    pfc = pfc_step6()
    recs = [r for r in sorted(records, key=lambda r: r["gap_ratio"]) if r.get("profile")]
    if not recs:
        return ""
    levels = recs[0]["profile"]["level"]
    head = " | ".join(f"ν at {100 * f:.0f} %" for f in levels)
    rows = [f"| g_i / R̄ | {head} | E at 10 % / 50 % (GPa) | cracks at 10 / 30 / 50 % |",
            "|---|" + "---|" * (len(levels) + 2)]
    for r in recs:
        p = r["profile"]
        cr = dict(zip(p["level"], p["cracks"]))
        rows.append(f"| {r['gap_ratio']:g} | " + " | ".join(f"{v:.3f}" for v in p["poisson"])
                    + f" | {p['young_gpa'][0]:.2f} / {p['young_gpa'][-1]:.2f} | "
                    f"{cr.get(0.1, '—')} / {cr.get(0.3, '—')} / {cr.get(0.5, '—')} |")
    rows.append(f"| PFC2D (Table 6 step 6, at 50 %) | " + " | ".join(
        "—" for _ in levels[:-1]) + f" | {pfc['poisson']} | — / {pfc['young_gpa']} | "
        "not published |")
    return "\n".join(rows)


def provenance(records: list[dict]) -> str:
    commits = sorted({r["commit"] + (" (modified)" if r.get("dirty") else "") for r in records})
    cpu = sum(r["cpu_s"] for r in records)
    return (f"{len(records)} gaps, {2 * len(records)} lab tests (UCS and Brazilian), "
            f"{cpu / 60:.1f} CPU min; commit(s) {', '.join(commits)}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="measure the gaps not yet in the raw file")
    r.add_argument("gaps", nargs="*", type=float,
                   default=[0.001, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5])
    sub.add_parser("report", help="print the table from the raw file")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args.gaps)
    else:
        records = load_raw()
        if not records:
            raise SystemExit(f"{RAW.relative_to(ROOT)}: no runs yet; run `... run` first")
        print(table(records))
        print()
        print(profile_table(records))
        print()
        print(provenance(records))


if __name__ == "__main__":
    sys.exit(main())
