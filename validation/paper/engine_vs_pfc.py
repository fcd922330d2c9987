"""Render ``engine_vs_pfc.md``: rocklab's engine against the paper's PFC2D results with the
same micro-parameters (Dang et al. 2021, Tables 5 and 6), from committed raw files only.

    python -m validation.paper.engine_vs_pfc

Sources (each section names its own): ``installation_gap/runs.jsonl``
(``installation_gap.py run``), ``step6_pfc5/summary.json``, ``step6_gap01/summary.json`` and
``step6_gap03/summary.json``
(``rocklab run``), ``../l32/comparison.json`` (``../l32/compare.py``, from the L32 study
folders), ``reference_set/report.json`` (``reference_set.py report``) and the genesis search's
studies (``genesis_search.py``). Nothing here is typed in by hand except the paper's own
values, which come from ``rocklab.data.reference`` (Tables 5 and 6).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from validation.paper import genesis_search, installation_gap, reference_set
from validation.report import pct, publish

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUT = HERE / "engine_vs_pfc.md"
L32 = ROOT / "validation" / "l32" / "comparison.json"
STEP6_RUNS = {"g_i 0.1 (the pfc5 preset before section 4b)": HERE / "step6_gap01" / "summary.json",
              "pfc5 preset (g_i 0.3, carved disk)": HERE / "step6_pfc5" / "summary.json",
              "g_i 0.3 written out (`step6_gap03/spec.yaml`)": HERE / "step6_gap03" / "summary.json"}
RESPONSES = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson", "friction_angle_deg",
             "cohesion_mpa")
LABEL = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
         "friction_angle_deg": "θ", "cohesion_mpa": "C"}
UNIT = {"ucs_mpa": "MPa", "tensile_strength_mpa": "MPa", "young_gpa": "GPa", "poisson": "",
        "friction_angle_deg": "°", "cohesion_mpa": "MPa"}

def num(x: float, digits: int) -> str:
    return f"{x:.{digits}f}".replace("-", "−")


DIGITS = {"ucs_mpa": 1, "tensile_strength_mpa": 2, "young_gpa": 1, "poisson": 3,
          "friction_angle_deg": 1, "cohesion_mpa": 1}


# ---------------------------------------------------------------------------------------------
# sections


def _crossing(recs: list[dict], target: float) -> list[dict]:
    """The two neighbouring gaps whose UCS brackets ``target`` (the first such pair)."""
    for a, b in zip(recs, recs[1:]):
        if (a["ucs_mpa"] - target) * (b["ucs_mpa"] - target) <= 0:
            return [a, b]
    return [recs[-1]]


def section_gap(gap_mod, pfc: dict) -> list[str]:
    recs = sorted(gap_mod.load_raw(), key=lambda r: r["gap_ratio"])
    if not recs:
        return ["## 1. Step 6 at the paper's geometry, by installation gap", "",
                "No runs yet (`python validation/paper/installation_gap.py run`).", ""]
    lo, hi = recs[0], recs[-1]
    closed = (hi["ucs_mpa"] - lo["ucs_mpa"]) / (pfc["ucs_mpa"] - lo["ucs_mpa"])
    closed_e = (hi["young_gpa"] - lo["young_gpa"]) / (pfc["young_gpa"] - lo["young_gpa"])
    best = min(recs, key=lambda r: abs(r["ucs_mpa"] / pfc["ucs_mpa"] - 1))
    nus = [r["poisson"] for r in recs]
    ratios = [r["ucs_mpa"] / r["tensile_strength_mpa"] for r in recs]
    shear_bd = [r["brazilian_cracks"]["shear"] /
                max(1.0, r["brazilian_cracks"]["shear"] + r["brazilian_cracks"]["tensile"])
                for r in recs]
    lines = [
        "## 1. Step 6 at the paper's geometry, by installation gap",
        "",
        "The paper's step-6 material (Table 6) on the paper's specimens (Table 3: 80 × 40 mm "
        "rectangle, 40 mm disk, packing seed 1; servo genesis, only the bond installation gap "
        "g_i changed, as a fraction of the mean radius). One UCS test and one Brazilian test "
        "per gap. Raw: `installation_gap/runs.jsonl`, written by `python "
        "validation/paper/installation_gap.py run`; "
        + gap_mod.provenance(recs) + ". Offsets against PFC2D's step 6 in brackets.",
        "",
        gap_mod.table(recs),
        "",
        f"* Raising g_i from {lo['gap_ratio']:g} to {hi['gap_ratio']:g} R̄ moves the UCS from "
        f"{num(lo['ucs_mpa'], 1)} to {num(hi['ucs_mpa'], 1)} MPa against PFC2D's "
        f"{pfc['ucs_mpa']:g} ("
        + (f"{100 * closed:.0f} % of the gap closed" if closed <= 1 else
           "it crosses PFC2D's between g_i "
           + " and ".join(f"{r['gap_ratio']:g}" for r in _crossing(recs, pfc["ucs_mpa"])))
        + ") and E from "
        f"{num(lo['young_gpa'], 2)} to {num(hi['young_gpa'], 2)} GPa against "
        f"{pfc['young_gpa']:g} ({100 * closed_e:.0f} %). The UCS nearest PFC2D's is at "
        f"g_i {best['gap_ratio']:g} ({pct(best['ucs_mpa'] / pfc['ucs_mpa'] - 1)}).",
        f"* ν does not follow: {num(min(nus), 3)}–{num(max(nus), 3)} over the gaps, against "
        f"PFC2D's {pfc['poisson']:g}.",
        f"* UCS/TS is {min(ratios):.1f}–{max(ratios):.1f} against PFC2D's "
        f"{pfc['ucs_mpa'] / pfc['tensile_strength_mpa']:.1f}. In rocklab's Brazilian tests "
        f"{100 * min(shear_bd):.0f}–{100 * max(shear_bd):.0f} % of the broken bonds broke in "
        "shear (section 6).",
        f"* **Where ν is read matters.** The same UCS tests read at lower stress levels "
        "(secant from the origin, measurement circle; the paper reads at 50 %):",
        "",
        gap_mod.profile_table(recs),
        "",
        *_profile_reading(recs, pfc),
        f"* Floaters (particles with fewer than three bonds): "
        f"{', '.join(str(r['floaters']) for r in recs)}; genesis re-seats every floater "
        "(GENESIS_VERSION 3), so the floater hypothesis of earlier rounds no longer applies.",
        "",
    ]
    return lines


def _profile_reading(recs: list[dict], pfc: dict) -> list[str]:
    prof = [r["profile"] for r in recs if r.get("profile")]
    if not prof:
        return []
    first = [p["poisson"][0] for p in prof]
    last = [p["poisson"][-1] for p in prof]
    c_first = [p["cracks"][0] for p in prof]
    c_last = [p["cracks"][-1] for p in prof]
    def span(lo, hi):
        return "no cracks" if hi == 0 else (f"{lo} cracks" if lo == hi else f"{lo}–{hi} cracks")

    return [f"  At {100 * prof[0]['level'][0]:.0f} % of the peak ({span(min(c_first), max(c_first))}) "
            f"ν is {num(min(first), 3)}–{num(max(first), 3)}; by "
            f"{100 * prof[0]['level'][-1]:.0f} % ({span(min(c_last), max(c_last))}) it is "
            f"{num(min(last), 3)}–{num(max(last), 3)}, against PFC2D's {pfc['poisson']:g}. "
            + ("So what lifts ν is the cracking before half the peak, not the packing's "
               "elastic response." if max(first) <= 1.15 * pfc["poisson"] < min(last) else
               "ν is off already before the cracks: the packing's elastic response differs "
               "from PFC2D's too."), ""]


def section_programme(pfc: dict) -> list[str]:
    lines = ["## 2. Step 6's whole programme at the paper's geometry", "",
             "`rocklab run specs/barun_dolomite_paper_step6.yaml` (the `pfc5` preset), the run "
             "of the same spec when the preset was g_i 0.1, and the spec with g_i 0.3 written "
             "out: UCS, Brazilian and triaxial at 5/10/20 MPa; θ and C through the UCS. Raw: "
             "the `summary.json` of `step6_pfc5/`, `step6_gap01/`, `step6_gap03/`.", "",
             "| genesis | " + " | ".join(f"{LABEL[r]} ({UNIT[r]})" if UNIT[r] else LABEL[r]
                                        for r in RESPONSES) + " | wall |",
             "|---|" + "---|" * (len(RESPONSES) + 1)]
    for name, path in STEP6_RUNS.items():
        d = json.loads(path.read_text())
        p = d["properties"]
        wall = sum(t["wall_s"] for t in d["tests"])
        lines.append(f"| {name} | " + " | ".join(
            f"{num(p[r], DIGITS[r])} ({pct(p[r] / pfc[r] - 1)})" for r in RESPONSES)
            + f" | {wall:.0f} s of tests |")
    lines.append("| PFC2D, Table 6 step 6 | " + " | ".join(
        num(pfc[r], DIGITS[r]) for r in RESPONSES) + " | |")
    props = [json.loads(p.read_text())["properties"] for p in STEP6_RUNS.values()]
    if props[1] == props[2]:
        lines += ["", "The preset's run and the one with g_i 0.3 written out give the same six "
                  "numbers bit for bit: the preset resolves to the same specimen."]
    elif all(props[1][r] == props[2][r] for r in RESPONSES if r != "tensile_strength_mpa"):
        lines += ["", "The preset's run and the one with g_i 0.3 written out (a vessel-packed "
                  "disk) give the same UCS, E, ν, θ and C bit for bit, the same rectangles; "
                  "only TS differs, the preset's Brazilian disk being carved (section 4c)."]
    lines.append("")
    return lines


def section_l32() -> list[str]:
    lines = ["## 3. The L32 design at the paper's geometry (Table 5, 32 runs)", ""]
    if not L32.exists():
        return lines + ["No comparison yet (`python validation/l32/compare.py`).", ""]
    docs = json.loads(L32.read_text())
    lines += ["`validation/l32/comparison.json` (`validation/l32/compare.py`, from the study "
              "folders). Median (rocklab − PFC2D)/PFC2D over the runs finished, Spearman ρ in "
              "brackets.", "",
              "| study | genesis | runs | " + " | ".join(LABEL[r] for r in RESPONSES)
              + " | ANOVA sets as PFC2D's | UCS/TS (median) |",
              "|---|---|---|" + "---|" * (len(RESPONSES) + 2)]
    for name, d in docs.items():
        g = d["genesis"]
        gen = (f"{g.get('genesis_preset') or g.get('genesis', 'servo (GENESIS_VERSION 1)')}, "
               f"g_i {g['installation_gap_ratio']:g}, {g.get('disk_genesis', 'vessel')} disk, "
               f"fit {g['envelope_fit']}")
        cells = []
        for r in RESPONSES:
            v = d["responses"].get(r, {})
            rho = v.get("spearman_rho", float("nan"))
            cells.append(f"{pct(v.get('median_relative_difference'))}"
                         + (f" ({num(rho, 2)})" if np.isfinite(rho) else ""))
        same = "—"
        if d["n_runs_done"] == 32:
            same = f"{sum(v.get('significant_ours') == v.get('significant_paper') for v in d['responses'].values())} of {len(d['responses'])}"
        lines.append(f"| {name} | {gen} | {d['n_runs_done']} of 32 | " + " | ".join(cells)
                     + f" | {same} | {d['structure']['ucs_over_ts']['ours'][1]:.1f} "
                       f"(PFC2D {d['structure']['ucs_over_ts']['pfc'][1]:.1f}) |")
    lines += ["", "The `study` row is the first L32 run (commit 7c13f77, GENESIS_VERSION 1, "
              "θ and C from the triaxial peaks only), kept as a record; it predates the "
              "vessel-packed disk and the floater re-seating.", ""]
    lines += _l32_against_targets(docs.get("pfc5"))
    return lines


def _l32_against_targets(d: dict | None) -> list[str]:
    """The preset's L32 run against issue 13's targets (median |offset| <= 10 %, Spearman rho
    >= 0.9, the paper's ANOVA significance sets), from comparison.json."""
    if not d or d["n_runs_done"] != d["n_runs_total"]:
        return []
    resp = d["responses"]
    within = [LABEL[r] for r in RESPONSES if abs(resp[r]["median_relative_difference"]) <= 0.10]
    outside = [f"{LABEL[r]} {pct(resp[r]['median_relative_difference'])}" for r in RESPONSES
               if abs(resp[r]["median_relative_difference"]) > 0.10]
    low_rho = [f"{LABEL[r]} {num(resp[r]['spearman_rho'], 2)}" for r in RESPONSES
               if not resp[r]["spearman_rho"] >= 0.9]
    same = [LABEL[r] for r in RESPONSES
            if resp[r].get("significant_ours") == resp[r].get("significant_paper")]
    differ = [f"{LABEL[r]}: rocklab {', '.join(resp[r]['significant_ours']) or '—'}; PFC2D "
              f"{', '.join(resp[r]['significant_paper']) or '—'}" for r in RESPONSES
              if resp[r].get("significant_ours") != resp[r].get("significant_paper")]
    return [f"**The preset's L32 run against the targets** ({d['n_runs_done']} runs, "
            f"{d['cost']['lab_tests']} lab tests, {d['cost']['run_wall_s_sum'] / 3600:.2f} worker-hours):", "",
            f"* median |offset| ≤ 10 %: {', '.join(within) or 'none'}; not {', '.join(outside) or '—'};",
            f"* Spearman ρ ≥ 0.9: " + ("every response" if not low_rho else
                                       f"all but {', '.join(low_rho)}") + ";",
            f"* the paper's ANOVA significance sets (α 0.05): {len(same)} of {len(RESPONSES)} "
            f"({', '.join(same)}); the others differ — " + "; ".join(differ) + ".",
            *_carved_l32_ts(d), ""]


def _carved_l32_ts(d: dict) -> list[str]:
    """When the L32 run's Brazilian disks were vessel-packed and the preset now carves them:
    TS on Table 5 (the L32 design, seed 1 as the study) with the preset's disk, from the
    carved paper-disk run set."""
    from rocklab.genesis.specimen import GENESIS_PRESETS

    if d["genesis"].get("disk_genesis", "vessel") == GENESIS_PRESETS["pfc5"].get(
            "disk_genesis", "vessel"):
        return []
    a = next((ts_anatomy(c) for c in CARVED), None)
    if not a:
        return []
    return [f"* TS above is the vessel-packed disk's (the run predates the carved disk); with "
            f"the preset's carved disk the median ratio rocklab/PFC2D on these 32 materials is "
            f"{a['median_ratio_table5']:.2f}, a median offset of "
            f"{pct(a['median_ratio_table5'] - 1)} (`reference_set/{a['label']}`, section 4c)."]


def section_reference(doc: dict) -> list[str]:
    lines = ["## 4. The 38-run reference set at the cheap fidelity", "",
             "Every published PFC2D run with full micro-parameters (Table 5's 32, Table 6's six), "
             "the paper's programme at the cheap fidelity (16 × 32 mm rectangle, 20 mm disk, the "
             "paper's particle sizes). Raw `reference_set/<label>/runs.jsonl`, rendered in "
             "`reference_set/report.md`. Median offset, Spearman ρ in brackets.", "",
             "| genesis | " + " | ".join(LABEL[r] for r in RESPONSES)
             + " | ANOVA sets as PFC2D's | UCS/TS median (PFC2D) | CPU |",
             "|---|" + "---|" * (len(RESPONSES) + 3)]
    for label, d in doc.items():
        if not all(r in d["responses"] for r in RESPONSES):
            continue  # a run set of some tests only (TS on the paper's disk: section 4b)
        cells = [f"{pct(d['responses'][r]['median_offset'])} "
                 f"({num(d['responses'][r]['spearman_rho'], 2)})" for r in RESPONSES]
        same = sum(v["same"] for v in d["anova"].values())
        ratio = d["ucs_over_ts"]
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {same} of {len(d['anova'])} | "
                     f"{ratio['rocklab'][1]:.1f} ({ratio['pfc'][1]:.1f}) | "
                     f"{d['cpu_s'] / 60:.1f} min |")
    lines.append("")
    from rocklab.genesis.specimen import GENESIS_PRESETS

    best = doc.get(f"servo_gap{GENESIS_PRESETS['pfc5']['installation_gap_ratio']:g}")
    if best:
        ts = best["anova"]["tensile_strength_mpa"]
        extra = [f for f in ts["rocklab"] if f not in ts["pfc"]]
        shear = [f for f in extra if f in ("K_sigma", "phi_bond_deg")]
        why = ("the bond cohesion ratio K_σ and friction angle φ̄ matter too, i.e. the shear "
               "branch of the bond strength (τ_c = c̄ − σ tan φ̄, weakest under bond tension) "
               "decides the Brazilian test (section 6)" if shear else
               f"{', '.join(extra)} matter{'s' if len(extra) == 1 else ''} as well"
               + (" (λ sets the bond's area and so its share of the load)" if "lambda" in extra
                  else "") if extra else "the sets agree")
        lines += [f"* TS's significant factors at the preset's gap (ANOVA on Table 5's 32 runs, "
                  f"α 0.05): rocklab {', '.join(ts['rocklab'])}; PFC2D {', '.join(ts['pfc'])}. "
                  f"In PFC2D the tensile strength follows the bond tensile strength alone; in "
                  f"rocklab {why}.", ""]
    return lines


