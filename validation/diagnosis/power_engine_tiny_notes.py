"""Render ``power_engine_tiny_notes.md`` from the log of the first engine-baseline power run
(``power_engine_tiny_run1.log``, the raw file: that run was stopped before it wrote its own).

    python -m validation.diagnosis.power_engine_tiny_notes
"""
from __future__ import annotations

import re
from pathlib import Path

from validation.report import publish

HERE = Path(__file__).resolve().parent
LOG = HERE / "power_engine_tiny_run1.log"
OUT = HERE / "power_engine_tiny_notes.md"
ROW = re.compile(r"^(\w+)\s+(\w+)\s+(\S+)\s+(.+?)\s+detected\s+(\d+)/(\d+) \(a=0\.05\)\s+"
                 r"(\d+)/(\d+) \(a=0\.01\)\s*$")


def parse(text: str) -> tuple[str, list[dict]]:
    header, rows = "", []
    for line in text.splitlines():
        m = ROW.match(line)
        if m:
            rows.append({"effect": m[1], "mechanism": m[2], "size": m[3], "data": m[4],
                         "hits_05": int(m[5]), "n": int(m[6]), "hits_01": int(m[7])})
        elif line.startswith("engine baseline"):
            header = line.strip()
    return header, rows


def render(header: str, rows: list[dict]) -> str:
    lines = [
        "## Closure and curvature against the engine baseline (first run)", "",
        "Rendered by `python validation/diagnosis/power_engine_tiny_notes.py` from "
        "`power_engine_tiny_run1.log`. The sweeps of `power_engine_tiny.md` are the scatter "
        "sweeps of `power.py --baseline engine --fidelity tiny --effects strength_scatter`. The "
        "closure and curvature sweeps ran in a first engine-baseline run that was stopped before "
        "it wrote its files, because its scatter null was wrong (the baseline's seed CoV pooled "
        "in the Brazilian group made the \"null\" a real effect: its last rows below). Only the "
        "counts that run logged are kept; rerun `power.py --baseline engine --effects "
        "crack_closure envelope_curvature` for the full files.", "",
        f"The run's baseline: `{header}`." if header else "", "",
        "| effect | mechanism | size | data | found, Holm 0.05 | found, Holm 0.01 |",
        "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['effect']} | {r['mechanism']} | {r['size']} | {r['data']} | "
                     f"{r['hits_05']}/{r['n']} | {r['hits_01']}/{r['n']} |")
    curv = [r for r in rows if r["effect"] == "envelope_curvature"]
    best = max(curv, key=lambda r: r["hits_05"]) if curv else None
    lines += [""]
    if best is not None:
        lines.append(f"Curvature is not detectable at tiny fidelity with this baseline: the "
                     f"most found in any cell is {best['hits_05']}/{best['n']} "
                     f"({best['mechanism']} {best['size']}, {best['data']}); the simulated level "
                     "means are too noisy with 6 seeds, so more seeds (adaptive) or the fast "
                     "fidelity are needed.")
    return "\n".join(lines).rstrip() + "\n"


def main() -> None:
    publish(OUT, render(*parse(LOG.read_text())))


if __name__ == "__main__":
    main()
