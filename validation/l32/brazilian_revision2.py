"""The L32 studies' Brazilian tests measured again by revision 2 of the Brazilian (TS at the
load at which the disk split, :func:`rocklab.labtests.brazilian.first_peak`), beside the TS
their records hold (revision 1: the curve's maximum).

    python -m validation.l32.brazilian_revision2 run [STUDY ...] [--json FILE]
    python -m validation.l32.brazilian_revision2 report [--json FILE] [--md FILE]

``run``: for each run of ``validation/l32/<study>/plan.json`` (default: servo and pfc5, the
README's two), its Brazilian alone (the plan's one-run spec with the other tests removed: the
same specimen, material and seed) is run on this build, one process, and a row is written per
run as it finishes (``--json``, default ``brazilian_revision2.json`` beside this file; a row
already there is kept, so a killed run resumes): the record's TS, this build's TS by revision 2
and its curve's maximum (``tensile_strength_at_maximum_mpa``, what revision 1 reports), the
commit. Where this build's maximum equals the record's TS to the last bit, the build
reproduces the record and the row's revision-2 TS replaces the record's exactly.

``report``: per study, how many disks were loaded again past their split, and the median of
TS_rocklab / TS_PFC2D - 1 against the paper's Table 5 for the record (revision 1, the build
that ran the study: the figure ``comparison.json`` gives) and for this build by either revision
(where the build does not reproduce the record, the two revisions on this build separate the
measure's effect from the build's), printed as a markdown table; ``--md`` writes it with its
explanation (``brazilian_revision2.md``).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_JSON = HERE / "brazilian_revision2.json"
INTRO = """# The L32 studies' Brazilians, measured again by revision 2

Rendered by `python -m validation.l32.brazilian_revision2 report --md
validation/l32/brazilian_revision2.md` from `brazilian_revision2.json` (written by `... run`:
each study run's Brazilian alone, on the build its rows name). Revision 2 of the Brazilian
reports TS at the load at which the disk split; the study records (revision 1) report the
curve's maximum, which is higher where the split halves were loaded again. TS / PFC2D − 1 is
against Dang et al. 2021 Table 5, run by run, as `comparison.md` gives it.
"""
STUDIES = ("servo", "pfc5")


def _commit() -> str:
    """This build's short commit, ``+dirty`` where ``rocklab/`` has local changes."""
    from rocklab.results.store import source_commit

    commit = source_commit()
    return commit["short"] + ("+dirty" if commit["dirty"] else "")


def _record_ts(study: str, run_id: str) -> float:
    record = json.loads((HERE / study / "runs" / f"{run_id}.json").read_text())
    (test,) = [t for t in record["tests"] if t["test"] == "brazilian"]
    return float(test["summary"]["tensile_strength_mpa"])


def brazilian_alone(spec: dict) -> dict:
    """The plan's run spec with its Brazilian test only."""
    out = dict(spec)
    out["tests"] = [t for t in spec["tests"] if t.get("test") == "brazilian"]
    if len(out["tests"]) != 1:
        raise SystemExit(f"{spec.get('name')}: {len(out['tests'])} Brazilian tests, 1 expected")
    return out


def run(studies: list[str], path: Path) -> list[dict]:
    from rocklab.programme import validated_spec
    from rocklab.runner import run_spec

    rows = json.loads(path.read_text()) if path.exists() else []
    done = {(r["study"], r["run_id"]) for r in rows}
    commit = _commit()
    for study in studies:
        plan = json.loads((HERE / study / "plan.json").read_text())
        for planned in plan["runs"]:
            if (study, planned["run_id"]) in done:
                continue
            (result,) = run_spec(validated_spec(brazilian_alone(planned["spec"]))).tests
            rows.append({
                "study": study, "run_id": planned["run_id"],
                "design_row": int(planned["design_row"]),
                "record_ts_mpa": _record_ts(study, planned["run_id"]),
                "ts_revision2_mpa": float(result.summary["tensile_strength_mpa"]),
                "ts_maximum_mpa": float(result.summary["tensile_strength_at_maximum_mpa"]),
                "steps": int(result.steps), "commit": commit})
            path.write_text(json.dumps(rows, indent=1) + "\n")
            print(f"{study} {planned['run_id']}: record {rows[-1]['record_ts_mpa']:.4g}, "
                  f"maximum {rows[-1]['ts_maximum_mpa']:.4g}, split "
                  f"{rows[-1]['ts_revision2_mpa']:.4g} MPa", file=sys.stderr, flush=True)
    return rows


def report(path: Path) -> str:
    from rocklab.data.reference import paper_table

    rows = json.loads(path.read_text())
    table5 = paper_table("table5").set_index("run")["TS_MPa"]
    lines = ["| L32 study | runs | this build's maximum = the record's TS | loaded again past "
             "the split | median TS / PFC2D − 1: the record (revision 1) | this build, revision "
             "1 (the maximum) | this build, revision 2 (the split) |",
             "|---|---|---|---|---|---|---|"]
    for study in STUDIES:
        mine = [r for r in rows if r["study"] == study]
        if not mine:
            continue
        same = sum(r["ts_maximum_mpa"] == r["record_ts_mpa"] for r in mine)
        again = sum(r["ts_maximum_mpa"] > r["ts_revision2_mpa"] for r in mine)
        pfc = np.array([float(table5[r["design_row"]]) for r in mine])
        medians = [np.median(np.array([r[k] for r in mine]) / pfc - 1)
                   for k in ("record_ts_mpa", "ts_maximum_mpa", "ts_revision2_mpa")]
        lines.append(f"| {study} | {len(mine)} | {same} | {again} | "
                     + " | ".join(f"{100 * m:+.1f} %".replace("-", "−") for m in medians) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("command", choices=("run", "report"))
    ap.add_argument("studies", nargs="*", default=list(STUDIES))
    ap.add_argument("--json", type=Path, default=DEFAULT_JSON)
    ap.add_argument("--md", type=Path, default=None, help="write the report here as well")
    a = ap.parse_args(argv)
    if a.command == "run":
        run(a.studies, a.json)
    table = report(a.json)
    print(table)
    if a.md is not None:
        commits = sorted({r["commit"] for r in json.loads(a.json.read_text())})
        a.md.write_text(INTRO + f"\nBuild: {', '.join(commits)}.\n\n" + table + "\n")


if __name__ == "__main__":
    main()
