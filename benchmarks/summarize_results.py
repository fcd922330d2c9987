"""Markdown tables from the raw JSON that run_all.sh leaves in benchmarks/results/.

    python -m benchmarks.summarize_results [results_dir]
"""
from __future__ import annotations

import json
import re
import statistics
import sys
from pathlib import Path

D = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent / "results"


def load(name):
    p = D / name
    return json.loads(p.read_text()) if p.exists() else None


def lines(name):
    p = D / name
    return [json.loads(x) for x in p.read_text().splitlines() if x.strip()] if p.exists() else []


def m(x):
    return f"{x / 1e6:.1f}"


print("## Throughput (engine_throughput.py, 2,000 steps, 5 repeats)\n")
print("| case | procs | n_particles / n_contacts (active) | ms/step | contact-updates/s: median [min-max] | "
      "active c-u/s | ns per contact (active) | CPU-time c-u/s | rebuilds per run | load 1-min start/end |")
print("|---|---|---|---|---|---|---|---|---|---|")
for f, label in (("throughput_paper_1proc.json", "paper 80x40 mm"),
                 ("throughput_paper_2proc.json", "paper 80x40 mm"),
                 ("throughput_pack10k_file_1proc.json", "pack2d_N10000, file order"),
                 ("throughput_pack10k_file_2proc.json", "pack2d_N10000, file order"),
                 ("throughput_pack10k_morton_1proc.json", "pack2d_N10000, Morton")):
    d = load(f)
    if not d:
        continue
    procs = d["threads"]
    if procs == 1:
        ms = f"{d['ms_per_step']:.3f}"
        cpu = m(d["contact_updates_per_cpu_s"])
        ns = f"{d['ns_per_contact_update']:.1f} ({d['ns_per_active_contact_update']:.1f})"
        reb = d["n_rebuilds_per_run"][0]
    else:
        pp = d["per_process"]
        ms = " / ".join(f"{p['ms_per_step']:.3f}" for p in pp)
        cpu = "-"
        ns = " / ".join(f"{p['ns_per_contact_update']:.1f}" for p in pp) + " (per proc)"
        reb = pp[0]["n_rebuilds_per_run"][0]
    la = d["machine"]["loadavg_at_start"][0], d["machine"]["loadavg_at_end"][0]
    print(f"| {label} | {procs} | {d['n_particles']} / {d['n_contacts']:.0f} ({d['n_active_contacts']:.0f}) | {ms} | "
          f"{m(d['contact_updates_per_s'])} [{m(d['contact_updates_per_s_min'])}-{m(d['contact_updates_per_s_max'])}] M | "
          f"{m(d['active_contact_updates_per_s'])} M | {ns} | {cpu} M | {reb} | {la[0]:.1f} / {la[1]:.1f} |")
d = load("throughput_paper_1proc.json")
if d:
    print(f"\nengine: {d['machine'].get('engine')}, {d['machine']['cpu_model']}, numba {d['numba_version']}")

print("\n## Side by side with YADE (pack2d_N10000, cohfrict, 1 thread, interleaved)\n")
yade = []
p = D / "yade_cohfrict_1thread.txt"
if p.exists():
    for line in p.read_text().splitlines():
        mm = re.search(r"ms/step=([\d.]+).*realContacts\(avg\)=(\d+).*ns/contact-update=([\d.]+)", line)
        if mm:
            yade.append((float(mm[1]), int(mm[2]), float(mm[3])))
rf = lines("throughput_pack10k_file_next_to_yade.jsonl")
rm = lines("throughput_pack10k_morton_next_to_yade.jsonl")
if yade:
    ym = statistics.median(a[0] for a in yade)
    print("| code | runs ms/step | median ms/step | ns per active contact (median) | ratio YADE / code |")
    print("|---|---|---|---|---|")
    print(f"| YADE 2023.02a cohfrict, cloud order | {', '.join(f'{a[0]:.2f}' for a in yade)} | {ym:.2f} | "
          f"{statistics.median(a[2] for a in yade):.0f} | 1 |")
    for label, rs in (("rocklab, file order (= YADE's cloud order)", rf), ("rocklab, Morton order", rm)):
        if rs:
            v = [r["ms_per_step"] for r in rs]
            med = statistics.median(v)
            print(f"| {label} | {', '.join(f'{a:.3f}' for a in v)} | {med:.3f} | "
                  f"{statistics.median(r['ns_per_active_contact_update'] for r in rs):.1f} | {ym / med:.1f} |")

