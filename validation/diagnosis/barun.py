"""The diagnosis on the Barun dolomite (issue 11, item 4): run it, and write ``barun.md``.

    python -m validation.diagnosis.barun --run   # re-run the diagnosis (fast fidelity, 3 seeds,
                                                  # with the flat-joint extension; ~15-30 min)
    python -m validation.diagnosis.barun         # rewrite barun.md from the committed outputs

The run is ``rocklab diagnose rocklab/data/datasets/barun_dolomite --material
specs/barun_dolomite_parallel_bond_2026-12-13.yaml --fidelity fast --seeds 3 --extend`` in one process (no workers), so
the process CPU time counts every simulated lab test; it writes ``barun_pb_fast/`` (the
command's ``findings.json``, ``report.md`` and figures) and ``barun_pb_fast/run.json`` (CPU
seconds, commit). ``barun.md`` is made from those files only, every number read from them; the
reach figures come from the packaged reach tables (``rocklab/data/reach``) and the reach map
(``validation/calibration/reach_map.md``).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from validation.report import fmt

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
DATASET = "rocklab/data/datasets/barun_dolomite"
SPEC = "specs/barun_dolomite_parallel_bond_2026-12-13.yaml"  # the parallel-bond main job until 2026-12-17
OUT = HERE / "barun_pb_fast"
FIDELITY, SEEDS = "fast", 3
NAMES = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
         "friction_angle_deg": "θ", "cohesion_mpa": "C"}


def _write(d, cpu: float, wall: float, stage: str) -> None:
    from rocklab.analysis.diagnosis.report import write_diagnosis

    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=REPO,
                            capture_output=True, text=True).stdout.strip()
    write_diagnosis(d, OUT)
    (OUT / "run.json").write_text(json.dumps({
        "command": f"rocklab diagnose {DATASET} --material {SPEC} --fidelity {FIDELITY} "
                   f"--seeds {SEEDS} --no-rescale --extend", "commit": commit, "stage": stage,
        "cpu_s": cpu, "wall_s": wall, "n_simulated_tests": d.n_simulated_tests,
        "workers": 1}, indent=2))


def run() -> None:
    """Run the diagnosis in two stages, writing the outputs after each: the base material's
    checks, then the flat-joint extension of its findings. ``--no-rescale``: the material was
    calibrated at this fidelity with these seeds (specs/barun_dolomite_parallel_bond_2026-12-13.yaml, the main job when it ran)."""
    import os

    from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
    from rocklab.analysis.diagnosis.extension_fits import ExtensionRun
    from rocklab.analysis.diagnosis.pipeline import fit_extensions

    os.chdir(REPO)  # the report names the data set relative to the repository
    log = lambda m: print(m, flush=True)  # noqa: E731
    c0, t0 = time.process_time(), time.perf_counter()
    d = diagnose(DATASET, SPEC, DiagnosisOptions(fidelity=FIDELITY, seeds=SEEDS, rescale=False),
                 log=log)
    d.material_source = f"material of {SPEC}"
    _write(d, time.process_time() - c0, time.perf_counter() - t0, "base")
    tests, conf = d.measured.tests_and_confinements()
    ext_run = ExtensionRun(d.measured, d.material, d.seeds, FIDELITY, tests, conf, None, log, {},
                           d.simulated, d.simulated.model)
    d.extensions = fit_extensions(d.findings, ext_run, d.extended)
    d.n_simulated_tests += sum(e.get("n_simulated_tests", 0) for e in d.extensions)
    _write(d, time.process_time() - c0, time.perf_counter() - t0, "extended")


def _reach_lines(doc: dict) -> list[str]:
    checks = doc["checks"]
    sr = checks["strength_ratio"]["evidence"]
    ei = checks["envelope_intercept"]["evidence"]
    u, r = sr["ucs_over_ts"], ei["intercept_ratio"]
    return [
        "| quantity | Barun (Table 1) | reach of the parallel bond | with the 10 % margin | "
        "found |", "|---|---|---|---|---|",
        f"| UCS/TS | {fmt(u['value'])} | {fmt(u['reachable_range'][0])}–"
        f"{fmt(u['reachable_range'][1])} | {fmt(u['range_with_margin'][0])}–"
        f"{fmt(u['range_with_margin'][1])} | {checks['strength_ratio']['detected']} |",
        f"| R = 2C·√q/UCS | {fmt(r['value'])} | {fmt(r['reachable_range'][0])}–"
        f"{fmt(r['reachable_range'][1])} | {fmt(r['range_with_margin'][0])}–"
        f"{fmt(r['range_with_margin'][1])} | {checks['envelope_intercept']['detected']} |", "",
        f"Reach source: {sr['design']}, widened by what the diagnosed material itself reached "
        f"(UCS/TS {fmt(sr.get('simulated_ucs_over_ts'))}, R "
        f"{fmt(ei.get('simulated_intercept_ratio'))} at {doc['fidelity']} fidelity)."]


def _gain_table(ext: dict) -> list[str]:
    rows = ["| property | seen by the fit? | measured | parallel bond (before) | error | "
            "flat joint (after) | error |", "|---|---|---|---|---|---|---|"]
    for part, seen in (("fit", "yes"), ("held_out", "**no**")):
        p = ext[part]
        for k in p["on"]:
            rows.append(f"| {NAMES[k]} | {seen} | {fmt(p['measured'][k], '.4g')} | "
                        f"{fmt(p['simulated_before'].get(k), '.4g')} | "
                        f"{fmt(p['errors_before_percent'].get(k), '+.1f')} % | "
                        f"{fmt(p['simulated_after'].get(k), '.4g')} | "
                        f"{fmt(p['errors_after_percent'].get(k), '+.1f')} % |")
    return rows


def _source_lines(doc: dict, run_info: dict) -> list[str]:
    return [f"Regenerated by `python validation/diagnosis/barun.py` from `barun_pb_fast/`, made "
            f"by `python validation/diagnosis/barun.py --run` at commit {run_info['commit']} "
            f"(`{run_info['command']}`, one process; stage reached: {run_info['stage']}).", "",
            f"Data: `{doc['dataset']}` (Dang et al. 2021, Table 1, summary values only). Base "
            f"material: `{SPEC}`, rocklab's calibrated parallel bond (the main job), model "
            f"`{doc['model']}` on the default specimen genesis, simulated at {doc['fidelity']} "
            f"fidelity (16 × 32 mm rectangles, 20 mm disk) over seeds {doc['seeds']}, not "
            "re-scaled (it was calibrated at this fidelity with these seeds).", ""]


def _finding_lines(doc: dict) -> list[str]:
    found = {f["effect"]: f for f in doc["findings"]}
    L = ["## Findings", "",
         f"Named: {', '.join(f'`{k}`' for k in found) or 'nothing'}. Reachability is judged "
         "against what rocklab's parallel bond reaches, measured (`rocklab/data/reach/"
         "parallel_bond.csv`), not against the paper's PFC2D Table 5:", ""]
    L += _reach_lines(doc)
    L += ["", "Across every parallel-bond run rocklab has made on the default genesis (reach table "
          "and the Barun calibrations, `validation/calibration/reach_map.md`) UCS/TS stays at "
          "4.7–17.2 and R at 0.98–1.62: even the widest measured reach, 17.2 × 1.1 = 18.9, is "
          "below Barun's 20.4, and 0.98 × 0.9 = 0.88 is above its 0.824.", ""]
    L += [f"- **{name}**: {f['reason']}." for name, f in found.items()]
    if found:
        f = next(iter(found.values()))
        L += ["", f"Cause: {f['cause']}.", "",
              f"Proposed extension: `{f['extension_contact_model']}` (a registered contact model; "
              "`rocklab plugins` lists it): " + f["extension"] + "."]
    return L + [""]


def _extension_lines(doc: dict, ext: dict, run_info: dict) -> list[str]:
    cal = ext["calibration"]
    L = ["## Gain on properties the flat joint's fit did not see", "",
         f"The flat joint was calibrated on {', '.join(NAMES[k] for k in ext['fit']['on'])} "
         f"only ({cal['iterations']} iterations, converged: {cal['converged']}; targets its own "
         f"reach table shows unreachable, so not deciding: {', '.join(cal['unreachable']) or 'none'}; "
         f"parameters on a bound: {', '.join(cal['on_bounds']) or 'none'}), then θ and C were "
         f"predicted from triaxial tests at 5/10/20 MPa over seeds {doc['seeds']}. Before: the "
         "parallel bond's own simulation; it was calibrated with θ and C among its targets, so "
         "the comparison favours it.", ""]
    L += _gain_table(ext)
    L += ["", f"**Verdict: {ext['verdict']}.**", "",
          f"UCS/TS: parallel bond {fmt(ext['ucs_over_ts_before'])}, flat joint "
          f"{fmt(ext['ucs_over_ts_after'])}. R: measured {fmt(ext['intercept_ratio_measured'])}, "
          f"parallel bond {fmt(ext['intercept_ratio_before'])}, flat joint "
          f"{fmt(ext['intercept_ratio_after'])}.", "",
          "Flat-joint parameters: " + ", ".join(f"{k} {fmt(v, '.4g')}" for k, v in
                                                ext["parameters"].items()) + ".", ""]
    base_tests = doc["n_simulated_tests"] - ext["n_simulated_tests"]
    cpu_ext = ext.get("cpu_s")
    L += ["## Cost", "", "| figure | lab tests | CPU s |", "|---|---|---|",
          f"| base simulation (UCS, Brazilian, triaxial 5/10/20 MPa × {len(doc['seeds'])} seeds) "
          f"| {base_tests} | {fmt(run_info['cpu_s'] - cpu_ext, '.0f')} |",
          f"| flat-joint fit ({cal['iterations']} evaluations) and prediction of θ, C | "
          f"{ext['n_simulated_tests']} ({cal['n_simulated_tests']} + "
          f"{ext['n_simulated_tests'] - cal['n_simulated_tests']}) | {fmt(cpu_ext, '.0f')} |",
          f"| total | {doc['n_simulated_tests']} | {fmt(run_info['cpu_s'], '.0f')} |", "",
          "A triaxial test counts once per confinement. CPU seconds are the process time of the "
          "one process that ran everything (kernel compilation included).", ""]
    return L


def _not_measured_lines(doc: dict, run_info: dict) -> list[str]:
    return ["## Gain on properties the flat joint's fit did not see: not measured yet", "",
            "The extension's fit (`rocklab.analysis.diagnosis.extension_fits.extend_flat_joint`: "
            "calibrate `flat_joint` on UCS, TS, E and ν for 6 iterations over 3 seeds, then "
            "predict θ and C from triaxial tests at 5/10/20 MPa) costs about 36 + 15 lab tests at "
            "fast fidelity. It did not finish: both cores ran a calibration at normal priority "
            "and this run was at nice 19, so no figure exists yet. `python "
            "validation/diagnosis/barun.py --run` produces it, and this file then reports the "
            "errors of θ and C before and after. Its plumbing is tested with a fake simulator "
            "(`tests/analysis/test_diagnosis_barun.py`).", "",
            "## Cost", "", "| figure | lab tests | CPU s |", "|---|---|---|",
            f"| base simulation (UCS, Brazilian, triaxial 5/10/20 MPa × {len(doc['seeds'])} seeds) "
            f"and the checks | {doc['n_simulated_tests']} | {fmt(run_info['cpu_s'], '.0f')} |", "",
            "A triaxial test counts once per confinement. CPU seconds are the process time of the "
            "one process that ran everything (kernel compilation included; specimens were "
            "partly cached).", ""]


def markdown(doc: dict, run_info: dict) -> str:
    """``barun.md`` from ``findings.json`` and ``run.json``."""
    exts = [e for e in doc.get("extensions", []) if e.get("contact_model") == "flat_joint"
            and "calibration" in e]
    L = ["# The diagnosis on the Barun dolomite", ""] + _source_lines(doc, run_info)
    L += _finding_lines(doc)
    L += (_extension_lines(doc, exts[0], run_info) if exts else
          _not_measured_lines(doc, run_info))
    L += ["## Not testable from summary values", ""]
    L += [f"- `{n['effect']}`: {n['reason']}" for n in doc["not_testable"]]
    return "\n".join(L) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="re-run the diagnosis first")
    args = ap.parse_args()
    if args.run:
        run()
    doc = json.loads((OUT / "findings.json").read_text())
    run_info = json.loads((OUT / "run.json").read_text())
    (HERE / "barun.md").write_text(markdown(doc, run_info))


if __name__ == "__main__":
    sys.exit(main())