#: the genesis options compared on all 38 runs: (fast full-programme label, paper-disk TS label,
#: installation gap g_i / R_mean, disk_genesis) of reference_set/. The Brazilian disk's genesis
#: changes only TS (the other tests run on rectangles), so a carved candidate shares the
#: vessel one's full-programme run set.
PRESET_CANDIDATES = (("servo", "servo_gap0.001_paper_disk", 0.001, "vessel"),
                     ("servo_gap0.1", "servo_gap0.1_paper_disk", 0.1, "vessel"),
                     ("servo_gap0.3", "servo_gap0.3_paper_disk", 0.3, "vessel"),
                     ("servo_gap0.3", "servo_gap0.3_carved_paper_disk", 0.3, "carved"))


def preset_comparison(doc: dict) -> list[dict]:
    """Per candidate with both run sets: the six median offsets and Spearman rho over the 38
    runs, TS from the paper's 40 mm disk (the cheap fidelity's 20 mm disk reads TS high), the
    worst median |offset|."""
    out = []
    for fast, disk, gap, disk_genesis in PRESET_CANDIDATES:
        if fast not in doc or disk not in doc:
            continue
        resp = {k: dict(doc[fast]["responses"][k]) for k in RESPONSES}
        resp["tensile_strength_mpa"] = dict(doc[disk]["responses"]["tensile_strength_mpa"])
        worst = max(abs(v["median_offset"]) for v in resp.values())
        within = sum(abs(v["median_offset"]) <= TARGET for v in resp.values())
        out.append({"gap": gap, "disk_genesis": disk_genesis, "fast": fast, "disk": disk,
                    "responses": resp,
                    "fast_ts": doc[fast]["responses"]["tensile_strength_mpa"],
                    "worst": worst, "within_target": within,
                    "anova_same": sum(v["same"] for v in doc[fast]["anova"].values())})
    return out


