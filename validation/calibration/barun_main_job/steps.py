"""The main job's calibration steps at the paper's geometry: raw files and the table made from them.

Each step is one run of a full Barun spec (UCS, Brazilian, triaxial 5/10/20 MPa on Dang et al.
2021 Table 3's geometry, packing seed 1 unless the spec says otherwise) with a flat-jointed
material changed by hand from the step before. ``extract`` keeps, per step, in ``steps/``:

- ``<step>.yaml``: the spec that ran (as written);
- ``<step>_summary.json``: the run's ``summary.json`` (properties, per-test values, provenance);
- ``<step>_ucs.csv``: the UCS test's curve (axial stress, measurement-circle strains, cracks);
- ``<step>_failure.json``: the UCS failure pattern from its crack log
  (:func:`rocklab.labtests.base.failure_pattern`).

``report`` writes ``steps.md``: the micro-parameters, the errors against Table 1, the envelope
intercept ratio R = 2C sqrt(q)/UCS, UCS/TS, and how nu at half the peak splits into the
elastic part (nu at 10 % of the peak, against the regular-lattice value (kappa-1)/(3 kappa+1))
and the part that pre-peak cracking adds.

    python -m validation.calibration.barun_main_job.steps extract step4 RUN_DIR SPEC.yaml
    python -m validation.calibration.barun_main_job.steps verify step6 SPEC.yaml RUN_DIR [...]
    python -m validation.calibration.barun_main_job.steps report

``verify`` keeps the summaries of runs of a step's material on other packing seeds
(``run.packing_seeds``); ``report`` adds, per verified step, each seed's properties and the
mean ± sd over the seeds with the step's own seed 1.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
STEPS = HERE / "steps"
#: Dang et al. 2021, Table 1 (Barun dolomite), the data set's properties
MEASURED = {"ucs_mpa": 159.65, "tensile_strength_mpa": 7.84, "young_gpa": 24.16,
            "poisson": 0.238, "friction_angle_deg": 53.77, "cohesion_mpa": 21.52}
SHORT = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
         "friction_angle_deg": "θ", "cohesion_mpa": "C"}
PARAMS = {"emod_gpa": "E* GPa", "kratio": "κ*", "fj_tensile_mpa": "σc MPa",
          "fj_cohesion_mpa": "c MPa", "friction": "μ", "fj_friction_angle_deg": "φ °"}
LOCALIZED = 0.5  # rocklab.labtests.base.LOCALIZED_INDEX (checked by the tests)
CURVE = ("axial_stress_mpa", "axial_strain", "circle_axial_strain", "circle_lateral_strain",
         "n_cracks_tensile", "n_cracks_shear")


def extract(step: str, run_dir: Path, spec: Path) -> None:
    """Copy a finished run's spec, summary and UCS curve into ``steps/`` under ``step``."""
    import h5py

    from rocklab.labtests.base import failure_pattern

    summary = json.loads((run_dir / "summary.json").read_text())
    if summary.get("status") != "complete":
        sys.exit(f"{run_dir}/summary.json: status {summary.get('status')!r}, not complete")
    STEPS.mkdir(exist_ok=True)
    (STEPS / f"{step}.yaml").write_text(_relative_dataset(spec))
    (STEPS / f"{step}_summary.json").write_text((run_dir / "summary.json").read_text())
    with h5py.File(run_dir / "result.h5", "r") as f:
        name = next(k for k in f["tests"] if k.split("_", 1)[1] == "ucs")
        curves = f["tests"][name]["curves"]
        cols = [curves[c][:] for c in CURVE]
        cracks = {k: f["tests"][name]["cracks"][k][:] for k in ("x_m", "y_m", "mode", "step")}
        sp = f["specimens"]["rect"]
        k_peak = int(curves["axial_stress_mpa"][:].argmax())
        pattern = failure_pattern(cracks, sp["x"][:], sp["y"][:], sp["radius"][:],
                                  int(curves["step"][k_peak]))
    (STEPS / f"{step}_failure.json").write_text(json.dumps(pattern, indent=1) + "\n")
    with open(STEPS / f"{step}_ucs.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CURVE)
        for row in zip(*cols):
            w.writerow([f"{v:.9g}" for v in row])


def _relative_dataset(spec: Path) -> str:
    """The spec's text with ``measured.dataset`` made relative to ``steps/`` (specs name their
    data set relative to their own folder)."""
    import os

    lines = []
    for line in spec.read_text().splitlines():
        key, sep, value = line.partition("dataset:")
        if sep and key.strip() == "":
            target = (spec.parent / value.strip()).resolve()
            line = f"{key}dataset: {os.path.relpath(target, STEPS)}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def _material(spec_file: Path) -> dict:
    from ruamel.yaml import YAML

    return dict(YAML(typ="safe").load(spec_file.read_text())["material"])


def _curve(path: Path) -> dict[str, list[float]]:
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return {c: [float(r[c]) for r in rows] for c in CURVE}


def nu_split(curve: dict[str, list[float]]) -> dict[str, float]:
    """nu (measurement circle, secant from the origin) at 10 % and 50 % of the peak, and the
    cracks logged by then."""
    s = curve["axial_stress_mpa"]
    peak = max(s)
    k_peak = s.index(peak)
    out = {}
    for frac in (0.1, 0.5):
        i = next(i for i in range(k_peak + 1) if s[i] >= frac * peak)
        out[f"nu_{int(frac * 100)}"] = -curve["circle_lateral_strain"][i] / \
            curve["circle_axial_strain"][i]
        out[f"cracks_{int(frac * 100)}"] = curve["n_cracks_tensile"][i] + \
            curve["n_cracks_shear"][i]
    return out


def lattice_poisson(kratio: float) -> float:
    """nu of a regular triangular lattice of normal and shear springs, k_n/k_s = kappa, under an
    affine strain (plane, 2D): (kappa - 1)/(3 kappa + 1) (e.g. Griffiths & Mustoe 2001, Int. J.
    Numer. Meth. Eng. 50, 1759)."""
    return (kratio - 1.0) / (3.0 * kratio + 1.0)


def rows() -> list[dict]:
    from rocklab.mechanics import envelope_intercept_ratio

    out = []
    for spec in sorted(p for p in STEPS.glob("*.yaml") if not p.stem.startswith("verify_")):
        step = spec.stem
        summary = json.loads((STEPS / f"{step}_summary.json").read_text())
        per_seed = seed_properties(summary)
        # a run over several packing seeds: the step's row is its seed 1, as for the others
        # (its curve and failure pattern are seed 1's too); the seeds go to the verification
        props = per_seed[1] if len(per_seed) > 1 else summary["properties"]
        mat = _material(spec)
        err = {k: 100.0 * (props[k] - v) / v for k, v in MEASURED.items()}
        r = {"step": step, "material": mat, "errors": err,
             "worst": max(abs(e) for e in err.values()),
             "R": float(envelope_intercept_ratio(props["ucs_mpa"], props["friction_angle_deg"],
                                                 props["cohesion_mpa"])),
             "ucs_over_ts": props["ucs_mpa"] / props["tensile_strength_mpa"],
             "seed": summary.get("seed"), "commit": summary.get("provenance", {}).get("rocklab")}
        r.update(nu_split(_curve(STEPS / f"{step}_ucs.csv")))
        r["nu_lattice"] = lattice_poisson(float(mat["kratio"]))
        failure = STEPS / f"{step}_failure.json"
        r["failure"] = json.loads(failure.read_text()) if failure.exists() else None
        out.append(r)
    return out


def report() -> str:
    rs = rows()
    L = ["# The main job's calibration steps at the paper's geometry", "",
         "Regenerated by `python validation/calibration/barun_main_job/steps.py report` from "
         "`steps/` (each step's spec, `summary.json` and UCS curve). Flat joint, 2 elements, no "
         "slits, installation gap 0.5 mean radii, λ 1; Dang et al. 2021 Table 3 geometry, "
         "packing seed 1; errors against Table 1.", "",
         "| step | " + " | ".join(PARAMS.values()) + " | " + " | ".join(
             f"{v} %" for v in SHORT.values()) + " | worst % | R | UCS/TS |",
         "|---" * (1 + len(PARAMS) + len(SHORT) + 3) + "|"]
    for r in rs:
        m = r["material"]
        L.append(f"| {r['step']} | " + " | ".join(f"{float(m[k]):.4g}" for k in PARAMS) + " | "
                 + " | ".join(f"{r['errors'][k]:+.1f}" for k in SHORT)
                 + f" | {r['worst']:.1f} | {r['R']:.3f} | {r['ucs_over_ts']:.1f} |")
    L += ["", "Barun: R = 0.824, UCS/TS = 20.4. The paper's PFC2D calibration (Table 7): UCS "
          "−5.0 %, TS −7.6 %, E +3.1 %, ν +8.4 %, θ +7.0 %, C +7.1 %, so R = 1.04.", "",
          "## ν at half the peak: elastic part and cracking", "",
          "ν is the measurement circle's secant value (`poisson_circle`). At 10 % of the peak "
          "hardly a bond has broken (cracks column) and ν is the packing's elastic value, which follows the regular "
          "lattice's (κ−1)/(3κ+1); what cracking adds by half the peak depends on how many "
          "elements have broken by then.", "",
          "| step | κ* | lattice ν | ν at 10 % | cracks at 10 % | ν at 50 % | added by cracking "
          "| cracks at 50 % |", "|---|---|---|---|---|---|---|---|"]
    for r in rs:
        L.append(f"| {r['step']} | {float(r['material']['kratio']):.3g} | {r['nu_lattice']:.3f} "
                 f"| {r['nu_10']:.3f} | {r['cracks_10']:.0f} | {r['nu_50']:.3f} | {r['nu_50'] - r['nu_10']:+.3f} "
                 f"| {r['cracks_50']:.0f} |")
    L += ["", "## How the UCS specimen fails", "",
          "Localization index of the cracks (`failure_pattern`: 0 for damage spread evenly, "
          f"at least {LOCALIZED:g} for a band or split holding 80 % of them in at most 40 % of "
          "the area) over the whole test and after the peak, and the band's angle from the "
          "horizontal.", "",
          "| step | tensile cracks | shear cracks | all: index | after the peak: cracks | index "
          "| band ° |", "|---|---|---|---|---|---|---|"]
    for r in rs:
        f = r["failure"]
        if f is None:
            continue
        L.append(f"| {r['step']} | {f['n_cracks_tensile']:.0f} | {f['n_cracks_shear']:.0f} | "
                 f"{f['crack_localization']:.2f} | {f['n_cracks_post_peak']:.0f} | "
                 f"{f['crack_localization_post_peak']:.2f} | "
                 f"{f['crack_band_angle_deg_post_peak']:.0f} |")
    L += verification_report()
    return "\n".join(L) + "\n"


def seed_properties(summary: dict) -> dict[int, dict[str, float]]:
    """Each packing seed's six properties from a run's per-test summaries (a run with
    ``run.packing_seeds`` tags each test with ``packing_seed``; without, the run's ``seed``):
    UCS, E, nu from the UCS test, TS from the Brazilian, theta and C from the line through the
    UCS and the triaxial peaks (:func:`rocklab.mechanics.rock_envelope`, the runner's fit)."""
    from rocklab.mechanics import rock_envelope

    out: dict[int, dict[str, float]] = {}
    for t in summary["tests"]:
        seed = int(t["params"].get("packing_seed", summary.get("seed")))
        p = out.setdefault(seed, {})
        s = t["summary"]
        if t["test"] == "ucs":
            p.update(ucs_mpa=s["ucs_mpa"], young_gpa=s["young_gpa"], poisson=s["poisson"])
        elif t["test"] == "brazilian":
            p["tensile_strength_mpa"] = s["tensile_strength_mpa"]
        elif t["test"] == "triaxial":
            p["_s3"] = list(t["params"]["confining_mpa"])
            p["_s1"] = [s[f"c{c:g}_sigma1_peak_mpa"] for c in p["_s3"]]
    for p in out.values():
        env = rock_envelope(p["ucs_mpa"], p.pop("_s3"), p.pop("_s1"), "with_ucs")
        p.update(friction_angle_deg=env["friction_angle_deg"], cohesion_mpa=env["cohesion_mpa"])
    return out


def verify(name: str, spec: Path, runs: list[Path]) -> None:
    """Keep a run of step ``name``'s material on other packing seeds: its spec (the step's own
    with ``run.packing_seeds``) as ``verify_<name>.yaml`` and the summaries of ``runs`` as
    ``verify_<name>_<k>.json``, in ``steps/``."""
    (STEPS / f"verify_{name}.yaml").write_text(_relative_dataset(spec))
    for k, run_dir in enumerate(runs):
        summary = json.loads((run_dir / "summary.json").read_text())
        if summary.get("status") != "complete":
            sys.exit(f"{run_dir}/summary.json: status {summary.get('status')!r}, not complete")
        (STEPS / f"verify_{name}_{k}.json").write_text((run_dir / "summary.json").read_text())


def verification_rows() -> dict[str, dict[int, dict[str, float]]]:
    """Per verified material: each seed's properties, from ``verify_<name>_*.json`` and the
    step's own seed-1 summary ``<name>_summary.json``."""
    out: dict[str, dict[int, dict[str, float]]] = {}
    for path in sorted(STEPS.glob("verify_*_*.json")):
        name = path.stem[len("verify_"):].rsplit("_", 1)[0]
        seeds = out.setdefault(name, {})
        seeds.update(seed_properties(json.loads(path.read_text())))
        own = STEPS / f"{name}_summary.json"
        if own.exists():
            seeds.update(seed_properties(json.loads(own.read_text())))
    return out


def verification_report() -> list[str]:
    import statistics

    L = []
    for name, seeds in verification_rows().items():
        ks = sorted(seeds)
        L += ["", f"## {name} on packing seeds {', '.join(map(str, ks))}", "",
              "Each seed is a fresh packing of both specimens (rectangle and disk) and a full "
              "programme; mean ± sample sd over the seeds, and the error of the mean against "
              "Table 1.", "",
              "| property | measured | " + " | ".join(f"seed {k}" for k in ks)
              + " | mean ± sd | error of the mean |", "|---" * (4 + len(ks)) + "|"]
        worst = 0.0
        for key, label in SHORT.items():
            vals = [seeds[k][key] for k in ks]
            mean = statistics.fmean(vals)
            sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
            err = 100.0 * (mean - MEASURED[key]) / MEASURED[key]
            worst = max(worst, abs(err))
            L.append(f"| {label} | {MEASURED[key]:.4g} | " + " | ".join(f"{v:.4g}" for v in vals)
                     + f" | {mean:.4g} ± {sd:.2g} | {err:+.1f} % |")
        L += ["", f"Worst error of the means: {worst:.1f} %."]
    return L


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("extract", help="keep a finished run's raw files as a step")
    e.add_argument("step")
    e.add_argument("run_dir", type=Path)
    e.add_argument("spec", type=Path)
    v = sub.add_parser("verify", help="keep runs of a step's material on other packing seeds")
    v.add_argument("step")
    v.add_argument("spec", type=Path)
    v.add_argument("run_dirs", type=Path, nargs="+")
    sub.add_parser("report", help="write steps.md from steps/")
    args = ap.parse_args()
    if args.cmd == "extract":
        extract(args.step, args.run_dir, args.spec)
    elif args.cmd == "verify":
        verify(args.step, args.spec, args.run_dirs)
    else:
        (HERE / "steps.md").write_text(report())
    return 0


if __name__ == "__main__":
    sys.exit(main())
