"""A designed search over specimen genesis options against the PFC reference set (issue 13).

Which way of making a specimen makes rocklab's parallel-bonded rock behave like the paper's
PFC2D rock, given the same micro-parameters? The design crosses the genesis options with
reference runs of the paper (Dang et al. 2021 Tables 5 and 6, `reference_set.py`):

- ``procedure``: ``servo`` (radius expansion, then the vessel servoed to the installation
  stress; Potyondy & Cundall 2004, fistPkg), ``distribute`` (PFC 5 ``ball distribute`` at the
  porosity, overlaps allowed, relaxed in the fixed vessel) or ``distribute_servo`` (the same,
  then the vessel servoed to the installation stress: PFC 5 practice). Categorical, so one
  study each; ``distribute_servo`` at g_i 0.1 and 0.3 only (``PROCEDURE_GAPS``);
- ``installation_gap_ratio`` g_i / mean radius: 0.001, 0.1, 0.3, 0.5 (PFC's ``contact method
  bond gap``);
- ``installation_stress_mpa`` (servo: the locked-in isotropic stress, 0.1 or 1 MPa) or
  ``porosity`` (distribute: the target porosity of the overlapping placement; only the paper's
  0.16 was run, for lack of CPU time, so the distribute study is the gap alone);
- the reference runs: Table 6's six calibration steps and eight Table 5 runs picked evenly over
  the rank of PFC's UCS (screening; the best option is then run on all 38 by `reference_set.py`).

That is a full factorial 4 x 2 (servo) and 4 x 1 (distribute), crossed with 14 reference runs:
112 + 56 runs, each the paper's programme (UCS, Brazilian, triaxial 5/10/20 MPa) at the cheap
fidelity (``fast``: 16 x 32 mm rectangle, 20 mm disk, the paper's particle sizes). The studies
run through the project's own study runner (``rocklab study run``, table designs with factors
mapped to ``specimens.<field>``), resumable.

    python -m validation.paper.genesis_search plan        # writes genesis_search/<procedure>/
    rocklab study run validation/paper/genesis_search/servo/study.yaml \\
        --out validation/paper/genesis_search/servo/study --workers 2 --quiet
    rocklab study run validation/paper/genesis_search/distribute/study.yaml \\
        --out validation/paper/genesis_search/distribute/study --workers 2 --quiet
    rocklab study run validation/paper/genesis_search/distribute_servo/study.yaml \\
        --out validation/paper/genesis_search/distribute_servo/study --workers 2 --quiet
    python -m validation.paper.genesis_search analyse     # report.md / report.json

``analyse`` reads the studies' ``runs/*.json`` (raw: every property, each test's whole summary,
provenance with the commit) and writes, per genesis option, the median offset rocklab/PFC2D - 1
of every response and its Spearman rho over the reference runs; the share of the variance of
each response's log offset that each genesis factor explains (sequential ANOVA of
log(rocklab/PFC) on the genesis factors with the reference run as a block, statsmodels); and,
for the measurement hypotheses, the offsets of the other readings of E (tangent, secant to the
peak) and nu (side gauges, tangent) from the same UCS tests. The best option is the one with the
smallest worst median |offset| over the six responses.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from validation.paper import reference_set as rs

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUT = HERE / "genesis_search"
GAPS = (0.001, 0.1, 0.3, 0.5)
#: procedure -> (its second genesis factor, levels)
SECOND = {"servo": ("installation_stress_mpa", (0.1, 1.0)),
          "distribute": ("porosity", (0.16,)),  # one level: the CPU of this session (below)
          "distribute_servo": ("installation_stress_mpa", (0.1,))}
#: gaps per procedure where not GAPS: distribute_servo came later, with less CPU time; its two
#: gaps are the ones the servo procedure showed to matter
PROCEDURE_GAPS = {"distribute_servo": (0.1, 0.3)}
N_TABLE5 = 8
FIDELITY = "fast"
#: other readings of the UCS test (its summary keys) -> the paper's column they estimate
READINGS = {"tangent_young_gpa": "E_GPa", "secant_young_gpa": "E_GPa",
            "poisson_gauges": "nu", "tangent_poisson": "nu"}


def screening_runs(table: pd.DataFrame) -> list[str]:
    """Table 6's six steps and N_TABLE5 Table 5 runs evenly spaced in the rank of PFC's UCS."""
    t5 = table[table["id"].str.startswith("t5:")].sort_values(["UCS_MPa", "id"])
    picks = np.linspace(0, len(t5) - 1, N_TABLE5).round().astype(int)
    return [f"t6:{k}" for k in range(1, 7)] + list(t5["id"].iloc[picks])


def _base_spec(procedure: str) -> dict:
    from rocklab.programme import fidelity

    f = fidelity(FIDELITY)
    common = {"r_min_mm": 0.3, "r_ratio": 1.66, "density_kg_m3": 2950, "seed": 1,
              "genesis": procedure}
    return {"schema_version": 1, "name": f"genesis-search-{procedure}",
            "description": f"the paper's programme at {FIDELITY} fidelity, genesis {procedure}",
            "specimens": {"rect": {"shape": "rectangle", "length_mm": f.rect_length_mm,
                                   "width_mm": f.rect_width_mm, **common},
                          "disk": {"shape": "disk", "diameter_mm": f.disk_diameter_mm,
                                   **common}},
            # Table 6 step 6; every design point overrides all nine parameters
            "material": {"model": "parallel_bond", "emod_gpa": 17.5, "kratio": 2.1,
                         "pb_emod_gpa": 10.5, "pb_kratio": 2.1, "pb_tensile_mpa": 85.0,
                         "strength_ratio": 0.8, "friction": 0.5,
                         "pb_friction_angle_deg": 85.0, "pb_radius_multiplier": 1.3},
            "tests": [{"test": "ucs", "specimen": "rect"},
                      {"test": "brazilian", "specimen": "disk"},
                      {"test": "triaxial", "specimen": "rect", "confining_mpa": [5, 10, 20]}],
            "run": {"damping": 0.7, "seed": 1}}


def design_table(procedure: str) -> pd.DataFrame:
    """The design points of one procedure: genesis options x screening runs (``reference``
    names the reference run; it is not a factor)."""
    table = rs.reference_table().set_index("id")
    mapping = rs.parameter_mapping()
    second, levels = SECOND[procedure]
    rows = []
    for gap in PROCEDURE_GAPS.get(procedure, GAPS):
        for level in levels:
            for rid in screening_runs(table.reset_index()):
                row = {"reference": rid, "installation_gap_ratio": gap, second: level}
                row.update({sym: float(table.loc[rid, sym]) for sym in mapping})
                rows.append(row)
    return pd.DataFrame(rows)


def plan(args) -> None:
    from ruamel.yaml import YAML

    mapping = rs.parameter_mapping()
    yaml = YAML()
    yaml.default_flow_style = None
    for procedure, (second, _) in SECOND.items():
        folder = OUT / procedure
        folder.mkdir(parents=True, exist_ok=True)
        design = design_table(procedure)
        design.to_csv(folder / "design.csv", index=False)
        with (folder / "base.yaml").open("w") as fh:
            yaml.dump(_base_spec(procedure), fh)
        study = {"schema_version": 1, "name": f"genesis-search-{procedure}",
                 "description": "genesis options x PFC reference runs (validation/paper/"
                                "genesis_search.py)",
                 "base_spec": "base.yaml",
                 "design": {"kind": "table", "csv": "design.csv",
                            "factors": [c for c in design.columns if c != "reference"]},
                 "mapping": {**mapping,
                             "installation_gap_ratio": "specimens.installation_gap_ratio",
                             second: f"specimens.{second}"},
                 "replicates": 1,
                 "responses": list(rs.RESPONSES),
                 "options": {"retries": 1, "hdf5": False}}
        with (folder / "study.yaml").open("w") as fh:
            yaml.dump(study, fh)
        print(f"{folder.relative_to(ROOT)}: {len(design)} design points")


def load_results() -> pd.DataFrame:
    """One row per finished run: procedure, genesis factors, reference id, every response,
    the other readings of the UCS test, the commit and the CPU-independent wall time."""
    out = []
    for procedure, (second, _) in SECOND.items():
        folder = OUT / procedure
        runs = folder / "study" / "runs"
        if not runs.is_dir():
            continue
        design = pd.read_csv(folder / "design.csv")
        records = [json.loads(p.read_text()) for p in sorted(runs.glob("*.json"))]
        # the study's workers load rocklab once, when the study starts: its first run's commit
        starts = sorted((r.get("provenance") or {}).get("started") or "~" for r in records)
        study_commit = _commit_of({"started": starts[0]} if starts and starts[0] != "~" else {})
        for rec in records:
            point = design.iloc[int(rec["design_row"]) - 1]
            ucs = next((t.get("summary") or {} for t in rec.get("tests", [])
                        if t["test"] == "ucs"), {})
            row = {"procedure": procedure, "reference": point["reference"],
                   "status": rec.get("status"), "error": rec.get("error"),
                   "installation_gap_ratio": float(point["installation_gap_ratio"]),
                   "second_factor": second, "second_level": float(point[second]),
                   **{k: rec["responses"].get(k) for k in rec["responses"]},
                   **{k: ucs.get(k) for k in READINGS},
                   "wall_s": rec.get("wall_s"),
                   "commit": (_commit_of(rec["provenance"])
                              if (rec.get("provenance") or {}).get("rocklab_commit")
                              else study_commit)}
            out.append(row)
    return pd.DataFrame(out)


def _commit_of(prov: dict) -> str:
    """The commit a run's numbers came from: its provenance's ``rocklab_commit``, or for runs
    made before provenance carried it, the checkout's HEAD at ``started`` (``git log
    --before``; marked "inferred")."""
    import subprocess

    if prov.get("rocklab_commit"):
        return prov["rocklab_commit"][:7] + (" (dirty)" if prov.get("rocklab_dirty") else "")
    started = prov.get("started")
    if not started:
        return "unknown"
    out = subprocess.run(["git", "log", "-1", "--format=%h", f"--before={started}"], cwd=ROOT,
                         capture_output=True, text=True).stdout.strip()
    return f"{out} (inferred: HEAD when the study started)" if out else "unknown"


def option_label(procedure: str, gap: float, second: str, level: float) -> str:
    short = {"installation_stress_mpa": "sigma0=", "porosity": "n="}[second]
    return f"{procedure} g={gap:g} {short}{level:g}"


def summarize(results: pd.DataFrame, table: pd.DataFrame) -> dict:
    """Per option: median offset, median |offset|, Spearman rho per response; the variance
    shares of the genesis factors; the measurement readings; the best option."""
    ref = table.set_index("id")
    doc = {"n_runs": int(len(results)), "options": {}, "variance_share": {}}
    keys = ["procedure", "installation_gap_ratio", "second_factor", "second_level"]
    n_planned = len(screening_runs(table))  # an option is complete when all of them ran
    long = []
    for opt, every in results.groupby(keys, sort=True):
        label = option_label(*opt)
        grp = every[every["status"] == "ok"]
        failed = every[every["status"] != "ok"]
        # why runs failed, by message without its numbers (e.g. the stresses reached)
        reasons: dict[str, int] = {}
        for err in failed["error"].fillna("unknown"):
            key = str(err).split(" (")[0][:120]
            reasons[key] = reasons.get(key, 0) + 1
        pfc = ref.loc[grp["reference"]]
        entry = {"procedure": opt[0], "installation_gap_ratio": opt[1], opt[2]: opt[3],
                 "n": int(len(grp)), "n_failed": int(len(failed)), "failures": reasons,
                 "responses": {}, "readings": {}}
        for key, col in rs.RESPONSES.items():
            a, b = grp[key].to_numpy(float), pfc[col].to_numpy(float)
            ok = np.isfinite(a) & np.isfinite(b) & (a > 0) & (b > 0)
            if ok.sum() == 0:
                continue
            entry["responses"][key] = rs.offset_stats(a[ok], b[ok])
            for rid, v in zip(np.asarray(grp["reference"])[ok], np.log(a[ok] / b[ok])):
                long.append({"response": key, "log_offset": float(v), "reference": rid,
                             "option": label, "procedure": opt[0], "gap": f"{opt[1]:g}",
                             # which of the procedure's two levels of its second factor
                             "level": "ab"[SECOND[opt[0]][1].index(opt[3])]})
        for key, col in READINGS.items():
            a, b = grp[key].to_numpy(float), pfc[col].to_numpy(float)
            ok = np.isfinite(a) & np.isfinite(b)
            if ok.sum() >= 3:
                entry["readings"][key] = {"compared_with": col, **rs.offset_stats(a[ok], b[ok])}
        # an option is judged only where every run finished and every response was measured
        complete = (entry["n_failed"] == 0 and entry["n"] == n_planned
                    and len(entry["responses"]) == len(rs.RESPONSES))
        entry["worst_median_abs_offset"] = (max(r["median_abs_offset"]
                                                for r in entry["responses"].values())
                                            if complete else None)
        doc["options"][label] = entry
    judged = [k for k, e in doc["options"].items() if e["worst_median_abs_offset"] is not None]
    if judged:
        doc["best"] = min(judged, key=lambda k: doc["options"][k]["worst_median_abs_offset"])
    # the variance shares only over options that were judged (a broken option's offsets are
    # not a genesis effect to apportion)
    doc["variance_share"] = _variance_shares(pd.DataFrame([r for r in long
                                                           if r["option"] in judged]))
    doc["commits"] = sorted({c for c in results["commit"].dropna()})
    doc["wall_s"] = float(results["wall_s"].sum())
    return doc


def _variance_shares(long: pd.DataFrame) -> dict:
    """Per response: the share of the total sum of squares of log(rocklab/PFC) that each
    genesis factor explains, its p-value, and the share left to the reference runs (a block)
    and the residual. Sequential (type-I) sums of squares in the order reference, gap,
    procedure, second: the gap first, because not every procedure ran every gap
    (``PROCEDURE_GAPS``), so a procedure's share is what it explains beyond the gaps it ran;
    the second factor means a different thing in each procedure (installation stress,
    porosity), so it is nested in the procedure and only its part within a procedure is
    counted for it."""
    import statsmodels.formula.api as smf
    from scipy.stats import f as f_dist
    from statsmodels.stats.anova import anova_lm

    out = {}
    if long.empty:
        return out
    for key, d in long.groupby("response"):
        terms = []
        if d["gap"].nunique() > 1:
            terms.append("C(gap)")
        if d["procedure"].nunique() > 1:
            terms.append("C(procedure)")
        # nested: within each procedure that ran both levels of its second factor, an
        # indicator of the second level (a procedure with one level adds no column)
        d = d.copy()
        nested = []
        for proc, g in d.groupby("procedure"):
            if g["level"].nunique() > 1:
                col = f"second_{proc}"
                d[col] = ((d["procedure"] == proc) & (d["level"] == "b")).astype(float)
                nested.append(col)
        formula = "log_offset ~ " + " + ".join(["C(reference)", *terms, *nested])
        fit = smf.ols(formula, data=d).fit()
        table = anova_lm(fit, typ=1)
        total = float(((d["log_offset"] - d["log_offset"].mean()) ** 2).sum())
        names = {"C(reference)": "reference", "C(procedure)": "procedure", "C(gap)": "gap",
                 "Residual": "Residual", **{c: "second" for c in nested}}
        entry: dict = {}
        for name, row in table.iterrows():
            e = entry.setdefault(names[name], {"share": 0.0, "df": 0.0})
            e["share"] += float(row["sum_sq"] / total)
            e["df"] += float(row["df"])
        resid_ms = float(table.loc["Residual", "sum_sq"] / table.loc["Residual", "df"])
        for name, e in entry.items():
            if name == "Residual" or resid_ms <= 0:
                e["p"] = None
            else:  # the term's F against the residual, its columns pooled
                F = e["share"] * total / e["df"] / resid_ms
                e["p"] = float(f_dist.sf(F, e["df"], float(table.loc["Residual", "df"])))
        out[key] = entry
    return out


def analyse(args) -> None:
    table = rs.reference_table()
    results = load_results()
    if results.empty:
        raise SystemExit(f"no finished runs under {OUT.relative_to(ROOT)}/*/study: run the "
                         f"studies first (see the module docstring)")
    doc = summarize(results, table)
    (OUT / "report.json").write_text(json.dumps(doc, indent=2) + "\n")
    (OUT / "report.md").write_text(render(doc) + "\n")
    print(render(doc))


def render(doc: dict) -> str:
    short = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
             "friction_angle_deg": "θ", "cohesion_mpa": "C"}
    lines = ["# Genesis options against the PFC2D reference runs (designed search)", "",
             "Regenerated by `python validation/paper/genesis_search.py analyse` from the "
             "studies' raw run files (`genesis_search/<procedure>/study/runs/`). Offset = "
             "rocklab / PFC2D − 1 per reference run (Dang et al. 2021 Tables 5 and 6), at "
             f"{FIDELITY} fidelity, packing seed 1; median over the runs, and in brackets the "
             "Spearman ρ of rocklab's values against PFC2D's.", "",
             f"{doc['n_runs']} runs, {doc['wall_s'] / 3600:.2f} worker-hours; commit(s) "
             f"{', '.join(doc['commits']) or 'unknown'}.", "",
             "| option | runs ok / failed | " + " | ".join(short.values()) +
             " | worst median abs |", "|---|---|" + "---|" * len(short) + "---|"]
    for label, e in doc["options"].items():
        cells = []
        for k in short:
            r = e["responses"].get(k)
            cells.append("—" if r is None else f"{100 * r['median_offset']:+.0f} % "
                                               f"({r['spearman_rho']:.2f})")
        mark = " **best**" if label == doc.get("best") else ""
        worst = e["worst_median_abs_offset"]
        lines.append(f"| {label}{mark} | {e['n']} / {e['n_failed']} | " + " | ".join(cells) +
                     f" | {'not judged' if worst is None else f'{100 * worst:.0f} %'} |")
    failures = {label: e["failures"] for label, e in doc["options"].items() if e["failures"]}
    if failures:
        lines += ["", "Failed runs, by reason (an option with any failed run, or a response "
                  "never measured, is not judged):", ""]
        for label, reasons in failures.items():
            lines.append(f"- {label}: " + "; ".join(f"{n} × {why}" for why, n in reasons.items()))
    lines += ["", "Share of the variance of log(rocklab/PFC2D) explained by each genesis "
              "factor (sequential ANOVA, the reference run as a block, the second factor nested in the procedure; p in brackets):", "",
              "| response | " + " | ".join(["procedure", "gap", "second", "reference",
                                             "residual"]) + " |", "|---|" + "---|" * 5]
    for key, shares in doc["variance_share"].items():
        cells = []
        for term in ("procedure", "gap", "second", "reference", "Residual"):
            s = shares.get(term)
            if s is None:
                cells.append("—")
            elif s["p"] is None:
                cells.append(f"{100 * s['share']:.0f} %")
            else:
                cells.append(f"{100 * s['share']:.0f} % ({s['p']:.2g})")
        lines.append(f"| {short.get(key, key)} | " + " | ".join(cells) + " |")
    best = doc.get("best")
    if best:
        e = doc["options"][best]
        lines += ["", f"Other readings of E and ν from the same UCS tests, option {best} "
                  "(the reported E is the secant from the origin at 50 % of the peak, ν the "
                  "measurement circle's):", "",
                  "| reading | compared with | median offset | median abs | Spearman ρ |",
                  "|---|---|---|---|---|"]
        for key, r in e["readings"].items():
            lines.append(f"| {key} | {r['compared_with']} | {100 * r['median_offset']:+.1f} % "
                         f"| {100 * r['median_abs_offset']:.1f} % | {r['spearman_rho']:.2f} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("plan", help="write the two studies (design.csv, base.yaml, study.yaml)")
    sub.add_parser("analyse", help="report.md / report.json from the studies' runs")
    args = ap.parse_args(argv)
    {"plan": plan, "analyse": analyse}[args.cmd](args)


if __name__ == "__main__":
    main()