def candidate_row(doc: dict, gap: float, disk_genesis: str) -> dict | None:
    """The :func:`preset_comparison` row of one candidate (installation gap, disk genesis), or
    None when the reference set lacks its run sets."""
    return next((r for r in preset_comparison(doc)
                 if r["gap"] == gap and r["disk_genesis"] == disk_genesis), None)


#: issue 13's target: the median |offset| of every response within 10 %
TARGET = 0.10


def best_candidate(rows: list[dict]) -> dict:
    """The preset's rule: the most responses whose median |offset| meets :data:`TARGET`, then
    the smallest worst median |offset| (a single response no option can bring near PFC2D's,
    TS here, would otherwise decide alone)."""
    return min(rows, key=lambda r: (-r["within_target"], r["worst"]))


def section_preset(doc: dict) -> list[str]:
    from rocklab.genesis.specimen import GENESIS_PRESETS

    rows = preset_comparison(doc)
    if not rows:
        return []
    lines = ["## 4b. Choosing the preset on all 38 runs, with TS from the paper's disk", "",
             "The cheap fidelity's 20 mm Brazilian disk reads TS high (section 5b), so TS is "
             "taken here from the paper's 40 mm disk (`reference_set.py run --fidelity paper "
             "--tests brazilian`, labels `*_paper_disk`); the other five responses are the "
             "cheap fidelity's full programme. Median offset, Spearman ρ in brackets; TS at "
             "the cheap fidelity for comparison.", "",
             "| g_i / R̄, disk | " + " | ".join(LABEL[r] for r in RESPONSES)
             + f" | TS, 20 mm disk | within {100 * TARGET:.0f} % | worst median |offset| | "
               "ANOVA sets as PFC2D's |",
             "|---|" + "---|" * (len(RESPONSES) + 4)]
    for r in rows:
        lines.append(f"| {r['gap']:g}, {r['disk_genesis']} | " + " | ".join(
            f"{pct(r['responses'][k]['median_offset'])} "
            f"({num(r['responses'][k]['spearman_rho'], 2)})" for k in RESPONSES)
            + f" | {pct(r['fast_ts']['median_offset'])} | {r['within_target']} of 6 | "
              f"{100 * r['worst']:.1f} % | {r['anova_same']} of 6 |")
    best = best_candidate(rows)
    preset = GENESIS_PRESETS["pfc5"]
    preset_gap = preset["installation_gap_ratio"]
    preset_disk = preset.get("disk_genesis", "vessel")
    same = best["gap"] == preset_gap and best["disk_genesis"] == preset_disk
    lines += ["", f"* The rule (`best_candidate`): the most responses within "
              f"{100 * TARGET:.0f} %, then the smallest worst. Best: g_i {best['gap']:g}, "
              f"{best['disk_genesis']} disk ({best['within_target']} of 6 within, worst "
              f"{100 * best['worst']:.1f} %). The `pfc5` preset is g_i {preset_gap:g}, "
              f"{preset_disk} disk"
              + ("." if same else
                 f": by this comparison g_i {best['gap']:g}, {best['disk_genesis']} disk is the "
                 "better preset.")]
    lines.append("")
    return lines


