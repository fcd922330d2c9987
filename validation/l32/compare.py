"""Compare rocklab's L32 studies with the paper's PFC2D results (Dang et al. 2021, Table 5).

Reads ``validation/l32/<study>/results.csv`` and ``plan.json`` for each study folder (written
by ``rocklab study run specs/study_l32_paper.yaml --out validation/l32/<study>``, with
``--set specimens.genesis=servo`` for the servo folder; design row k is the paper's run k) and
writes ``validation/l32/comparison.md`` and ``comparison.json`` (one entry per study): per
response the Spearman rank correlation and the median relative difference with Table 5, and
whether ANOVA on our results finds the paper's significant factors. Works on a partial study
(the runs finished so far).

    python -m validation.l32.compare                 # every study folder below, in this order
    python -m validation.l32.compare servo pfc5      # only these
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from rocklab.analysis.anova import AnovaAnalysis
from rocklab.data.reference import paper_table

HERE = Path(__file__).resolve().parent
FACTORS = ["Ec_GPa", "Ec_bond_GPa", "kn_ks", "kn_ks_bond", "sigma_c_bond_MPa", "K_sigma", "mu",
           "phi_bond_deg", "lambda"]
PAIRS = {"ucs_mpa": "UCS_MPa", "tensile_strength_mpa": "TS_MPa", "young_gpa": "E_GPa",
         "poisson": "nu", "friction_angle_deg": "theta_deg", "cohesion_mpa": "C_MPa"}
#: the study folders, in report order: the current genesis (servo, rocklab's defaults), the
#: pfc5 preset, and the first run (GENESIS_VERSION 1, commit 7c13f77), kept as a record
STUDIES = ("servo", "pfc5", "study")


def genesis_of(folder: Path) -> dict:
    """The genesis fields of the study's specimens, from its plan (every run shares them)."""
    plan = json.loads((folder / "plan.json").read_text())
    sp = next(iter(plan["runs"][0]["spec"]["specimens"].values()))
    keys = ("genesis", "genesis_preset", "installation_gap_ratio", "installation_stress_mpa")
    out = {k: sp[k] for k in keys if k in sp}
    # the Brazilian disk's genesis (specs older than the field packed it in a vessel)
    disks = [v for v in plan["runs"][0]["spec"]["specimens"].values() if v.get("shape") == "disk"]
    if disks:
        out["disk_genesis"] = disks[0].get("disk_genesis", "vessel")
    # theta and C: the run spec's envelope fit (studies older than the field fitted the
    # triaxial peaks only)
    out["envelope_fit"] = plan["runs"][0]["spec"].get("run", {}).get("envelope_fit",
                                                                       "triaxial_only")
    return out


def commits_of(folder: Path) -> list[str]:
    """The rocklab commits the finished runs record (older records name none)."""
    out = set()
    for f in sorted((folder / "runs").glob("*.json")):
        prov = json.loads(f.read_text()).get("provenance") or {}
        c = prov.get("rocklab_commit")
        if c:
            out.add(c[:7] + (" (modified)" if prov.get("rocklab_dirty") else ""))
    return sorted(out)


def compare(folder: Path) -> dict:
    ours = pd.read_csv(folder / "results.csv")
    ours = ours[ours["status"] == "ok"].sort_values("design_row")
    paper = paper_table("table5")
    merged = paper.merge(ours, left_on="run", right_on="design_row", suffixes=("", "_ours"))
    doc = {"n_runs_done": int(len(merged)), "n_runs_total": 32, "genesis": genesis_of(folder),
           "commits": commits_of(folder), "responses": {}}
    if len(merged) >= 3:
        for ours_col, paper_col in PAIRS.items():
            a = merged[ours_col].to_numpy(float)
            b = merged[paper_col].to_numpy(float)
            ok = np.isfinite(a) & np.isfinite(b)
            rho, p = spearmanr(a[ok], b[ok]) if ok.sum() >= 3 else (np.nan, np.nan)
            rel = (a[ok] - b[ok]) / b[ok]
            doc["responses"][ours_col] = {"spearman_rho": float(rho), "spearman_p": float(p),
                                          "median_relative_difference": float(np.median(rel)),
                                          "n": int(ok.sum())}
    if len(merged) == 32:
        table = merged[FACTORS + list(PAIRS)].rename(columns={k: k for k in PAIRS})
        ours_anova = AnovaAnalysis().run(table, AnovaAnalysis.Params(factors=FACTORS,
                                                                     responses=list(PAIRS)))
        paper_anova = AnovaAnalysis().run(
            paper[FACTORS + list(PAIRS.values())],
            AnovaAnalysis.Params(factors=FACTORS, responses=list(PAIRS.values())))
        for ours_col, paper_col in PAIRS.items():
            sig = lambda res, r: sorted(f for f, v in res["responses"][r]["factors"].items()
                                        if v["significant"])
            doc["responses"].setdefault(ours_col, {})
            doc["responses"][ours_col]["significant_ours"] = sig(ours_anova, ours_col)
            doc["responses"][ours_col]["significant_paper"] = sig(paper_anova, paper_col)
    # what separates the two engines beyond the offsets: the strength ratio and the envelope
    from rocklab.mechanics import envelope_intercept_ratio

    ratio_ours = merged["ucs_mpa"] / merged["tensile_strength_mpa"]
    ratio_pfc = merged["UCS_MPa"] / merged["TS_MPa"]
    icpt_ours = envelope_intercept_ratio(merged["ucs_mpa"], merged["friction_angle_deg"],
                                         merged["cohesion_mpa"])
    icpt_pfc = envelope_intercept_ratio(merged["UCS_MPa"], merged["theta_deg"], merged["C_MPa"])
    doc["structure"] = {
        "ucs_over_ts": {"ours": [float(ratio_ours.min()), float(ratio_ours.median()),
                                 float(ratio_ours.max())],
                        "pfc": [float(ratio_pfc.min()), float(ratio_pfc.median()),
                                float(ratio_pfc.max())]},
        "envelope_intercept_over_ucs": {
            "ours": [float(np.nanmin(icpt_ours)), float(np.nanmedian(icpt_ours)),
                     float(np.nanmax(icpt_ours))],
            "pfc": [float(np.nanmin(icpt_pfc)), float(np.nanmedian(icpt_pfc)),
                    float(np.nanmax(icpt_pfc))]},
    }
    # cost: worker-seconds per run, and the elapsed time of the two workers
    doc["cost"] = {"run_wall_s_sum": float(ours["wall_s"].sum()),
                   "run_wall_s_median": float(ours["wall_s"].median()),
                   "run_wall_s_max": float(ours["wall_s"].max()),
                   "lab_tests": int(5 * len(ours))}
    return doc


