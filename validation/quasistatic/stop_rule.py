"""When can a confined test stop after its peak without changing the peak? (issue 16, item 3)

    python -m validation.quasistatic.stop_rule run [--runs all] [--gaps 0.001 0.1]
    python -m validation.quasistatic.stop_rule extract validation/l32/servo   # a study's .h5
    python -m validation.quasistatic.stop_rule report     # stop_rule.md from stop_rule.jsonl

``run`` loads triaxial tests (5/10/20 MPa, the paper's confinements) at the cheap fidelity with
each of the 38 published PFC2D materials of Dang et al. 2021 (``validation/paper/
reference_set.py``) and the current stop rule (the deviator below 0.7 of its peak, or the strain
at ``post_peak_strain_factor`` = 2 times the peak's with the load below the peak), and keeps
each curve's axial strain, deviator and step per measurement in ``stop_rule.jsonl`` (one line
per material and gap, with the commit). ``extract`` adds the triaxial curves of a study's
finished runs (their ``runs/*.h5``: the L32 study at the paper's geometry) to the same file,
naming the run and the commit it recorded.

``report`` replays candidate rules on those curves, measurement by measurement, exactly as
:func:`rocklab.labtests.base.load_between_platens` applies them: a rule with factor ``k`` stops at
the first measurement where the specimen has cracked, the deviator is below its running peak and
the strain is at least ``k`` times the running peak's strain. A rule is safe on a curve when
the running peak at its stop is the curve's peak (the peak the factor-2 rule found), and it
saves the loading steps after its stop. Per candidate: the curves where it changed the peak
(and by how much) and the median and total share of loading steps saved.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from validation.paper import reference_set as rs  # the 38 published runs, their mapping

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RAW = HERE / "stop_rule.jsonl"
OUT = HERE / "stop_rule.md"
CONFINING_MPA = (5.0, 10.0, 20.0)
FACTORS = (1.05, 1.1, 1.2, 1.3, 1.5, 2.0)


def measure(run_id: str, params: dict, gap: float) -> dict:
    """The triaxial curves of one material at the cheap fidelity, packing seed 1."""
    from rocklab.labtests.triaxial import stage_key
    from rocklab.programme import Programme
    from rocklab.runner import run_spec

    cpu0 = time.process_time()
    # the programme's triaxial at the default platen speed: the run of the same spec by
    # rocklab run (the numbers of the TestContext this script built before, bit for bit)
    spec = Programme(("triaxial",), CONFINING_MPA).run_spec(
        "parallel_bond", params, 1, "fast", {"installation_gap_ratio": gap})
    res = run_spec(spec).tests[0]
    curves = {}
    for s3 in CONFINING_MPA:
        key = stage_key(s3)
        cracks = (np.asarray(res.curves[key + "n_cracks_tensile"])
                  + np.asarray(res.curves[key + "n_cracks_shear"]))
        curves[f"{s3:g}"] = {
            "axial_strain": np.asarray(res.curves[key + "axial_strain"]).tolist(),
            "deviator_mpa": (np.asarray(res.curves[key + "axial_stress_mpa"]) - s3).tolist(),
            "step": np.asarray(res.curves[key + "step"]).astype(int).tolist(),
            "cracks": cracks.astype(int).tolist(),
            "peak_sigma1_mpa": float(res.summary[key + "sigma1_peak_mpa"])}
    return {"id": run_id, "fidelity": "fast", "gap_ratio": gap, "curves": curves,
            "steps": res.steps,
            "cpu_s": time.process_time() - cpu0}


def run(args) -> None:
    from rocklab.results.store import source_commit

    table = rs.select(rs.reference_table(), args.runs)
    mapping = rs.parameter_mapping()
    done = {(r["id"], r["gap_ratio"]) for r in load() if r.get("fidelity") == "fast"}
    commit = source_commit()
    for gap in args.gaps:
        for _, row in table.iterrows():
            if (row["id"], gap) in done:
                continue
            rec = measure(row["id"], rs.material_params(row, mapping), gap)
            rec.update(commit=commit["short"], dirty=commit["dirty"])
            with RAW.open("a") as fh:  # one line per material and gap: resumable
                fh.write(json.dumps(rec) + "\n")
            print(f"{rec['id']} g {gap:g}: {rec['cpu_s']:.0f} s CPU", flush=True)


def extract(folders: list[Path]) -> None:
    """Append the triaxial curves of every finished run of the study ``folders`` (their
    ``runs/<id>.h5`` and ``runs/<id>.json``) not yet in the raw file."""
    import h5py

    done = {r.get("source") for r in load()}
    for folder in folders:
        for rec_path in sorted((folder / "runs").glob("*.json")):
            rec = json.loads(rec_path.read_text())
            h5 = rec_path.with_suffix(".h5")
            full = folder.resolve()
            # the folder as a repository path (a study may run in another checkout, a worktree)
            parts = full.parts
            rel = "/".join(parts[parts.index("validation"):]) if "validation" in parts else full.name
            source = f"{rel}/{rec_path.stem}"
            if rec.get("status") != "ok" or not h5.exists() or source in done:
                continue
            prov = rec.get("provenance") or {}
            with h5py.File(h5, "r") as f:
                name = next(k for k in f["tests"] if k.endswith("_triaxial"))
                g = f["tests"][name]["curves"]
                curves = {}
                for key in g:
                    if not key.endswith("_axial_strain") or not key.startswith("c"):
                        continue
                    stage = key[: -len("axial_strain")]
                    s3 = float(stage[1:-1].replace("p", "."))
                    cracks = g[stage + "n_cracks_tensile"][:] + g[stage + "n_cracks_shear"][:]
                    curves[f"{s3:g}"] = {
                        "axial_strain": g[key][:].tolist(),
                        "deviator_mpa": (g[stage + "axial_stress_mpa"][:] - s3).tolist(),
                        "step": g[stage + "step"][:].astype(int).tolist(),
                        "cracks": cracks.astype(int).tolist()}
            spec = rec.get("material") or {}
            out = {"id": f"L32 run {rec['design_row']}", "source": source,
                   "fidelity": "paper", "gap_ratio": None, "curves": curves,
                   "material": spec, "cpu_s": float(rec.get("wall_s") or 0.0),
                   "commit": (prov.get("rocklab_commit") or "unknown")[:7],
                   "dirty": prov.get("rocklab_dirty")}
            with RAW.open("a") as fh:
                fh.write(json.dumps(out) + "\n")
            print(f"{source}: {len(curves)} curves", flush=True)


def load() -> list[dict]:
    if not RAW.exists():
        return []
    return [json.loads(x) for x in RAW.read_text().splitlines() if x.strip()]


def replay(curve: dict, factor: float) -> tuple[int, float]:
    """Index of the measurement where the rule with ``factor`` stops, and its running peak
    deviator (the curve's end if it never fires before)."""
    eps, dev, cracks = curve["axial_strain"], curve["deviator_mpa"], curve["cracks"]
    peak, peak_eps = -np.inf, 0.0
    for i, (e, d) in enumerate(zip(eps, dev)):
        if d > peak:
            peak, peak_eps = d, e
        failed = cracks[i] > 0  # has_failed: any crack, the confinement stage's included
        if failed and d < peak and e >= factor * peak_eps > 0:
            return i, peak
    return len(eps) - 1, peak


def evaluate(records: list[dict]) -> dict:
    """Per factor: the curves whose peak the rule changes, the share of loading steps saved."""
    out = {"n_curves": sum(len(r["curves"]) for r in records), "factors": {}}
    for k in FACTORS:
        changed, saved = [], []
        for r in records:
            for s3, c in r["curves"].items():
                i, peak = replay(c, k)
                full = max(c["deviator_mpa"])
                if peak < full:
                    changed.append({"id": r["id"], "fidelity": r.get("fidelity", "fast"),
                                    "sigma3": s3,
                                    "peak_change": peak / full - 1})
                steps = c["step"]
                loading = steps[-1] - steps[0]
                saved.append((steps[-1] - steps[i]) / loading if loading > 0 else 0.0)
        out["factors"][f"{k:g}"] = {
            "changed": changed, "n_changed": len(changed),
            "saved_median": statistics.median(saved) if saved else 0.0,
            "saved_mean": statistics.fmean(saved) if saved else 0.0}
    return out


def report() -> str:
    records = load()
    if not records:
        raise SystemExit(f"{RAW.name}: no curves; run `stop_rule.py run` or `extract` first")
    commits = sorted({r["commit"] + (" (modified)" if r.get("dirty") else "") for r in records})
    lines = ["# Stopping a confined test after its peak (issue 16, item 3)", "",
             f"Rendered by `python validation/quasistatic/stop_rule.py report` from "
             f"`stop_rule.jsonl` (commit(s) {', '.join(commits)}). Every curve was loaded to "
             "the current rule (factor 2: the strain twice the peak's with the load below the "
             "peak, or the deviator below 0.7 of its peak). A rule with factor k is replayed "
             "on it measurement by measurement; it is safe on a curve when the peak it has seen "
             "when it stops is the curve's peak. Steps saved: of the loading stage, after the "
             "rule's stop.", ""]
    for fid, label in (("paper", "the paper's geometry (80 x 40 mm), from the L32 study's runs"),
                       ("fast", "the cheap fidelity (16 x 32 mm), the 38 published materials")):
        recs = [r for r in records if r.get("fidelity", "fast") == fid]
        if not recs:
            continue
        doc = evaluate(recs)
        gaps = sorted({r["gap_ratio"] for r in recs if r["gap_ratio"] is not None})
        lines += [f"## {label}", "",
                  f"{len(recs)} triaxial tests, {doc['n_curves']} curves at 5/10/20 MPa"
                  + (f", installation gaps {', '.join(f'{g:g}' for g in gaps)}" if gaps else "")
                  + ".", "",
                  "| factor k | curves whose peak it changes | largest change of the peak | "
                  "loading steps saved, median | mean |", "|---|---|---|---|---|"]
        for k, v in doc["factors"].items():
            worst = min((c["peak_change"] for c in v["changed"]), default=0.0)
            lines.append(f"| {k} | {v['n_changed']} of {doc['n_curves']} | "
                         f"{100 * worst:+.2f} % | {100 * v['saved_median']:.0f} % | "
                         f"{100 * v['saved_mean']:.0f} % |")
        safe = [float(k) for k, v in doc["factors"].items() if v["n_changed"] == 0]
        lines += ["", (f"The smallest factor that changes no peak on these curves: {min(safe):g}."
                       if safe else "Every factor below 2 changes some peak.")]
        for k, v in doc["factors"].items():
            if v["changed"]:
                lines += ["", f"Peaks changed by factor {k}: " + "; ".join(
                    f"{c['id']} at {c['sigma3']} MPa ({100 * c['peak_change']:+.2f} %)"
                    for c in v["changed"][:12]) + ("; ..." if len(v["changed"]) > 12 else "")]
        lines.append("")
    text = "\n".join(lines)
    OUT.write_text(text)
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="load the triaxial tests and keep their curves")
    r.add_argument("--runs", default="all")
    r.add_argument("--gaps", type=float, nargs="+", default=[0.001, 0.1])
    e = sub.add_parser("extract", help="add the triaxial curves of studies' finished runs")
    e.add_argument("folders", type=Path, nargs="+")
    sub.add_parser("report", help="replay the candidate rules (stop_rule.md)")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args)
    elif args.cmd == "extract":
        extract(args.folders)
    print(report())


if __name__ == "__main__":
    main()
