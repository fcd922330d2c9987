"""The PFC reference set: the paper's 38 published PFC2D runs, run with rocklab under a chosen
specimen genesis, and the offsets per response (issue 13).

The 38 runs with full micro-parameters are Dang et al. 2021 Table 5 (the L32 design, runs
t5:1-32) and Table 6 (the six calibration steps, t6:1-6; steps 2 and 3 lack some responses).
Their PFC2D responses are the paper's; the micro-parameter names map onto the parallel bond's
fields by ``specs/study_l32_paper.yaml`` (``mapping``).

    python -m validation.paper.reference_set run --label gap0.001 --fidelity fast \\
        --runs t6:1-6,t5:1-32 --genesis installation_gap_ratio=0.001
    python -m validation.paper.reference_set report        # every label found

``run`` appends one JSON line per finished run to ``reference_set/<label>/runs.jsonl`` (raw:
micro-parameters, genesis, every property, UCS failure, CPU and wall seconds, the commit), and
skips runs already there, so an interrupted run resumes. ``report`` writes
``reference_set/report.md`` and ``report.json``: per label and response the median offset
(rocklab/PFC - 1), its interquartile range, the Spearman rho over the runs, and UCS/TS.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUT = HERE / "reference_set"
#: data-set key -> the paper's column (Tables 5 and 6 share them)
RESPONSES = {"ucs_mpa": "UCS_MPa", "tensile_strength_mpa": "TS_MPa", "young_gpa": "E_GPa",
             "poisson": "nu", "friction_angle_deg": "theta_deg", "cohesion_mpa": "C_MPa"}


def reference_table() -> pd.DataFrame:
    """The 38 runs: ``id`` (t5:k, t6:k), the paper's micro-parameters (Table 5/6 columns) and
    PFC2D responses (NaN where the paper gives none)."""
    from rocklab.data.reference import paper_table

    t5 = paper_table("table5").rename(columns={"run": "k"})
    t5.insert(0, "id", [f"t5:{k}" for k in t5["k"]])
    t6 = paper_table("table6").rename(columns={"step": "k"})
    t6.insert(0, "id", [f"t6:{k}" for k in t6["k"]])
    return pd.concat([t6, t5], ignore_index=True)


def parameter_mapping() -> dict[str, str]:
    """Paper symbol -> ParallelBondParams field, from the L32 study spec."""
    from rocklab.spec.loader import load_yaml

    data, _ = load_yaml(ROOT / "specs" / "study_l32_paper.yaml")
    return dict(data["mapping"])


def material_params(row: pd.Series, mapping: dict[str, str]) -> dict[str, float]:
    return {field: float(row[symbol]) for symbol, field in mapping.items()}


def select(table: pd.DataFrame, runs: str) -> pd.DataFrame:
    """Rows named by ``runs``: comma-separated ``t5:1-32``, ``t6:4`` or ``all``."""
    if runs == "all":
        return table
    wanted = []
    for part in runs.split(","):
        tab, _, rng = part.strip().partition(":")
        lo, _, hi = rng.partition("-")
        for k in range(int(lo), int(hi or lo) + 1):
            wanted.append(f"{tab}:{k}")
    missing = sorted(set(wanted) - set(table["id"]))
    if missing:
        raise SystemExit(f"--runs: no such runs {', '.join(missing)} (t5:1-32, t6:1-6)")
    return table.set_index("id").loc[wanted].reset_index()


def parse_genesis(items: list[str]) -> dict[str, float]:
    """``installation_gap_ratio=0.5`` ... -> dict, checked against SpecimenSpec."""
    from rocklab.genesis.specimen import GENESIS_FIELDS, SpecimenSpec

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in GENESIS_FIELDS:
            raise SystemExit(f"--genesis: {item!r}: expected KEY=VALUE with KEY one of "
                             f"{', '.join(GENESIS_FIELDS)}")
        out[key] = value if key in ("genesis", "disk_genesis") else float(value)
    SpecimenSpec(shape="disk", diameter_mm=20.0, **out)  # the spec's own bounds
    return out


#: the paper's programme; ``run --tests brazilian`` runs a subset (e.g. TS on the paper's disk)
ALL_TESTS = ("ucs", "brazilian", "triaxial")


def _one(run_id: str, params: dict, seed: int, fidelity: str, genesis: dict,
         tests: tuple[str, ...] = ALL_TESTS) -> dict:
    from rocklab.programme import Programme, run_programme

    cpu0 = time.process_time()
    out = run_programme(Programme(tests=tuple(tests)).spec_data(
        "parallel_bond", params, seed, fidelity, genesis or None))
    return {"id": run_id, "seed": seed, "fidelity": fidelity, "genesis": genesis,
            "tests": list(tests),
            "params": params, "properties": out["properties"],
            "ucs_failure": out.get("ucs_failure", {}), "ucs_measures": out.get("ucs_measures", {}),
            "n_tests": out["n_tests"],
            "wall_s": out["wall_s"], "cpu_s": time.process_time() - cpu0}


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run(args) -> None:
    genesis = parse_genesis(args.genesis)
    tests = tuple(t.strip() for t in args.tests.split(",") if t.strip())
    if not tests or any(t not in ALL_TESTS for t in tests):
        raise SystemExit(f"--tests: a comma-separated subset of {','.join(ALL_TESTS)} "
                         f"(got {args.tests!r})")
    table = select(reference_table(), args.runs)
    mapping = parameter_mapping()
    folder = OUT / args.label
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "runs.jsonl"
    done = set()
    if path.exists():
        for line in path.read_text().splitlines():
            rec = json.loads(line)
            if rec["genesis"] != genesis or rec["fidelity"] != args.fidelity or \
                    rec.get("tests", list(ALL_TESTS)) != list(tests):
                raise SystemExit(f"{path}: holds runs of another genesis, fidelity or test "
                                 f"set ({rec['genesis']}, {rec['fidelity']}, "
                                 f"{rec.get('tests', list(ALL_TESTS))}); use another --label")
            done.add((rec["id"], rec["seed"]))
    todo = [(r["id"], material_params(r, mapping), s) for _, r in table.iterrows()
            for s in args.seeds if (r["id"], s) not in done]
    print(f"{len(todo)} runs to do ({len(done)} already in {path.relative_to(ROOT)})", flush=True)
    commit = _commit()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = [pool.submit(_one, rid, p, s, args.fidelity, genesis, tests)
                   for rid, p, s in todo]
        for fut in futures:
            rec = fut.result()
            rec["commit"] = commit
            with path.open("a") as f:  # one line per finished run: resumable
                f.write(json.dumps(rec) + "\n")
            p = rec["properties"]
            print(f"{rec['id']} seed {rec['seed']}: "
                  + " ".join(f"{k} {v:.3g}" for k, v in p.items() if not k.startswith("sigma1"))
                  + f" ({rec['cpu_s']:.0f} s CPU)", flush=True)


def offset_stats(ours: np.ndarray, pfc: np.ndarray) -> dict:
    """The offsets rocklab/PFC2D - 1 of paired values (already filtered to the pairs that count):
    their number, median, median magnitude, and the Spearman rho of the values (NaN below 3
    pairs; the medians NaN without any)."""
    rel = ours / pfc - 1.0
    return {"n": int(len(rel)),
            "median_offset": float(np.median(rel)) if len(rel) else math.nan,
            "median_abs_offset": float(np.median(np.abs(rel))) if len(rel) else math.nan,
            "spearman_rho": float(spearmanr(ours, pfc)[0]) if len(rel) >= 3 else math.nan}


def offsets(records: list[dict], table: pd.DataFrame) -> dict:
    """Per response: median offset rocklab/PFC - 1, IQR, Spearman rho, n; and UCS/TS ranges."""
    from rocklab.mechanics import envelope_intercept_ratio

    rows = pd.DataFrame([{"id": r["id"], **r["properties"]} for r in records])
    ours = rows.groupby("id").mean(numeric_only=True)  # seeds averaged
    merged = table.set_index("id").join(ours, how="inner")  # no column names shared
    doc: dict = {"n_runs": int(len(merged)), "runs": sorted(merged.index),
                 "cpu_s": float(sum(r["cpu_s"] for r in records)),
                 "n_tests": int(sum(r["n_tests"] for r in records)), "responses": {}}
    for key, col in RESPONSES.items():
        if key not in merged:  # a run set of some tests only (run --tests)
            continue
        a, b = merged[key].to_numpy(float), merged[col].to_numpy(float)
        ok = np.isfinite(a) & np.isfinite(b)
        rel = a[ok] / b[ok] - 1.0
        doc["responses"][key] = {
            **offset_stats(a[ok], b[ok]),
            "iqr": [float(np.percentile(rel, 25)), float(np.percentile(rel, 75))]
            if ok.any() else [math.nan, math.nan]}
    doc["measures"] = _measure_offsets(records, merged)
    doc["anova"] = _anova_sets(merged)
    pairs = []
    if {"ucs_mpa", "tensile_strength_mpa"} <= set(merged):
        pairs.append(("ucs_over_ts", merged["ucs_mpa"] / merged["tensile_strength_mpa"],
                      merged["UCS_MPa"] / merged["TS_MPa"]))
    if {"ucs_mpa", "friction_angle_deg", "cohesion_mpa"} <= set(merged):
        pairs.append(("intercept_ratio",
                      envelope_intercept_ratio(merged["ucs_mpa"], merged["friction_angle_deg"],
                                               merged["cohesion_mpa"]),
                      envelope_intercept_ratio(merged["UCS_MPa"], merged["theta_deg"],
                                               merged["C_MPa"])))
    for name, ours_v, pfc_v in pairs:
        ov, pv = np.asarray(ours_v, float), np.asarray(pfc_v, float)
        doc[name] = {"rocklab": [float(np.nanmin(ov)), float(np.nanmedian(ov)),
                                 float(np.nanmax(ov))],
                     "pfc": [float(np.nanmin(pv)), float(np.nanmedian(pv)), float(np.nanmax(pv))]}
    return doc


#: other ways of reading E and nu from the same UCS test (a seed record's ``ucs_measures``, rocklab.programme.seed_record) -> the
#: paper's column they are compared with; the paper measures both at 50 % of the peak (eqs. 2-3)
MEASURES = {"tangent_young_gpa": "E_GPa", "secant_young_gpa": "E_GPa",
            "poisson_gauges": "nu", "tangent_poisson": "nu", "poisson_circle": "nu"}


def _measure_offsets(records: list[dict], merged: pd.DataFrame) -> dict:
    """Median offset and Spearman rho of each alternative reading of E and nu against PFC's."""
    rows = [{"id": r["id"], **r["ucs_measures"]} for r in records if r.get("ucs_measures")]
    if not rows:
        return {}
    alt = pd.DataFrame(rows).groupby("id").mean(numeric_only=True)
    both = merged.join(alt, how="inner")  # the readings share no column with merged
    out = {}
    for key, col in MEASURES.items():
        if key not in both:
            continue
        a, b = both[key].to_numpy(float), both[col].to_numpy(float)
        ok = np.isfinite(a) & np.isfinite(b)
        if ok.sum() < 3:
            continue
        out[key] = {"compared_with": col, **offset_stats(a[ok], b[ok])}
    return out