def render(name: str, doc: dict) -> list[str]:
    g = doc["genesis"]
    label = ", ".join(f"{k} {v}" for k, v in g.items() if v is not None)
    lines = [f"## {name}: {label}", "",
             f"Runs finished: {doc['n_runs_done']} of 32"
             + (f"; commit(s) {', '.join(doc['commits'])}." if doc["commits"] else "."), "",
             "| response | Spearman rho | median (ours - PFC)/PFC | significant factors (ours) | (paper data) |",
             "|---|---|---|---|---|"]
    for r, v in doc["responses"].items():
        lines.append(f"| {r} | {v.get('spearman_rho', float('nan')):.2f} | "
                     f"{100 * v.get('median_relative_difference', float('nan')):+.1f} % | "
                     f"{', '.join(v.get('significant_ours', [])) or '—'} | "
                     f"{', '.join(v.get('significant_paper', [])) or '—'} |")
    if doc["n_runs_done"] == 32:
        same = sum(v.get("significant_ours") == v.get("significant_paper")
                   for v in doc["responses"].values())
        lines += ["", f"ANOVA significance sets as PFC2D's: {same} of {len(doc['responses'])}."]
    st = doc["structure"]
    lines += ["", "Structure (min / median / max over the runs):", "",
              "| quantity | rocklab | PFC2D (Table 5) |", "|---|---|---|"]
    for key, label in (("ucs_over_ts", "UCS/TS"),
                       ("envelope_intercept_over_ucs", "2 C sqrt(q) / UCS (MC intercept over UCS)")):
        lines.append(f"| {label} | " + " / ".join(f"{v:.2f}" for v in st[key]["ours"]) + " | "
                     + " / ".join(f"{v:.2f}" for v in st[key]["pfc"]) + " |")
    c = doc["cost"]
    lines += ["", f"Cost: {c['lab_tests']} lab tests; per run (UCS + Brazilian + triaxial at "
              f"5/10/20 MPa, paper geometry) median {c['run_wall_s_median']:.0f} s, max "
              f"{c['run_wall_s_max']:.0f} s, sum {c['run_wall_s_sum'] / 3600:.2f} worker-hours.", ""]
    return lines


def main(argv=None) -> None:
    names = list(argv if argv is not None else sys.argv[1:]) or \
        [n for n in STUDIES if (HERE / n / "results.csv").exists()]
    docs = {n: compare(HERE / n) for n in names}
    (HERE / "comparison.json").write_text(json.dumps(docs, indent=2))
    lines = ["# rocklab's engine on the paper's L32(4^9) design vs PFC2D (Dang et al. 2021 Table 5)",
             "", "Written by `python validation/l32/compare.py` from each study folder's "
             "`results.csv` and `plan.json`. The paper's geometry (80 x 40 mm, 40 mm disk), "
             "packing seed 1, every test of the paper. `envelope_fit with_ucs` fits theta and C "
             "through the UCS as the paper does; the first study (`study`, GENESIS_VERSION 1, "
             "commit 7c13f77) fitted the triaxial peaks only and is kept as a record.", ""]
    for n, d in docs.items():
        lines += render(n, d)
    (HERE / "comparison.md").write_text("\n".join(lines).rstrip() + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
