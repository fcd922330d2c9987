"""Render ``speed.md``: rocklab's kernel against YADE's, one thread each, on the same packing,
from the raw files ``ONLY=yade bash benchmarks/run_all.sh`` writes.

    ONLY=yade bash benchmarks/run_all.sh       # 4 interleaved pairs, about 5 min
    python -m validation.yade.speed            # speed.md from benchmarks/results/

Raw files (``benchmarks/results/``): ``yade_cohfrict_1thread.txt`` (one ``RESULT`` line per YADE
run of the shared ``yade_bench2d.py``) and ``throughput_pack10k_{morton,file}_next_to_yade.jsonl``
(one ``engine_throughput.py --json`` object per rocklab run, made right after each YADE run).
The i-th YADE run and the i-th rocklab runs form a pair measured on the same host state; the
ratio of a pair is the figure to read (the host's speed drifts within minutes).
"""
from __future__ import annotations

import json
import re
import statistics
from pathlib import Path

from validation.report import publish

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RESULTS = ROOT / "benchmarks" / "results"
YADE = RESULTS / "yade_cohfrict_1thread.txt"
ROCKLAB = {"morton": RESULTS / "throughput_pack10k_morton_next_to_yade.jsonl",
           "file": RESULTS / "throughput_pack10k_file_next_to_yade.jsonl"}
OUT = HERE / "speed.md"
FIELD = re.compile(r"(\S+?)=(\S+)")


def yade_runs() -> list[dict]:
    runs = []
    for line in YADE.read_text().splitlines():
        if line.startswith("RESULT"):
            kv = dict(FIELD.findall(line))
            runs.append({"contact_updates_per_s": float(kv["contact-updates/s"]),
                         "ns_per_contact_update": float(kv["ns/contact-update"]),
                         "wall_s": float(kv["wall"].rstrip("s")), "steps": int(kv["steps"]),
                         "contacts": int(kv["realContacts(avg)"]), "law": kv["law"]})
    return runs


def rocklab_runs(order: str) -> list[dict]:
    return [json.loads(x) for x in ROCKLAB[order].read_text().splitlines() if x.strip()]


def render() -> str:
    y = yade_runs()
    r = {o: rocklab_runs(o) for o in ROCKLAB}
    n = min([len(y)] + [len(v) for v in r.values()])
    m = r["morton"][0]["machine"]
    eng = m.get("engine", {})
    lines = ["# Speed side by side: rocklab vs YADE 2023.02a (one thread each, same packing)", "",
             "Rendered by `python validation/yade/speed.py` from the raw files of "
             "`ONLY=yade bash benchmarks/run_all.sh` (`benchmarks/results/"
             "yade_cohfrict_1thread.txt`, `throughput_pack10k_*_next_to_yade.jsonl`). The packing "
             f"is the shared `pack2d_N10000.txt` ({r['morton'][0]['n_particles']} disks), every "
             "pair closer than 1.05 (R1 + R2) bonded, particle platens, the top one moving, "
             f"{y[0]['steps']} timed steps, nothing breaks. YADE: CohFrict law; rocklab: PFC "
             "linear + parallel bond, serial kernel. Each YADE run is followed by one rocklab "
             "run per particle order, so each row is one pair measured on the same host "
             f"state. rocklab commit {eng.get('git_head', 'unknown')}"
             + (" (engine files modified)" if eng.get("engine_files_modified_vs_head") else "")
             + f"; host: {m['n_cpus']} × \"{m['cpu_model']}\"; load average at the start of "
               "each rocklab run in the last column.", "",
             "| pair | YADE M contact-updates/s | rocklab, Morton order | rocklab, file order | "
             "ratio (Morton) | ratio (file) | load |", "|---|---|---|---|---|---|---|"]
    ratios = {"morton": [], "file": []}
    for i in range(n):
        yv = y[i]["contact_updates_per_s"]
        cells = []
        for o in ("morton", "file"):
            v = r[o][i]["active_contact_updates_per_s"]
            ratios[o].append(v / yv)
            cells.append(v)
        load = r["morton"][i]["machine"].get("loadavg_at_start", [float("nan")])[0]
        lines.append(f"| {i + 1} | {yv / 1e6:.2f} | {cells[0] / 1e6:.1f} | {cells[1] / 1e6:.1f} | "
                     f"{ratios['morton'][-1]:.1f}x | {ratios['file'][-1]:.1f}x | {load:.1f} |")
    lines += ["", f"Median ratio over the {n} pairs: {statistics.median(ratios['morton']):.1f}x "
              f"(Morton order, what genesis produces), {statistics.median(ratios['file']):.1f}x "
              f"(YADE's file order); range {min(ratios['morton']):.1f}–"
              f"{max(ratios['morton']):.1f}x and {min(ratios['file']):.1f}–"
              f"{max(ratios['file']):.1f}x. rocklab counts the bonded-or-touching contacts "
              "(`active_contact_updates_per_s`), YADE its real interactions.", ""]
    return "\n".join(lines)


def main() -> None:
    publish(OUT, render())


if __name__ == "__main__":
    main()
