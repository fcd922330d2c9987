"""Render ``benchmarks/results.md``: the latest measurement of each engine benchmark, from the
raw files under ``benchmarks/results/`` only.

    python -m benchmarks.render_results

Each section names its raw file, the rocklab commit the benchmark recorded, the host and its
load. Earlier rounds (older commits, other hosts) are in ``benchmarks/history.md``, a notebook
kept as a record; their raw files are under ``results/session*/`` too.
"""
from __future__ import annotations

import json
import statistics
from pathlib import Path

import numpy as np

from validation.report import publish

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
OUT = HERE / "results.md"
THREADS = RESULTS / "session5" / "threads_100000_idle.json"
PAIRED = (RESULTS / "session9" / "paired_1", RESULTS / "session9" / "paired_2")
PHASES = RESULTS / "session9"  # phases_{before,after}_<k>.jsonl of profile_engine.py --sections d
BANDWIDTH = RESULTS / "session9" / "memory_bandwidth_*.json"
MAIN_JOB = RESULTS / "session9" / "main_job_lpt.json"
MAIN_JOB_BEFORE = RESULTS / "session9" / "main_job_spec_order.json"
MODELS = RESULTS / "session4" / "model_throughput.json"
THROUGHPUT = {"pack10k, Morton order": RESULTS / "session3" / "throughput_pack10k_morton_1proc.json",
              "pack10k, file order": RESULTS / "session3" / "throughput_pack10k_file_1proc.json",
              "paper specimen (Table 3)": RESULTS / "session3" / "throughput_paper_1proc.json"}


def _rel(p: Path) -> str:
    return str(p.relative_to(HERE))


def _host(machine: dict) -> str:
    eng = machine.get("engine", {})
    load = machine.get("loadavg_at_start") or [float("nan")]
    return (f"rocklab commit {eng.get('git_head', 'unknown')}"
            + (" (engine files modified)" if eng.get("engine_files_modified_vs_head") else "")
            + f", {machine.get('n_cpus')} × \"{machine.get('cpu_model')}\", load average "
            f"{load[0]:.2f} at the start")


THREADS_AB = RESULTS / "session7"


def threads_ab() -> list[str]:
    """The per-contact force rows (one (capacity, 4) array instead of five arrays) against the
    code before, interleaved before/after pairs on one idle host."""
    pairs = []
    for k in range(1, 10):
        b, a = (THREADS_AB / f"threads_ab_{w}_{k}.json" for w in ("before", "after"))
        if b.exists() and a.exists():
            pairs.append((json.loads(b.read_text()), json.loads(a.read_text())))
    if not pairs:
        return []
    d = pairs[0][1]
    lines = ["## Threads: packed per-contact force rows, before and after", "",
             f"`python benchmarks/threads.py --n 100000 --steps {d['steps']} --rounds "
             f"{d['rounds']}`, run on the code before (commit "
             f"{pairs[0][0]['machine']['engine']['git_head']}) and after (its working tree with "
             "the change), alternately, {0} pairs, a background study paused (raw "
             "`results/session7/threads_ab_*.json`; {1}). Ratios of the case medians of each "
             "run.".format(len(pairs), _host(d["machine"]).split(", ", 1)[1]), "",
             "| pair | before: threaded-1 / serial | before: threaded-2 / serial | after: "
             "threaded-1 / serial | after: threaded-2 / serial | after: threaded-2 M/s |",
             "|---|---|---|---|---|---|"]
    cols = {k: [] for k in ("b1", "b2", "a1", "a2")}
    for i, (b, a) in enumerate(pairs, 1):
        rb, ra = b["ratios"], a["ratios"]
        row = (rb["threaded-1/serial"]["of_medians"], rb["threaded-2/serial"]["of_medians"],
               ra["threaded-1/serial"]["of_medians"], ra["threaded-2/serial"]["of_medians"])
        for k, v in zip(cols, row):
            cols[k].append(v)
        rate = a["summary"]["threaded-2"]["contact_updates_per_s_stats"]["median"] / 1e6
        lines.append(f"| {i} | " + " | ".join(f"{v:.2f}x" for v in row) + f" | {rate:.2f} |")
    med = {k: float(np.median(v)) for k, v in cols.items()}
    lines += ["", f"Median over the pairs: threaded-2/serial {med['b2']:.2f}x before, "
              f"{med['a2']:.2f}x after (target {d['target']}: not met); threaded-1/serial "
              f"{med['b1']:.2f}x before, {med['a1']:.2f}x after. The gather reads one 32-byte "
              "row per contact where it read four arrays and a flag.", ""]
    return lines