def ts_anatomy(label: str) -> dict | None:
    """Where the TS offset of the paper-disk run set ``label`` lives, from its raw runs: the
    offset's median on Table 5 and on Table 6, the ANOVA (the paper's, alpha 0.05) of
    log(rocklab/PFC2D) over Table 5's factors (a factor that changed the offset would show there),
    the ANOVA sets of log TS in each code, and the offset by level of the bond friction angle.
    Seeds are averaged per run. None without the raw file."""
    import pandas as pd

    from rocklab.analysis.anova import AnovaAnalysis, significant_factors
    from rocklab.study.design import PAPER_FACTORS

    raw = HERE / "reference_set" / label / "runs.jsonl"
    if not raw.exists():
        return None

    rows = [json.loads(x) for x in raw.read_text().splitlines() if x.strip()]
    ours = pd.DataFrame([{"id": r["id"], "ts": r["properties"]["tensile_strength_mpa"]}
                         for r in rows]).groupby("id")["ts"].mean()
    t = reference_set.reference_table().set_index("id").join(ours, how="inner")
    t = t[np.isfinite(t["TS_MPa"]) & np.isfinite(t["ts"])]
    t["ratio"] = t["ts"] / t["TS_MPa"]
    t5, t6 = t[t.index.str.startswith("t5:")], t[t.index.str.startswith("t6:")]
    out = {"label": label, "n_table5": int(len(t5)), "n_table6": int(len(t6)),
           "median_ratio_table5": float(t5["ratio"].median()),
           "median_ratio_table6": float(t6["ratio"].median()) if len(t6) else float("nan"),
           "phi_levels": {}}
    if len(t5) == 32:
        factors = list(PAPER_FACTORS)
        tab = t5[factors].reset_index(drop=True).assign(
            log_ratio=np.log(t5["ratio"].to_numpy()), log_ts_rocklab=np.log(t5["ts"].to_numpy()),
            log_ts_pfc=np.log(t5["TS_MPa"].to_numpy()))
        res = AnovaAnalysis().run(tab, AnovaAnalysis.Params(
            factors=factors, responses=["log_ratio", "log_ts_rocklab", "log_ts_pfc"]))
        ps = {f: v["p"] for f, v in res["responses"]["log_ratio"]["factors"].items()}
        low = min(ps, key=ps.get)
        out.update(log_ratio_min_p=float(ps[low]), log_ratio_min_p_factor=low,
                   log_ts_sets={"rocklab": sorted(significant_factors(res, "log_ts_rocklab")),
                                "pfc": sorted(significant_factors(res, "log_ts_pfc"))})
        out["phi_levels"] = {float(k): float(v) for k, v in
                             t5.groupby("phi_bond_deg")["ratio"].median().items()}
    # the bond tension at which the shear strength c - sigma tan(phi) vanishes, over sigma_c:
    # K_sigma / tan(phi) (Table 5: the smallest of its runs; Table 6: every step)
    zero = lambda d: (d["K_sigma"] / np.tan(np.radians(d["phi_bond_deg"]))).to_numpy(float)
    out["shear_zero_over_sigma_c_table5_min"] = float(zero(t5).min()) if len(t5) else float("nan")
    if len(t6):
        out["phi_table6"] = sorted({float(v) for v in t6["phi_bond_deg"]})
        out["shear_zero_over_sigma_c_table6"] = sorted({round(float(v), 3) for v in zero(t6)})
        out["pfc_ts_over_sigma_c"] = {"table5": float((t5["TS_MPa"] / t5["sigma_c_bond_MPa"]).median()),
                                      "table6": float((t6["TS_MPa"] / t6["sigma_c_bond_MPa"]).median())}
        out["rocklab_ts_over_sigma_c"] = {"table5": float((t5["ts"] / t5["sigma_c_bond_MPa"]).median()),
                                          "table6": float((t6["ts"] / t6["sigma_c_bond_MPa"]).median())}
    return out