def _anova_sets(merged: pd.DataFrame) -> dict:
    """The paper's ANOVA (alpha 0.05, Table 5 factors) on rocklab's 32 Table-5 runs and on PFC's:
    the significant factors of each response, and whether the sets are the same. Empty unless
    all 32 Table-5 runs are there (the orthogonal array needs every row)."""
    from rocklab.analysis.anova import AnovaAnalysis, significant_factors
    from rocklab.study.design import PAPER_FACTORS

    t5 = merged[merged.index.str.startswith("t5:")]
    responses = {k: c for k, c in RESPONSES.items() if k in t5}
    if len(t5) != 32 or not responses:
        return {}
    factors = list(PAPER_FACTORS)
    ours = AnovaAnalysis().run(t5[factors + list(responses)].reset_index(drop=True),
                               AnovaAnalysis.Params(factors=factors, responses=list(responses)))
    pfc = AnovaAnalysis().run(t5[factors + list(responses.values())].reset_index(drop=True),
                              AnovaAnalysis.Params(factors=factors,
                                                   responses=list(responses.values())))
    out = {}
    for key, col in responses.items():
        a, b = sorted(significant_factors(ours, key)), sorted(significant_factors(pfc, col))
        out[key] = {"rocklab": a, "pfc": b, "same": a == b}
    return out