def threads() -> list[str]:
    d = json.loads(THREADS.read_text())
    s, r = d["summary"], d["ratios"]
    lines = [f"## Threads: one large specimen ({d['n_particles']:,} disks)", "",
             f"`python benchmarks/threads.py --n 100000 --steps {d['steps']} --rounds "
             f"{d['rounds']}` (raw `{_rel(THREADS)}`; {_host(d['machine'])}; "
             f"{d['utc']}). Median of the rounds, each case in its own process.", "",
             "| case | M contact-updates/s (min–max) | ms/step | CPU/wall | peak RSS |",
             "|---|---|---|---|---|"]
    for case, v in s.items():
        st = v["contact_updates_per_s_stats"]
        lines.append(f"| {case} | {st['median'] / 1e6:.2f} ({st['min'] / 1e6:.2f}–"
                     f"{st['max'] / 1e6:.2f}) | {v['ms_per_step_median']:.2f} | "
                     f"{v['cpu_over_wall_median']:.2f} | {v['peak_rss_mb_max']:.0f} MB |")
    lines += ["", f"2 threads against the serial loop: {r['threaded-2/serial']['of_medians']:.2f}x "
              f"(target {d['target']}); the threaded path on one thread runs at "
              f"{r['threaded-1/serial']['of_medians']:.2f}x of the serial loop and scales "
              f"{r['threaded-2/threaded-1']['of_medians']:.2f}x from one thread to two.", ""]
    return lines


def models() -> list[str]:
    d = json.loads(MODELS.read_text())
    lines = ["## Flat joint against parallel bond (same packing, unbreakable bonds)", "",
             f"`python benchmarks/model_throughput.py --steps {d['steps']} --rounds "
             f"{len(d['rounds'])}` (raw `{_rel(MODELS)}`; {_host(d['machine'])}). Thread CPU "
             "time rates (robust on a shared host) and wall-time rates, per round:", "",
             "| round | PB M/s (CPU) | FJ M/s (CPU) | FJ / PB (CPU) | FJ / PB (wall) |",
             "|---|---|---|---|---|"]
    for k, r in enumerate(d["rounds"], 1):
        lines.append(f"| {k} | {r['parallel_bond_cpu'] / 1e6:.2f} | {r['flat_joint_cpu'] / 1e6:.2f} "
                     f"| {r['ratio_fj_over_pb_cpu']:.3f} | {r['ratio_fj_over_pb']:.3f} |")
    lines += ["", f"Ratio of the CPU medians FJ / PB: {d['ratio_of_cpu_medians_fj_over_pb']:.3f}.",
              ""]
    return lines


def throughput() -> list[str]:
    lines = ["## Kernel throughput, one process", "",
             "`python benchmarks/engine_throughput.py --steps 2000 --repeats 5 --json` on each "
             "case (raw files named in the rows).", "",
             "| case | raw | disks | M contact-updates/s, median (min–max) | ns/contact-update | "
             "peak RSS | host |", "|---|---|---|---|---|---|---|"]
    for label, path in THROUGHPUT.items():
        d = json.loads(path.read_text())
        st = d["contact_updates_per_s_stats"]
        lines.append(f"| {label} | `{_rel(path)}` | {d['n_particles']:,} | {st['median'] / 1e6:.1f} "
                     f"({st['min'] / 1e6:.1f}–{st['max'] / 1e6:.1f}) | "
                     f"{d['ns_per_contact_update']:.1f} | {d['peak_rss_mb']:.0f} MB | "
                     f"{_host(d['machine'])} |")
    return lines + [""]


def loading() -> list[str]:
    from benchmarks import summarize_ucs_loading  # its own renderer; validate all checks it

    return ["## Loading schedules of the UCS test on the paper specimen", "",
            "`python benchmarks/ucs_loading.py --repeats 3` (raw `results/session4/ucs_*_*.json`, "
            "rendered by `summarize_ucs_loading.py`):", "",
            summarize_ucs_loading.main(str(RESULTS / "session4")).rstrip(), ""]


def yade() -> list[str]:
    from validation.yade import speed

    text = speed.render()
    body = text.split("\n", 2)[2]  # without its own heading
    return ["## Side by side with YADE", "", body.strip(), ""]