#: paper-disk run sets whose disks were carved from a packed block (``disk_genesis: carved``),
#: each with the vessel-packed run set of the same genesis it is compared with
CARVED = {"servo_gap0.3_carved_paper_disk": "servo_gap0.3_paper_disk"}


def _carving_effect(carved: str, vessel: str) -> list[str]:
    """Per-run TS ratio carved / vessel-packed disk (same material, gap and seed), from the raw
    runs; empty without both."""
    paths = [HERE / "reference_set" / lb / "runs.jsonl" for lb in (carved, vessel)]
    if not all(p.exists() for p in paths):
        return []
    ts = [{(r["id"], r["seed"]): r["properties"]["tensile_strength_mpa"]
           for r in map(json.loads, p.read_text().splitlines())} for p in paths]
    keys = sorted(set(ts[0]) & set(ts[1]))
    if not keys:
        return []
    ratio = {k: ts[0][k] / ts[1][k] for k in keys}
    t5 = [v for k, v in ratio.items() if k[0].startswith("t5:")]
    t6 = [v for k, v in ratio.items() if k[0].startswith("t6:")]
    q = np.percentile(t5, [25, 50, 75]) if t5 else [float("nan")] * 3
    return [f"* **Carving the disk** (`disk_genesis: carved`: a square block of the same genesis "
            f"packed, the disks inside the circle kept; `{carved}`) against the vessel-packed "
            f"disk (`{vessel}`), run by run: TS carved / vessel median {q[1]:.2f} (quartiles "
            f"{q[0]:.2f}–{q[2]:.2f}) over Table 5's {len(t5)} runs, "
            + (f"{np.median(t6):.2f} over Table 6's {len(t6)}" if t6 else "no Table 6 run")
            + ". On Table 5 carving takes rocklab's TS part of the way to PFC2D's, not to it "
            "(table above); on Table 6 it changes little. A cut rim leaves disks with fewer than "
            "three bonds, which a vessel-packed rim does not (`tests/genesis`); that these are "
            "what breaks the carved disk earlier, these runs do not show."]


