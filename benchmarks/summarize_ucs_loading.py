"""Markdown table of ``ucs_loading.py``'s raw files (median over rounds, ranges beside).

Usage: python -m benchmarks.summarize_ucs_loading [benchmarks/results/session4]
"""
from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
LABEL = {"bench": "`ucs_paper_specimen.py` loop (constant 0.05 m/s, no ramp; E = slope 10–50 %)",
         "constant": "UCS plugin, `loading: constant` (0.05 m/s)",
         "adaptive": "UCS plugin, `loading: adaptive` (2 x 0.05 m/s to the first crack)"}


def main(folder: str | None = None) -> str:
    folder = Path(folder or HERE / "results" / "session4")
    runs = [json.loads(p.read_text()) for p in sorted(folder.glob("ucs_*_*.json"))]
    lines = ["| case | runs | steps | wall s, median (range) | CPU s, median (range) | "
             "UCS MPa | E GPa | nu |", "|---|---|---|---|---|---|---|---|"]
    for case in ("bench", "constant", "adaptive"):
        rs = [r for r in runs if r["case"] == case]
        if not rs:
            continue
        w = [r["wall_s"] for r in rs]
        c = [r["cpu_s"] for r in rs]
        steps = sorted({r["steps"] for r in rs})
        ucs = sorted({round(r.get("ucs_mpa", r.get("peak_stress_mpa")), 4) for r in rs})
        e = sorted({round(r.get("young_gpa", r.get("young_modulus_gpa_10_50pct")) or 0, 4)
                    for r in rs})
        nu = sorted({round(r["poisson"], 4) for r in rs if "poisson" in r})
        lines.append(
            f"| {LABEL[case]} | {len(rs)} | {', '.join(f'{s:,}' for s in steps)} | "
            f"{statistics.median(w):.1f} ({min(w):.1f}–{max(w):.1f}) | "
            f"{statistics.median(c):.1f} ({min(c):.1f}–{max(c):.1f}) | "
            f"{', '.join(map(str, ucs))} | {', '.join(map(str, e))} | "
            f"{', '.join(map(str, nu)) or '—'} |")
    load = [r["loadavg_at_start"][0] for r in runs]
    lines.append("")
    lines.append(f"Load average (1 min) at the starts: {min(load):.1f}–{max(load):.1f}; "
                 f"machine {runs[0]['machine'].get('cpu_model')} x {runs[0]['machine'].get('n_cpus')}.")
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
