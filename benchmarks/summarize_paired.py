"""The table of a ``paired.sh`` run: the engine before and after, pair by pair.

Usage::

    python -m benchmarks.summarize_paired OUT_DIR     # prints Markdown

Per pair (one run of each benchmark on each tree; ``paired.sh`` alternates which goes first): the 10,000-disk
packing's contact-updates per second, the paper specimen's UCS test (steps, wall time, the peak
stress, which must be the same number, bit for bit, when the engine change keeps the numbers),
and at 10^5 disks the serial and threaded rates with the threaded-2/serial ratio. The ratios
after/before of each pair are the robust figures on a shared host; the medians over pairs are
given below the table.
"""
from __future__ import annotations

import json
import statistics as st
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(folder: Path, name: str) -> dict:
    return json.loads((folder / name).read_text())


def rows(folder: Path) -> list[dict]:
    meta = _load(folder, "paired.json")
    out = []
    for k in range(1, int(meta["pairs"]) + 1):
        row = {"pair": k}
        for tag in ("before", "after"):
            thr = _load(folder, f"throughput_{tag}_{k}.json")
            ucs = _load(folder, f"ucs_{tag}_{k}.json")
            th = _load(folder, f"threads_{tag}_{k}.json")["summary"]
            row[tag] = {
                "pack10k_M_s": thr["contact_updates_per_s"] / 1e6,
                "ucs_wall_s": ucs["wall_s"], "ucs_steps": ucs["steps"],
                "ucs_peak_mpa": ucs["peak_stress_mpa"],
                "serial_1e5_M_s": th["serial"]["contact_updates_per_s_median"] / 1e6,
                "threaded2_1e5_M_s": th["threaded-2"]["contact_updates_per_s_median"] / 1e6,
                "threaded2_over_serial": th["threaded-2"]["contact_updates_per_s_median"]
                / th["serial"]["contact_updates_per_s_median"],
                "serial_1e5_rss_mb": th["serial"]["peak_rss_mb_max"],
                "threaded2_1e5_rss_mb": th["threaded-2"]["peak_rss_mb_max"]}
        out.append(row)
    return out


def render(folder: Path) -> str:
    meta = _load(folder, "paired.json")
    rs = rows(folder)
    shown = folder.resolve()  # as the command names it: from the repository root when inside it
    shown = shown.relative_to(ROOT) if shown.is_relative_to(ROOT) else shown
    lines = [f"`bash benchmarks/paired.sh {meta['old_rev']} {shown.as_posix()} {meta['pairs']}`: "
             f"before = commit {meta['old_rev']}, after = commit {meta['new_rev']}"
             f"{' (engine files modified)' if meta['dirty'] else ''}; one run of each benchmark "
             "per tree and pair.", "",
             "| pair | tree | pack10k M/s | UCS steps | UCS wall s | UCS peak MPa | "
             "10^5 serial M/s | 10^5 threaded-2 M/s | threaded-2/serial | RSS serial / threaded-2 MB |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rs:
        for tag in ("before", "after"):
            v = r[tag]
            lines.append(
                f"| {r['pair']} | {tag} | {v['pack10k_M_s']:.2f} | {v['ucs_steps']:,} | "
                f"{v['ucs_wall_s']:.1f} | {v['ucs_peak_mpa']:.6f} | {v['serial_1e5_M_s']:.2f} | "
                f"{v['threaded2_1e5_M_s']:.2f} | {v['threaded2_over_serial']:.2f}x | "
                f"{v['serial_1e5_rss_mb']:.0f} / {v['threaded2_1e5_rss_mb']:.0f} |")

    def ratio(key):
        return st.median(r["after"][key] / r["before"][key] for r in rs)

    same_peak = all(r["after"]["ucs_peak_mpa"] == r["before"]["ucs_peak_mpa"] for r in rs)
    lines += ["", f"Median over the pairs of after/before: pack10k {ratio('pack10k_M_s'):.3f}, "
              f"UCS wall {ratio('ucs_wall_s'):.3f}, 10^5 serial {ratio('serial_1e5_M_s'):.3f}, "
              f"10^5 threaded-2 {ratio('threaded2_1e5_M_s'):.3f}; threaded-2/serial after, "
              f"median {st.median(r['after']['threaded2_over_serial'] for r in rs):.2f}x. "
              f"UCS peak the same number before and after in every pair: "
              f"{'yes' if same_peak else 'NO'}."]
    return "\n".join(lines)


if __name__ == "__main__":
    print(render(Path(sys.argv[1])))