def report(args) -> None:
    table = reference_table()
    labels = sorted(p.parent.name for p in OUT.glob("*/runs.jsonl"))
    if not labels:
        raise SystemExit(f"no runs under {OUT.relative_to(ROOT)}: use 'run' first")
    out = {}
    lines = ["# The PFC reference set under rocklab's genesis options",
             "", "Regenerated by `python validation/paper/reference_set.py report` from "
             "`reference_set/<label>/runs.jsonl` (raw runs, written by `... run`). Offset = "
             "rocklab / PFC2D - 1 per run (the paper's Tables 5 and 6), seeds averaged; "
             "median, interquartile range and Spearman rho over the runs in common.", ""]
    for label in labels:
        recs = [json.loads(x) for x in (OUT / label / "runs.jsonl").read_text().splitlines()]
        doc = offsets(recs, table)
        doc["genesis"] = recs[0]["genesis"]
        doc["fidelity"] = recs[0]["fidelity"]
        doc["tests"] = recs[0].get("tests", list(ALL_TESTS))
        doc["commits"] = sorted({r.get("commit", "unknown") for r in recs})
        out[label] = doc
        subset = "" if doc["tests"] == list(ALL_TESTS) else f", {'+'.join(doc['tests'])} only"
        lines += [f"## {label}: genesis {doc['genesis'] or 'default'}, {doc['fidelity']} "
                  f"fidelity{subset}", "",
                  f"{doc['n_runs']} runs ({', '.join(doc['runs'])}); {doc['n_tests']} lab tests, "
                  f"{doc['cpu_s'] / 60:.1f} CPU min; commit(s) {', '.join(doc['commits'])}.", "",
                  "| response | n | median offset | IQR | median abs offset | Spearman rho |",
                  "|---|---|---|---|---|---|"]
        for key, r in doc["responses"].items():
            lines.append(f"| {key} | {r['n']} | {100 * r['median_offset']:+.1f} % | "
                         f"{100 * r['iqr'][0]:+.1f} to {100 * r['iqr'][1]:+.1f} % | "
                         f"{100 * r['median_abs_offset']:.1f} % | {r['spearman_rho']:.2f} |")
        if doc["measures"]:
            lines += ["", "Other readings of E and ν from the same UCS tests, against PFC2D's "
                      "(the reported E is the secant from the origin at 50 % of the peak, ν the "
                      "measurement circle's):", "",
                      "| reading | compared with | n | median offset | median abs offset | "
                      "Spearman rho |", "|---|---|---|---|---|---|"]
            for key, m in doc["measures"].items():
                lines.append(f"| {key} | {m['compared_with']} | {m['n']} | "
                             f"{100 * m['median_offset']:+.1f} % | "
                             f"{100 * m['median_abs_offset']:.1f} % | {m['spearman_rho']:.2f} |")
        if doc["anova"]:
            same = sum(v["same"] for v in doc["anova"].values())
            lines += ["", f"ANOVA significance sets (α 0.05, the paper's method on Table 5's "
                      f"32 runs): {same} of {len(doc['anova'])} responses have the same set as "
                      f"PFC2D's.", "", "| response | rocklab | PFC2D | same |", "|---|---|---|---|"]
            for key, v in doc["anova"].items():
                lines.append(f"| {key} | {', '.join(v['rocklab']) or '—'} | "
                             f"{', '.join(v['pfc']) or '—'} | {'yes' if v['same'] else 'no'} |")
        for name in ("ucs_over_ts", "intercept_ratio"):
            if name not in doc:
                continue
            o, p = doc[name]["rocklab"], doc[name]["pfc"]
            lines.append(f"\n{name} (min / median / max): rocklab {o[0]:.2f} / {o[1]:.2f} / "
                         f"{o[2]:.2f}; PFC2D {p[0]:.2f} / {p[1]:.2f} / {p[2]:.2f}.")
        lines.append("")
    (OUT / "report.json").write_text(json.dumps(out, indent=2) + "\n")
    (OUT / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a subset of the 38 under one genesis")
    r.add_argument("--label", required=True, help="folder name under reference_set/")
    r.add_argument("--runs", default="all", help="t6:1-6,t5:1-32 or all")
    r.add_argument("--fidelity", default="fast")
    r.add_argument("--seeds", type=int, nargs="+", default=[1])
    r.add_argument("--genesis", nargs="*", default=[], help="SpecimenSpec KEY=VALUE ...")
    r.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 1)))
    r.add_argument("--tests", default=",".join(ALL_TESTS),
                   help="comma-separated subset of the programme, e.g. brazilian")
    sub.add_parser("report", help="write report.md / report.json from every label's runs")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args)
    else:
        report(args)


if __name__ == "__main__":
    main()