def section_ts(labels: list[str]) -> list[str]:
    rows = [a for a in (ts_anatomy(lb) for lb in labels) if a]
    if not rows:
        return []
    phis = sorted({k for a in rows for k in a["phi_levels"]})
    lines = ["## 4c. Where the TS offset lives (the paper's 40 mm disk)", "",
             "From the raw runs of the paper-disk run sets (`reference_set/*_paper_disk/"
             "runs.jsonl`, seeds averaged): the median ratio rocklab/PFC2D on Table 5 (the L32 "
             "design) and on Table 6 (the calibration steps); the smallest p of the paper's "
             "ANOVA (α 0.05) of log(rocklab/PFC2D) over Table 5's nine factors; the median "
             "ratio by level of the bond friction angle φ̄ on Table 5.", "",
             "| run set | ratio, Table 5 | ratio, Table 6 | smallest ANOVA p of the log ratio | "
             + " | ".join(f"φ̄ {v:g}°" for v in phis) + " |",
             "|---|---|---|---|" + "---|" * len(phis)]
    for a in rows:
        lines.append(f"| {a['label']} | {a['median_ratio_table5']:.2f} | "
                     f"{a['median_ratio_table6']:.2f} | "
                     + (f"{a['log_ratio_min_p']:.2f} ({a['log_ratio_min_p_factor']})"
                        if "log_ratio_min_p" in a else "—") + " | "
                     + " | ".join(f"{a['phi_levels'].get(v, float('nan')):.2f}" for v in phis)
                     + " |")
    full = [a for a in rows if "log_ts_sets" in a and "pfc_ts_over_sigma_c" in a]
    lines.append("")
    if full:
        extra = sorted({f for a in full for f in a["log_ts_sets"]["rocklab"]
                        if f not in a["log_ts_sets"]["pfc"]})
        pfc_set = ", ".join(full[0]["log_ts_sets"]["pfc"])
        # the vessel-packed disk of the largest gap (the preset's): carving is a variant of it
        a0 = [a for a in full if a["label"] not in CARVED][-1]
        phi6 = ", ".join(f"{v:g}°" for v in a0.get("phi_table6", []))
        zero6 = ", ".join(f"{v:.2f}" for v in a0["shear_zero_over_sigma_c_table6"])
        drops = ", ".join(f"{a['median_ratio_table5'] / a['median_ratio_table6']:.1f}" for a in full)
        pf, rl = a0["pfc_ts_over_sigma_c"], a0["rocklab_ts_over_sigma_c"]
        lines += [
            f"* **On Table 5 the offset is one factor.** No factor changes log(rocklab/PFC2D) "
            f"(smallest p {min(a['log_ratio_min_p'] for a in full):.2f} over the run sets): "
            "whatever the micro-parameters of the L32 design, rocklab's TS is PFC2D's times a "
            "constant that the gap sets. On the log scale PFC2D's TS depends on "
            f"{pfc_set}; rocklab's on these and on {', '.join(extra)} in some run sets, effects "
            "too small to show in the ratio (rocklab's TS is a 3-seed mean, PFC2D's one run, so "
            "rocklab's residual is smaller and its ANOVA finds smaller effects).",
            f"* **Table 6 is another regime.** Its steps have φ̄ {phi6}: a bond's shear strength "
            "c̄ − σ tan φ̄ vanishes at a bond tension of K_σ / tan φ̄ = "
            f"{zero6} σ̄_c, against at least {a0['shear_zero_over_sigma_c_table5_min']:.2f} σ̄_c "
            "over Table 5. From Table 5 to Table 6 the median TS / σ̄_c falls from "
            f"{pf['table5']:.3f} to {pf['table6']:.3f} in PFC2D and from {rl['table5']:.3f} to "
            f"{rl['table6']:.3f} in rocklab ({a0['label']}); the ratio rocklab/PFC2D drops by "
            f"a factor of {drops} (by run set). Within Table 5 it does not fall with φ̄ "
            "(columns above): the difference appears only where the shear criterion caps the "
            "bond tension far below σ̄_c, where rocklab's Brazilian bonds fail in shear "
            "(section 6) and PFC2D's TS falls less.",
            "* So two things separate the codes' TS, and neither is a micro-parameter's effect "
            "that rocklab gets wrong: a constant factor over the L32 design, set by the gap, and "
            "the φ̄ 85° regime of the calibration steps. Neither is explained by these runs.",
            *(x for c, v in CARVED.items() for x in _carving_effect(c, v)), ""]
    return lines