print("\n## Scaling (engine_scaling.py)\n")
for f in ("scaling_morton.jsonl", "scaling_file.jsonl", "scaling_genesis_1k.jsonl"):
    rows = lines(f)
    if not rows:
        continue
    print(f"\n`{f}`\n")
    print("| n_particles | n_contacts | steps | ms/step (wall) | ms/step (CPU) | ns/contact (wall) | ns/contact (CPU) | "
          "rebuilds/run | ms per rebuild | peak RSS MB |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "summary" in r:
            s = r["summary"]
            print(f"\nsummary: fit b = {s['b_ns_per_contact']:.1f} ns/contact (wall, r2 {s['r2']:.3f}), "
                  f"{s.get('b_ns_per_contact_cpu', float('nan')):.1f} ns/contact (CPU, r2 {s.get('r2_cpu', float('nan')):.3f}); "
                  f"ratio ns/contact largest/smallest = {s['ns_per_contact_ratio_largest_vs_smallest']:.2f} (wall), "
                  f"{s.get('ns_per_contact_ratio_largest_vs_smallest_cpu', float('nan')):.2f} (CPU); "
                  f"peak RSS at N={s['largest_n']}: {s['peak_rss_mb_largest']:.0f} MB (< 1 GiB: {s['peak_rss_under_1GiB']}); "
                  f"load at start {s['machine']['loadavg_at_start'][0]:.1f}")
            continue
        print(f"| {r['n_particles']} | {r['n_contacts']:.0f} | {r['steps']} | {r['ms_per_step']:.3f} | "
              f"{r['ms_per_step_cpu']:.3f} | {r['ns_per_contact_update']:.1f} | "
              f"{r.get('ns_per_contact_update_cpu', 1e6 * r['ms_per_step_cpu'] / r['n_contacts']):.1f} | "
              f"{r['n_rebuilds_per_run'][0]} | {r['ms_per_rebuild']:.2f} | {r['peak_rss_mb']:.0f} |")

print("\n## UCS of the paper specimen (ucs_paper_specimen.py)\n")
print("| run | wall_s | CPU s | steps | ms/step | peak MPa | strain at peak | E GPa | cracks (t/s) | rebuilds | load start |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for k in (1, 2, 3):
    d = load(f"ucs_{k}.json")
    if d:
        c = d["cracks_by_mode"]
        print(f"| {k} | {d['wall_s']:.1f} | {d['cpu_s']:.1f} | {d['steps']} | {d['ms_per_step']:.3f} | "
              f"{d['peak_stress_mpa']:.1f} | {d['axial_strain_at_peak']:.4f} | {d['young_modulus_gpa_10_50pct']:.1f} | "
              f"{c['tensile']}/{c['shear']} | {d['n_rebuilds']} | {d['machine']['loadavg_at_start'][0]:.1f} |")

print("\n## Profile\n")
for f in ("profile_abc.jsonl",):
    for d in lines(f):
        if "machine" in d:
            print(f"\n`{f}`: engine {d['machine']['engine']}, load at start {d['machine']['loadavg_at_start'][0]:.1f}\n")
            continue
        sec = d["section"]
        if sec == "loading":
            print("| case (paper specimen) | ms/step CPU median | min | paired ratio vs static | rebuilds/run | wall contacts |")
            print("|---|---|---|---|---|---|")
            for k, r in d["results"].items():
                print(f"| {k} | {r['ms_per_step_median']:.3f} | {r['ms_per_step_min']:.3f} | "
                      f"{r['paired_ratio_vs_ref_median']:.3f} | {r['n_rebuilds_per_run']} | {r['n_wall_contacts']} |")
        elif sec == "rebuild":
            print("\n| model | ms per rebuild | of which candidate_keys | one step ms | rebuild = steps |")
            print("|---|---|---|---|---|")
            for k, r in d["results"].items():
                print(f"| {k} ({r['n_particles']}/{r['n_contacts']}) | {r['ms_per_rebuild']:.2f} | "
                      f"{r['ms_candidate_keys']:.2f} | {r['ms_one_step']:.3f} | {r['rebuild_in_steps']:.1f} |")
        elif sec == "python":
            print(f"\nPython overhead per Model.advance call: {d['us_overhead_per_advance_call']:.0f} us "
                  f"({d['ms_total_median']})\n")