YADE3D = RESULTS / "yade3d_cohfrict_1thread.txt"
ROCKLAB3D = RESULTS / "throughput3d_pack10k_morton_next_to_yade.jsonl"


def yade3d() -> list[str]:
    """The 3D loop against YADE on the 3D baseline's 10,000 spheres (run_all.sh's ``yade3d``
    group: interleaved pairs, one thread each)."""
    import re

    if not (YADE3D.exists() and ROCKLAB3D.exists()):
        return []
    yade_ns = [float(m[1]) for m in (re.search(r"ns/contact-update=([\d.]+)", line)
                                     for line in YADE3D.read_text().splitlines()) if m]
    runs = [json.loads(x) for x in ROCKLAB3D.read_text().splitlines() if x.strip()]
    ours = [r["ns_per_active_contact_update"] for r in runs]
    ratios = [y / c for y, c in zip(yade_ns, ours)]
    first = runs[0]
    return ["## 3D, side by side with YADE", "",
            f"`benchmarks/engine_throughput3d.py` and `../shared/bench/yade_bench3d.py` "
            f"(YADE 2023.02a, cohfrict with bending and twisting) on `pack3d_N10000.txt`: "
            f"{first['n_particles']:,} spheres, {first['setup']['n_bonds_installed']:,} bonds, "
            f"{first['steps']:,} steps, one thread, interleaved pairs "
            f"(`{_rel(YADE3D)}`, `{_rel(ROCKLAB3D)}`); {_host(first['machine'])}.", "",
            "| code | ns per active contact-update, each run | median |", "|---|---|---|",
            f"| YADE cohfrict | {', '.join(f'{v:.0f}' for v in yade_ns)} | "
            f"{statistics.median(yade_ns):.0f} |",
            f"| rocklab parallel_bond3d, Morton order | {', '.join(f'{v:.0f}' for v in ours)} | "
            f"{statistics.median(ours):.0f} |", "",
            f"Ratio YADE / rocklab per pair: {', '.join(f'{v:.2f}' for v in ratios)}; median "
            f"{statistics.median(ratios):.2f}. Both count the same {first['n_active_contacts']:,.0f} "
            "real contacts (the bonds; nothing breaks).", ""]


def paired() -> list[str]:
    from benchmarks import summarize_paired

    out = ["## The engine before and after this session's change, in one run", "",
           "Two paired runs, 75 min apart on the same host. The UCS peak is the same number "
           "in both trees of every pair. On the 10^5 threaded case the two runs disagree "
           "(after/before 1.33 in the first, 0.90 in the second): that is the host's spread, "
           "not the change (history.md, 2026-12-18).", ""]
    for folder in PAIRED:
        out += [f"**{folder.name}**", "", summarize_paired.render(folder), ""]
    return out


PHASE_NAMES = {"contact_forces": "contact-force loop", "integration_walls_bookkeeping":
               "integration, walls, bookkeeping (the rest)", "neighbour_rebuild_spread":
               "neighbour rebuild (spread over the steps)", "python_per_advance_call_spread":
               "Python, per `advance` call (spread over 50 steps)", "whole_step": "whole step"}


def phases() -> list[str]:
    runs = {}
    for f in sorted(PHASES.glob("phases_*_*.jsonl")):
        tag = f.stem.split("_")[1]
        lines = [json.loads(x) for x in f.read_text().splitlines() if x.strip()]
        runs.setdefault(tag, []).append((f, lines[0]["machine"], lines[1]["results"]))
    cases = list(runs["after"][0][2])
    out = ["## Where a step's time goes (ns per contact-update, one core)", "",
           "`python benchmarks/profile_engine.py --sections d --steps 1000 --rounds 3`, run "
           "twice on the code after (commit "
           f"{runs['after'][0][1]['engine']['git_head']}), then twice on the code before "
           f"(commit {runs['before'][0][1]['engine']['git_head']}, in a worktree) (raw "
           "`results/session9/phases_*.jsonl`; "
           f"{_host(runs['after'][0][1])}). Median of the rounds of each run; the rest of the "
           "step is the whole step minus the other phases, so it carries their noise.", ""]
    for case in cases:
        n = runs["after"][0][2][case]
        out += [f"**{case}** ({n['n_particles']:,} disks, {n['n_contacts']:,} contacts)", "",
                "| phase | " + " | ".join(f"{tag} {k + 1}" for tag in ("before", "after")
                                           for k in range(len(runs[tag]))) + " |",
                "|---|" + "---|" * sum(len(v) for v in runs.values())]
        for key, label in PHASE_NAMES.items():
            cells = [f"{r[2][case]['ns_per_contact_update'][key]:.2f}"
                     for tag in ("before", "after") for r in runs[tag]]
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        cells = [f"{r[2][case]['ms_per_rebuild']:.2f}" for tag in ("before", "after")
                 for r in runs[tag]]
        out += [f"| ms per rebuild | " + " | ".join(cells) + " |", ""]
    return out