def section_search(gs, gap_mod, doc: dict) -> list[str]:
    lines = ["## 5a. The designed genesis search (cheap fidelity, 14 reference runs)", "",
             f"`genesis_search/report.md` ({doc['n_runs']} programmes through `rocklab study`, "
             f"{doc['wall_s'] / 3600:.1f} worker-hours). Median offset per option:", "",
             "| option | runs | " + " | ".join(LABEL[r] for r in RESPONSES) + " |",
             "|---|---|" + "---|" * len(RESPONSES)]
    for label, o in doc["options"].items():
        if o["procedure"] == "distribute":
            continue  # fell apart under load (below)
        cells = [pct(o["responses"].get(r, {}).get("median_offset")) for r in RESPONSES]
        tag = " (the search's own best)" if label == doc["best"] else ""
        lines.append(f"| {label}{tag} | {o['n']} | "
                     + " | ".join(cells) + " |")
    vs = doc["variance_share"]
    lines += ["", "* Share of the variance of log(rocklab/PFC2D) explained by the gap "
              "(sequential ANOVA, reference runs as blocks): "
              + ", ".join(f"{LABEL[r]} {100 * vs[r]['gap']['share']:.0f} %" for r in RESPONSES
                          if r in vs)
              + "; by the installation stress: at most "
              f"{100 * max(vs[r]['second']['share'] for r in vs):.0f} %."]
    dist = [o for o in doc["options"].values() if o["procedure"] == "distribute"]
    if dist:
        failed = sum(o["n_failed"] for o in dist)
        done = sum(o["n"] for o in dist)
        lines.append(f"* `distribute` (PFC 5 ball distribute without a servo stage): {done} "
                     f"programmes finished and {failed} failed; its specimens fall apart under "
                     "load (median UCS offset "
                     + ", ".join(pct(o["responses"]["ucs_mpa"]["median_offset"]) for o in dist)
                     + " by gap). It needs a servo stage after distributing.")
    ds = [o for o in doc["options"].values() if o["procedure"] == "distribute_servo"]
    if ds and all("procedure" in vs[r] for r in vs):
        lines.append(f"* `distribute_servo` (the same, then the vessel servoed to the installation "
                     f"stress: PFC 5 practice): its specimens hold ({sum(o['n'] for o in ds)} "
                     f"programmes, {sum(o['n_failed'] for o in ds)} failed), and at the same gap "
                     "it gives much the servo genesis's offsets (table above); the procedure "
                     "explains at most "
                     f"{100 * max(vs[r]['procedure']['share'] for r in vs):.0f} % of any "
                     "response's variance, after the gap.")
    # the fidelity check: step 6 at the cheap fidelity (this search) against the paper geometry
    res = gs.load_results()
    t66 = res[(res["reference"] == "t6:6") & (res["procedure"] == "servo")
              & (res["second_level"] == 0.1)]
    lines.append("")
    if len(t66):
        lines += ["## 5b. What the cheap fidelity gets wrong: step 6 at both fidelities", "",
                  "| g_i | TS cheap | TS paper geometry | ratio | ν cheap | ν paper geometry |",
                  "|---|---|---|---|---|---|"]
        paper = {r["gap_ratio"]: r for r in gap_mod.load_raw()}
        for _, row in t66.sort_values("installation_gap_ratio").iterrows():
            g = float(row["installation_gap_ratio"])
            p = paper.get(g)
            if p is None:
                continue
            lines.append(f"| {g:g} | {row['tensile_strength_mpa']:.2f} | "
                         f"{p['tensile_strength_mpa']:.2f} | "
                         f"{row['tensile_strength_mpa'] / p['tensile_strength_mpa']:.2f} | "
                         f"{row['poisson']:.3f} | {p['poisson']:.3f} |")
        lines += ["", "The 20 mm disk of the cheap fidelity reads TS high, so the screening's "
                  "TS offsets overstate the paper geometry's; ν is high at both.", ""]
    return lines


def _not_yet(measured_ds: bool) -> list[str]:
    docs = json.loads(L32.read_text()) if L32.exists() else {}
    todo = ([] if measured_ds else
            ["`distribute_servo` (PFC 5 ball distribute, then a servo stage) in the search"])
    for name, what in (("pfc5", "the L32 run with the preset at the paper's geometry"),
                       ("servo", "the L32 run with the current genesis")):
        d = docs.get(name)
        if not d or d["n_runs_done"] < d["n_runs_total"]:
            done = d["n_runs_done"] if d else 0
            todo.append(f"{what} (`validation/l32/{name}`, {done} of 32 runs)")
    return [f"* **Not yet measured:** {'; '.join(todo)}."] if todo else []


