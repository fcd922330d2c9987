"""Grain interlock hidden by another model: flat-jointed engine data diagnosed against the
parallel bond (issue 14, item 1: "grain interlock by engine data from a different model").

    python -m validation.diagnosis.interlock_flat_joint run       # engine, about 40 CPU min
    python -m validation.diagnosis.interlock_flat_joint report    # interlock_flat_joint.md

``run``: the "measured" data set is the engine with the flat joint of the Barun main job
(``specs/barun_dolomite.yaml``: its material and its installation gap), packing seeds 101-105 at
the cheap fidelity, the programme of ``interlock_fast.py`` (UCS curves, Brazilian TS, triaxial
peaks at 8/16/32/48 MPa). The diagnosis is the one of ``interlock_fast.py``: the parallel-bond
BASE material of ``tests/analysis/test_diagnosis.py``, 6 seeds, its E and UCS re-scaled to the
data first, no extension. Nothing in that base or in any parallel-bond extension is the flat
joint, so what the diagnosis names comes from the data and not from the generator. The null
twin is ``interlock_fast.py``'s rolling friction 0: parallel-bond engine data with the same
seeds and programme against the same base.

The engine data the diagnosis saw are kept in ``interlock_flat_joint/`` (``data/``, the measured
data set in the project's lab-data format, and ``simulated.json``, the base's simulated seeds);
``interlock_fast.replay`` re-runs the checks on them without the engine
(``tests/analysis/test_diagnosis_interlock.py``). One JSON line in ``interlock_flat_joint.jsonl``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from validation.diagnosis import interlock_fast  # the shared programme, record and replay
from validation.materials import BASE

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RAW = HERE / "interlock_flat_joint.jsonl"
FOLDER = HERE / "interlock_flat_joint"
OUT = HERE / "interlock_flat_joint.md"
SPEC = ROOT / "specs" / "barun_dolomite.yaml"
SEEDS = list(range(101, 106))



def rock() -> tuple[dict, dict]:
    """The flat joint of the main job: (material fields without ``model``, genesis options)."""
    from rocklab.spec.models import load_material_spec, load_run_spec

    material = load_material_spec(SPEC, model="flat_joint")
    rect = load_run_spec(SPEC).specimens["rect"]
    return dict(material), {"installation_gap_ratio": float(rect.installation_gap_ratio)}


def measure(sim_seeds: int) -> dict:
    import shutil

    import numpy as np

    from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
    from rocklab.analysis.synthetic import EngineLab, engine_dataset

    cpu0 = time.process_time()
    if FOLDER.exists():
        shutil.rmtree(FOLDER)
    FOLDER.mkdir(parents=True)
    material, genesis = rock()
    ds = engine_dataset(FOLDER / "data", material,
                        EngineLab(seeds=SEEDS, fidelity="fast",
                                  tests=("ucs", "brazilian", "triaxial"),
                                  confining_mpa=interlock_fast.CONFINING, model="flat_joint",
                                  genesis=genesis), name="engine-flat-joint-barun")
    cpu_data = time.process_time() - cpu0
    d = diagnose(ds, BASE, DiagnosisOptions(fidelity="fast", seeds=sim_seeds, extend=False))
    interlock_fast.save_simulated(d.simulated, FOLDER / "simulated.json")
    sim_theta = [float(x) for x in d.simulated.friction_angles()]
    return {"rock": "flat_joint", "material": material, "genesis": genesis,
            "measured_seeds": SEEDS, "simulated_seeds": sim_seeds,
            "confining_mpa": list(interlock_fast.CONFINING),
            "checks": {r.effect: interlock_fast.check_record(r) for r in d.results},
            "findings": [r.effect for r in d.findings],
            "causes": {f["effect"]: [f["cause"], f["extension"]] for f in d.to_json()["findings"]},
            "folder": FOLDER.relative_to(ROOT).as_posix(),
            "measured_friction_angle_deg": float(d.measured.friction_angle_deg),
            "measured_ucs_over_ts": float(ds.property_values()["ucs_mpa"]
                                          / ds.property_values()["tensile_strength_mpa"]),
            "simulated_ucs_over_ts": float(np.mean(d.simulated.ucs_values())
                                           / np.mean(d.simulated.ts_values())),
            "simulated_friction_angle_mean": float(np.nanmean(sim_theta)),
            "cpu_data_s": cpu_data, "cpu_s": time.process_time() - cpu0}


def load() -> list[dict]:
    return [json.loads(x) for x in RAW.read_text().splitlines() if x.strip()] if RAW.exists() else []


def report() -> str:
    recs = load()
    if not recs:
        raise SystemExit(f"{RAW.name}: nothing yet; `interlock_flat_joint.py run` first")
    r = recs[-1]
    null = next((x for x in interlock_fast.load() if x["rolling_friction"] == 0.0), None)
    effects = list(r["checks"])
    L = ["# Grain interlock hidden by the flat joint, diagnosed against the parallel bond", "",
         "Rendered by `python validation/diagnosis/interlock_flat_joint.py report` from "
         f"`interlock_flat_joint.jsonl` (commit {r['commit']}) and, for the null twin, "
         "`interlock_fast.jsonl` (rolling friction 0). The measured data: the engine with the "
         "flat joint of `specs/barun_dolomite.yaml` (installation gap "
         f"{r['genesis']['installation_gap_ratio']:g} mean radii), packing seeds "
         f"{r['measured_seeds'][0]}–{r['measured_seeds'][-1]}, cheap fidelity, peaks at 0 and "
         + ", ".join(f"{c:g}" for c in r["confining_mpa"]) + " MPa. The diagnosis: the "
         f"parallel-bond base of `interlock_fast.md`, {r['simulated_seeds']} seeds, E and UCS "
         "re-scaled, family-wise alpha 0.01 (Holm). The data it saw are in "
         "`interlock_flat_joint/`.", "",
         "| measured rock | θ measured | θ simulated | findings | " + " | ".join(effects)
         + " | CPU |", "|---|---|---|---|" + "---|" * (len(effects) + 1)]

    def row(label, rec):
        cells = [interlock_fast.verdict_cell(rec["checks"].get(e)) for e in effects]
        return (f"| {label} | {rec['measured_friction_angle_deg']:.1f}° | "
                f"{rec['simulated_friction_angle_mean']:.1f}° | "
                + (", ".join(rec.get("findings", [])) or "none") + " | " + " | ".join(cells)
                + f" | {rec['cpu_s'] / 60:.1f} min |")

    L.append(row("flat joint (hidden interlock)", r))
    if null is not None:
        L.append(row("parallel bond (null twin, interlock_fast mu_r 0)", null))
    for eff, cause in (r.get("causes") or {}).items():
        L += ["", f"* **{eff}**: cause named: {cause[0]}; extension proposed: {cause[1]}."]
    text = "\n".join(L) + "\n"
    OUT.write_text(text)
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cmd", choices=("run", "report"))
    ap.add_argument("--sim-seeds", type=int, default=6, help="simulated seeds of the base (run)")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        from rocklab.results.store import source_commit

        commit = source_commit()
        rec = measure(args.sim_seeds)
        rec.update(commit=commit["short"], dirty=commit["dirty"])
        with RAW.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")
    print(report())


if __name__ == "__main__":
    main()