def bandwidth() -> list[str]:
    files = sorted(BANDWIDTH.parent.glob(BANDWIDTH.name))
    out = ["## What a second thread can add on this machine", "",
           "`python benchmarks/memory_bandwidth.py --rounds 5 --out ...` (raw "
           "`results/session9/memory_bandwidth_*.json`): STREAM triad and a register-only "
           "recurrence, medians of the rounds (min-max of the 2-thread rounds in brackets), one "
           "row per run.", "",
           "| run | host | DRAM triad GB/s, 1 / 2 threads | 2 / 1 | cache-sized triad GB/s, "
           "1 / 2 threads | 2 / 1 | recurrence, 2 / 1 |", "|---|---|---|---|---|---|---|"]
    for f in files:
        d = json.loads(f.read_text())
        med, mm = d["median"], d["min_max"]
        out.append(
            f"| {f.stem.rsplit('_', 1)[-1]} | {_host(d['machine'])} | {med['dram_1']:.1f} / "
            f"{med['dram_2']:.1f} ({mm['dram_2'][0]:.1f}-{mm['dram_2'][1]:.1f}) | "
            f"{d['dram_ratio_2_threads_vs_1']:.2f}x | {med['l3_1']:.1f} / {med['l3_2']:.1f} "
            f"({mm['l3_2'][0]:.1f}-{mm['l3_2'][1]:.1f}) | {d['l3_ratio_2_threads_vs_1']:.2f}x | "
            f"{d['compute_ratio_2_threads_vs_1']:.2f}x |")
    out += ["", "Arithmetic doubles on two threads every time; what two threads get from memory "
            "changes from run to run (the host's other guests share it). The threaded force "
            "phase at 10^5 disks moves its contact state (about 40 MB per step, read and "
            "written) besides its arithmetic, so its 2-thread ratio follows the memory's.", ""]
    return out


def main_job() -> list[str]:
    d = json.loads(MAIN_JOB.read_text())
    b = json.loads(MAIN_JOB_BEFORE.read_text())
    tests = ", ".join(f"{t['test']} {t['steps']:,} steps" for t in d["tests"])
    stages = ", ".join(f"{k.removeprefix('c')} MPa {v:,}" for k, v in d["triaxial_stage_steps"].items())
    same = all(d["same_as_record"].values())
    return ["## The main job on this machine", "",
            f"`python benchmarks/main_job.py --workers {d['workers']} --json benchmarks/{_rel(MAIN_JOB)}` "
            f"({_host(d['machine'])}; specimens {'cached' if d['specimens_cached'] else 'made fresh'}): "
            f"**{d['wall_s']:.0f} s wall**, {d['cpu_s']:.0f} s CPU, largest process "
            f"{d['peak_rss_mb_largest_process']:.0f} MB. {tests} (triaxial stages: {stages}). "
            f"The six properties are the same numbers as `{d['record']}`: "
            f"{'yes' if same else 'NO'}.", "",
            f"The same command before the pool took the longest units first ({_rel(MAIN_JOB_BEFORE)}: "
            f"{b['how']}): {b['provenance_wall_s']:.0f} s wall, {b['user_s']:.0f} s CPU.", ""]


def render() -> str:
    lines = ["# Engine benchmark results", "",
             "Rendered by `python benchmarks/render_results.py` from the raw files under "
             "`benchmarks/results/` (`rocklab validate all` re-renders and compares it): the "
             "latest measurement of each benchmark. A figure from a shared host is only "
             "comparable with figures of the same run; ratios of interleaved runs are the "
             "robust ones. Earlier rounds: `history.md`.", ""]
    for part in (main_job, paired, phases, bandwidth, threads_ab, threads, models, throughput, yade,
                 yade3d, loading):
        lines += part()
    return "\n".join(lines).rstrip() + "\n"


def main() -> None:
    publish(OUT, render())


if __name__ == "__main__":
    main()
