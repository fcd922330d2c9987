"""Tables of runs.jsonl (raw lines of one_ucs.py / staged_ucs.py) for adaptive_loading.md.

Usage: python -m validation.quasistatic.adaptive_loading.summarize
"""
from __future__ import annotations

import json
import statistics
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> str:
    runs = [json.loads(line) for line in (HERE / "runs.jsonl").read_text().splitlines() if line]
    out = ["| run | material | loading | v (m/s) | steps | UCS (MPa) | E (GPa) | nu |",
           "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        sched = r["loading"]
        if "bands" in r:
            sched += f": bands {r['bands']}, post-peak x{r['post']:g}"
        out.append(f"| {r['tag']} | {r['mat']} | {sched} | {r['v']:g} | {r['steps']:,} | "
                   f"{r['ucs_mpa']:.2f} | {r['young_gpa']:.3f} | {r['poisson']:.4f} |")
    out += ["", "Ensembles over the closing speed x {0.99, 1, 1.01} (same seed, same specimen):", "",
            "| material | loading | runs | steps (mean) | UCS mean ± sd (MPa) | E mean ± sd (GPa) | "
            "nu mean ± sd |", "|---|---|---|---|---|---|---|"]
    means = {}
    for mat in ("step6", "barun"):
        for loading in ("constant", "adaptive"):
            rs = [r for r in runs if r["mat"] == mat and r["loading"] == loading
                  and abs(r["v"] / 0.05 - 1) < 0.011]
            if len(rs) < 2:
                continue
            row = {}
            cells = []
            for k, fmt in (("ucs_mpa", ".2f"), ("young_gpa", ".3f"), ("poisson", ".4f")):
                vals = [r[k] for r in rs]
                row[k] = statistics.mean(vals)
                cells.append(f"{statistics.mean(vals):{fmt}} ± {statistics.stdev(vals):{fmt}}")
            means[(mat, loading)] = row
            out.append(f"| {mat} | {loading} | {len(rs)} | "
                       f"{statistics.mean(r['steps'] for r in rs):,.0f} | " + " | ".join(cells) + " |")
    out += ["", "| material | adaptive vs constant, change of the means: UCS % | E % | nu % |",
            "|---|---|---|---|"]
    for mat in ("step6", "barun"):
        if (mat, "constant") in means and (mat, "adaptive") in means:
            c, a = means[(mat, "constant")], means[(mat, "adaptive")]
            out.append(f"| {mat} | " + " | ".join(
                f"{100 * (a[k] - c[k]) / c[k]:+.2f}" for k in ("ucs_mpa", "young_gpa", "poisson"))
                + " |")
    text = "\n".join(out)
    print(text)
    return text


if __name__ == "__main__":
    main()
