"""Print the figure blocks the top-level README.md quotes, from committed raw files only.

    python -m validation.readme_figures

Each block is a markdown table separated by a blank line; `rocklab validate all` checks (mode
``embedded``) that every block appears verbatim in README.md, so a README figure cannot drift
from its raw file. Sources: the main job's committed run
(``validation/calibration/barun_main_job/summary.json``), its hand calibration's three-seed
check (``steps/step7_summary.json`` and ``verify_step7_*.json``), its timing
(:data:`MAIN_JOB_BENCH`),
the paper's Table 7 (``rocklab.data.reference``), ``validation/paper/step6_pfc5/summary.json``,
``validation/paper/reference_set/report.json`` and ``validation/l32/comparison.json``.
"""
from __future__ import annotations

import json
from pathlib import Path

from validation.calibration.barun_main_job import steps  # the main job's own report
from validation.paper import engine_vs_pfc  # the preset comparison
from validation.report import pct

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
KEYS = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson", "friction_angle_deg",
        "cohesion_mpa")
LABEL = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
         "friction_angle_deg": "θ", "cohesion_mpa": "C"}
TABLE_COLUMN = {"ucs_mpa": "UCS_MPa", "tensile_strength_mpa": "TS_MPa", "young_gpa": "E_GPa",
                "poisson": "nu", "friction_angle_deg": "theta_deg", "cohesion_mpa": "C_MPa"}


def _row(label: str, offsets: dict[str, float]) -> str:
    worst = max(abs(v) for v in offsets.values())
    return (f"| {label} | " + " | ".join(pct(offsets[k]) for k in KEYS)
            + f" | {100 * worst:.1f} % |")


#: the main job's timing on this project's host: ``python -m benchmarks.main_job`` (the README
#: command, the same numbers as the committed run)
MAIN_JOB_BENCH = ROOT / "benchmarks" / "results" / "session20" / "main_job_3seeds.json"


def _sd_row(label: str, spread: dict[str, float]) -> str:
    return f"| {label} | " + " | ".join(f"± {100 * spread[k]:.1f} %" for k in KEYS) + " | |"


def main_job_block() -> str:
    """The main job against Barun's Table 1: the committed run's means over its packing seeds
    and their sample sds, the hand calibration's own three-seed check (its steps, made by an
    earlier build), and the paper's PFC2D calibration; then the run's cost."""
    from rocklab.data.reference import paper_table

    measured = steps.MEASURED
    run = json.loads((HERE / "calibration" / "barun_main_job" / "summary.json").read_text())
    n = len(run["packing_seeds"])
    mean = {k: run["properties"][k] / measured[k] - 1 for k in KEYS}
    spread = {k: run["properties_sd"][k] / measured[k] for k in KEYS}
    hand = steps.verification_rows()["step7"]
    hand_mean = {k: sum(hand[s][k] for s in hand) / len(hand) / measured[k] - 1 for k in KEYS}
    t7 = paper_table("table7").set_index("quantity")
    pfc = {k: float(t7.loc["simulated_PFC2D", TABLE_COLUMN[k]])
           / float(t7.loc["measured", TABLE_COLUMN[k]]) - 1 for k in KEYS}
    seeds = sorted(run["packing_seeds"])
    lines = ["| against Barun's Table 1 | " + " | ".join(LABEL[k] for k in KEYS) + " | worst |",
             "|---|" + "---|" * (len(KEYS) + 1),
             _row(f"rocklab main job, mean of packing seeds {seeds[0]}–{seeds[-1]}", mean),
             _sd_row(f"its sample sd over the {n} packings (% of measured)", spread),
             _row(f"the hand calibration's own check, mean of packing seeds "
                  f"{min(hand)}–{max(hand)} (step 7, the earlier build)", hand_mean),
             _row("the paper's PFC2D calibration (Table 7)", pfc)]
    bench = json.loads(MAIN_JOB_BENCH.read_text())
    same = ("the committed run" if all(bench["properties"][k] == run[k] for k in KEYS)
            else "not the committed run's numbers")
    lines += ["", f"| the main job ({n} packing seeds) | worker processes | wall | CPU |",
              "|---|---|---|---|",
              f"| `rocklab run specs/barun_dolomite.yaml`, timed by `python -m benchmarks.main_job` "
              f"({same}; a 2-vCPU host, a niced job beside it) | {bench['workers']} | "
              f"{bench['wall_s'] / 60:.0f} min | "
              f"{bench['cpu_s'] / 60:.0f} min |"]
    return "\n".join(lines)


def pfc_block() -> str:
    from rocklab.data.reference import paper_table

    t6 = paper_table("table6")
    step6 = t6[t6["step"] == t6["step"].max()].iloc[0]
    run = json.loads((HERE / "paper" / "step6_pfc5" / "summary.json").read_text())
    off = {k: run["properties"][k] / float(step6[TABLE_COLUMN[k]]) - 1 for k in KEYS}
    ref = json.loads((HERE / "paper" / "reference_set" / "report.json").read_text())
    lines = ["| same micro-parameters as PFC2D: rocklab / PFC2D − 1 | "
             + " | ".join(LABEL[k] for k in KEYS) + " | worst |",
             "|---|" + "---|" * (len(KEYS) + 1),
             _row("the paper's step 6, `genesis: pfc5`, paper geometry", off)]
    from rocklab.genesis.specimen import GENESIS_PRESETS

    # the preset's row of engine_vs_pfc.md section 4b (TS from the paper's disk, made as the
    # preset makes it; the rest from the cheap fidelity), chosen by the preset's own fields
    pfc5 = GENESIS_PRESETS["pfc5"]
    carved = pfc5.get("disk_genesis", "vessel") == "carved"
    row = engine_vs_pfc.candidate_row(ref, pfc5["installation_gap_ratio"],
                                      pfc5.get("disk_genesis", "vessel"))
    if "servo" in ref:
        lines.append(_row("the paper's 38 PFC2D runs, default packing (`servo`), 16 × 32 mm "
                          "rectangle, 20 mm disk (median)",
                          {k: ref["servo"]["responses"][k]["median_offset"] for k in KEYS}))
    if row is not None:
        lines.append(_row("the same 38 runs, `genesis: pfc5` packing, 16 × 32 mm rectangle, TS "
                          "on the paper's 40 mm disk "
                          + ("cut from a packed block" if carved
                             else "packed in its own vessel") + " (median)",
                          {k: row["responses"][k]["median_offset"] for k in KEYS}))
    l32 = HERE / "l32" / "comparison.json"
    if l32.exists():
        for name, d in json.loads(l32.read_text()).items():
            if name == "study" or d["n_runs_done"] < 32:
                continue  # the GENESIS_VERSION 1 record, or a study still running
            disk = ("a disk cut from a packed block" if d["genesis"].get("disk_genesis", "vessel")
                    == "carved" else "a disk packed in its own vessel")
            lines.append(_row(f"the paper's 32-run design (Table 5), `{name}` packing, {disk}, "
                              "paper geometry (median)",
                              {k: d["responses"][k]["median_relative_difference"]
                               for k in KEYS}))
    return "\n".join(lines)


def main() -> None:
    print(main_job_block())
    print()
    print(pfc_block())


if __name__ == "__main__":
    main()