def section_why(gap_mod, pfc: dict, ref: dict, search: dict) -> list[str]:
    recs = sorted(gap_mod.load_raw(), key=lambda r: r["gap_ratio"])
    lines = ["## 6. What remains, and why", ""]
    mat = gap_mod.step6_material()
    phi, k_sigma, sigma_c = (mat["pb_friction_angle_deg"], mat["strength_ratio"],
                             mat["pb_tensile_mpa"])
    if recs:
        r0 = recs[0]
        uc = r0["ucs_cracks"]
        lines.append(
            f"* **ν and TS of step 6.** Step 6's φ̄ is {phi:g}° and c̄ = K_σ σ̄_c; a bond's "
            "shear strength c̄ − σ tan φ̄ vanishes at a bond tension of c̄ / tan φ̄, "
            f"{k_sigma * sigma_c / np.tan(np.radians(phi)):.1f} MPa for step 6 (σ̄_c "
            f"{sigma_c:g} MPa, K_σ {k_sigma:g}), far below σ̄_c. So the bonds that carry "
            "tension fail in shear long before their tensile strength: at g_i "
            f"{r0['gap_ratio']:g} the UCS test broke {uc['shear']:.0f} bonds in shear and "
            f"{uc['tensile']:.0f} in tension, the Brazilian "
            f"{r0['brazilian_cracks']['shear']:.0f} and {r0['brazilian_cracks']['tensile']:.0f}. "
            "The cracks before half the peak dilate the specimen, and that is what raises ν: "
            "read before they start, at 10 % of the peak, ν is near PFC2D's (section 1). PFC2D "
            "documents the same criterion (`pbShearStrength`, which "
            "`rocklab.contact.parallel_bond` implements), so either its specimens load their bonds "
            "differently (more contacts per particle, less bond tension; the paper does not "
            "describe them) or PFC 5.0 does not apply the criterion as documented. These runs "
            "cannot tell which.")
    measured_ds = any(o["procedure"] == "distribute_servo" for o in search["options"].values())
    lines += [
        "* **The gap trades UCS and E against ν and TS's place.** A larger g_i bonds more pairs "
        "(section 1): UCS and E approach PFC2D's, ν stays high or rises. No single gap brings "
        "all of UCS, TS, E and ν of step 6 within 10 % (sections 1 and 2).",
        *_over_38(ref),
        *_not_yet(measured_ds),
        "",
        "Consequence for users: micro-parameters calibrated in PFC do not transfer to rocklab "
        "as they are; calibrate in rocklab (`rocklab calibrate`, `validation/calibration/`), or "
        "start from the `pfc5` preset and expect the offsets above.",
        ""]
    return lines


def _over_38(ref: dict) -> list[str]:
    """The 38-run summary of the preset (section 4b's best) against the current genesis."""
    from rocklab.genesis.specimen import GENESIS_PRESETS

    preset = GENESIS_PRESETS["pfc5"]
    gap, disk = preset["installation_gap_ratio"], preset.get("disk_genesis", "vessel")
    p, c = candidate_row(ref, gap, disk), candidate_row(ref, 0.001, "vessel")
    if p is None or c is None:
        return []
    ok = [LABEL[k] for k in RESPONSES if abs(p["responses"][k]["median_offset"]) <= TARGET]
    rest = [f"{LABEL[k]} {pct(p['responses'][k]['median_offset'])}" for k in RESPONSES
            if abs(p["responses"][k]["median_offset"]) > TARGET]
    same = [LABEL[k] for k, v in ref[p["fast"]]["anova"].items() if v["same"]]
    return [f"* **Over the 38 runs** (section 4b) the pfc5 preset (g_i {gap:g}, {disk} disk) "
            f"brings the median offsets of {', '.join(ok)} within {100 * TARGET:.0f} % (the "
            f"current genesis: {c['within_target']} of 6) and reproduces the paper's ANOVA sets "
            f"of {', '.join(same)}; it leaves {', '.join(rest)}. No installation gap brings TS "
            "near PFC2D's: rocklab's TS rises with the gap while PFC2D's follows the bond "
            "tensile strength alone (section 4); the carved disk takes part of the gap's excess "
            "away (section 4c), so UCS/TS stays below PFC2D's."]


def render() -> str:
    pfc = installation_gap.pfc_step6()
    ref = json.loads((HERE / "reference_set" / "report.json").read_text())
    search = json.loads((HERE / "genesis_search" / "report.json").read_text())
    lines = ["# rocklab's engine against the paper's PFC2D results (same micro-parameters)", "",
             "Rendered by `python validation/paper/engine_vs_pfc.py` from the committed raw "
             "files each section names (`rocklab validate all` re-renders and compares it). "
             "The laws themselves agree with closed forms and with YADE on identical specimens "
             "(`validation/yade/ci/results.md`); the differences below come from the "
             "specimens and how they load their bonds.", ""]
    lines += section_gap(installation_gap, pfc)
    lines += section_programme(pfc)
    lines += section_l32()
    lines += section_reference(ref)
    lines += section_preset(ref)
    lines += section_ts([disk for _, disk, _, g in PRESET_CANDIDATES if g == "vessel"]
                        + list(CARVED))
    lines += section_search(genesis_search, installation_gap, search)
    lines += section_why(installation_gap, pfc, ref, search)
    return "\n".join(lines).rstrip() + "\n"


def main() -> None:
    publish(OUT, render())


if __name__ == "__main__":
    main()
