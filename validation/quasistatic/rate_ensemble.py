"""Rate effect of the platen velocity on an ensemble of packings (issue 16, item 3).

``adaptive_loading.md`` (finding 1) showed that one run of the paper specimen cannot resolve the
rate-halving rule: closing 1 % faster moves its UCS by 5-7 %, more than the rule's 2 %. So this
script runs the same test at each velocity on many packings (seeds 1..N of the paper's Table 3
geometry, the paper's Table 6 step-6 micro-parameters, damping 0.7) and compares the velocities
seed by seed: the mean of the paired differences and its 95 % confidence interval (Student t).

``triaxial_5``, ``triaxial_10``, ``triaxial_20`` are the paper's triaxial at one of its
confinements (MPa), whose output is the peak axial stress sigma_1 at that confinement.

Verdict per property and halving (rule: |dUCS| < 2 %, |dE| < 1 %, |dnu| < 2 %, |dTS| reported):

* ``holds``: the whole 95 % interval of the mean change lies inside the limit;
* ``fails``: the whole interval lies outside it (a rate effect larger than the rule);
* ``unresolved``: the interval straddles the limit (more seeds needed).

``--material`` chooses the material: ``step6`` (the default, the paper's parallel bond) or
``barun``, the main job's flat joint as ``specs/barun_dolomite.yaml`` defines it (its specimens,
material and run options; only the packing seed and the loading change), issue 32 item 1.

Raw rows go to ``rate_ensemble.jsonl`` (``rate_ensemble_barun.jsonl`` for ``barun``) as each
test ends; a re-run skips the rows already there (resumable). ``--render`` prints the tables of
``rate_ensemble.md`` (``rate_ensemble_barun.md``) from the rows, no simulation
(``validation/manifest.yaml``, mode ``embedded``: the prose around them is written by hand).

Usage: python -m validation.quasistatic.rate_ensemble [--seeds 1 12] [--velocities 0.1 0.05 0.025]
       [--loading constant] [--tests ucs brazilian triaxial_10] [--workers 2] [--material barun]
       python -m validation.quasistatic.rate_ensemble --render [--material barun]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
RAW = HERE / "rate_ensemble.jsonl"
# the main job's spec, whose flat-jointed material ``--material barun`` loads
MAIN_JOB_SPEC = HERE.parents[1] / "specs" / "barun_dolomite.yaml"
MATERIAL_LABELS = {
    "step6": "paper Table 6 step 6 (parallel bond), Table 3 geometry, damping 0.7",
    "barun": "the main job's flat joint (specs/barun_dolomite.yaml: its specimens, material and "
             "run options), Table 3 geometry"}


def raw_path(material: str) -> Path:
    """The raw rows of one material's ensemble."""
    return RAW if material == "step6" else HERE / f"rate_ensemble_{material}.jsonl"
# the rule's limits; the confined peak is held to the UCS's (the rule names no confined test)
LIMITS = {"ucs_mpa": 2.0, "young_gpa": 1.0, "poisson": 2.0, "sigma1_peak_mpa": 2.0}
DEFAULT_V = 0.05  # LabTestParams.platen_velocity_m_s's default [m/s]
# the paper's confinements (5, 10, 20 MPa), each as a one-stage triaxial "triaxial_<MPa>"
TRIAXIAL_CONFINING_MPA = (5.0, 10.0, 20.0)
TEST_OUTPUTS = {"ucs": ("ucs_mpa", "young_gpa", "poisson"),
                "brazilian": ("tensile_strength_mpa",),
                **{f"triaxial_{s3:g}": ("sigma1_peak_mpa",) for s3 in TRIAXIAL_CONFINING_MPA}}


# a test's steps relative to the UCS's at the same speed (the main job's flat joint, seed 1:
# Brazilian 0.4, triaxial 2.0, 2.5 and 3.5 at 5, 10 and 20 MPa), to start the longest first
RELATIVE_STEPS = {"brazilian": 0.4, "ucs": 1.0, "triaxial_5": 2.0, "triaxial_10": 2.5,
                  "triaxial_20": 3.5}


def unit_cost(u: dict) -> float:
    """The expected cost of a unit, for the schedule only: its test's relative steps over the
    platen speed (the steps to a given strain go as 1/v)."""
    return RELATIVE_STEPS[u["test"]] / float(u["platen_velocity_m_s"])


def unit_key(u: dict) -> tuple:
    return (u["test"], u["loading"], float(u["platen_velocity_m_s"]), int(u["seed"]))


def test_context(material: str, seed: int):
    """The TestContext of one packing seed: the paper's step-6 parallel bond on its Table 3
    specimens (``step6``), or the main job's spec with its packing seed replaced (``barun``)."""
    from rocklab.genesis.specimen import SpecimenSpec
    from rocklab.labtests.base import TestContext
    if material == "step6":
        from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
        from rocklab.engine.state import RunControl
        # the paper's step-6 micro-parameters and Table 3 specimens
        from validation.quasistatic.rate_halving import SPECIMENS, STEP6
        specimens = {name: SpecimenSpec(**dict(spec.model_dump(), seed=seed))
                     for name, spec in SPECIMENS.items()}
        return TestContext(specimens, MODEL.material(ParallelBondParams(**STEP6)),
                           RunControl(damping=0.7), seed=seed)
    from rocklab.runner import control_from_spec, material_from_spec
    from rocklab.spec.models import load_run_spec
    spec = load_run_spec(MAIN_JOB_SPEC)
    specimens = {name: s.model_copy(update={"seed": seed}) for name, s in spec.specimens.items()}
    return TestContext(specimens, material_from_spec(spec)[0], control_from_spec(spec), seed=seed)


def build_commit() -> str:
    """The commit of the checkout that computes a row (``+dirty`` when its tree has changes):
    a row is paired only with rows of the same build, since another loop build gives another
    sample of a packing's chaotic run."""
    import subprocess
    here = str(HERE)
    head = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=here,
                          capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                           capture_output=True, text=True).stdout.strip()
    return head + ("+dirty" if dirty else "")


def run_unit(unit: dict) -> dict:
    """One lab test on one packing (runs in a worker process, one numba thread)."""
    from rocklab.labtests.brazilian import BrazilianTest
    from rocklab.labtests.triaxial import TriaxialTest, stage_key
    from rocklab.labtests.ucs import UCSTest

    seed = int(unit["seed"])
    ctx = test_context(unit.get("material", "step6"), seed)
    name = unit["test"]
    common = dict(platen_velocity_m_s=unit["platen_velocity_m_s"], loading=unit["loading"],
                  frames=0)
    if name == "ucs":
        test, params = UCSTest(), UCSTest.Params(specimen="rect", **common)
    elif name == "brazilian":
        test, params = BrazilianTest(), BrazilianTest.Params(specimen="disk", **common)
    else:
        sigma3 = float(name.split("_", 1)[1])
        test = TriaxialTest()
        params = TriaxialTest.Params(specimen="rect", confining_mpa=[sigma3], **common)
    t0 = time.perf_counter()
    r = test.run(ctx, params)
    if name.startswith("triaxial_"):  # the one stage's entries, without its prefix ("c10_")
        prefix = stage_key(sigma3)
        summary = {k[len(prefix):]: v for k, v in r.summary.items() if k.startswith(prefix)}
    else:
        summary = r.summary
    bad = [k for k in TEST_OUTPUTS[name] if not math.isfinite(summary[k])]
    if bad:
        raise RuntimeError(f"{unit}: non-finite {bad}")
    return dict(unit, commit=unit.get("commit") or build_commit(),
                steps=int(r.steps), wall_s=time.perf_counter() - t0,
                peak_axial_strain=float(summary.get("peak_axial_strain", float("nan"))),
                **{k: float(summary[k]) for k in TEST_OUTPUTS[name]})


def rows_from_run(folder: Path, material: str) -> list[dict]:
    """The ensemble rows a ``rocklab run`` of the material's spec with ``run.packing_seeds``
    already computed (read from its ``folder/result.h5``): each seed's UCS
    and Brazilian, and each triaxial stage as the one-confinement test ``triaxial_<MPa>`` (a
    stage builds its model from the specimen afresh, as the one-stage test does, so the numbers
    are the same; ``python -m validation.quasistatic.rate_ensemble --check-run`` shows it on a
    seed both computed). A stage's steps are its curve's last step; its wall time is not
    recorded apart (``wall_s`` null). The run's tests may keep frames: a frame copies the state
    and changes no number."""
    import h5py

    from rocklab.labtests.triaxial import stage_key

    rows = []
    with h5py.File(folder / "result.h5", "r") as h5:
        prov = h5["provenance"].attrs
        commit = str(prov["rocklab_commit"])[:12] + ("+dirty" if prov["rocklab_dirty"] else "")
        for group in h5["tests"].values():
            params = json.loads(group["params"][()])
            summary = dict(group["summary"].attrs)
            test = str(group.attrs["test"])
            base = dict(loading=params["loading"],
                        platen_velocity_m_s=float(params["platen_velocity_m_s"]),
                        seed=int(params["packing_seed"]), material=material,
                        source=f"rocklab run, {folder.name}", commit=commit)
            if test == "triaxial":
                for sigma3 in params["confining_mpa"]:
                    prefix = stage_key(sigma3)
                    name = f"triaxial_{sigma3:g}"
                    if name not in TEST_OUTPUTS:
                        continue
                    rows.append(dict(base, test=name,
                                     steps=int(group["curves"][prefix + "step"][-1]),
                                     wall_s=None,
                                     peak_axial_strain=float(summary[prefix + "peak_axial_strain"]),
                                     sigma1_peak_mpa=float(summary[prefix + "sigma1_peak_mpa"])))
            elif test in TEST_OUTPUTS:
                rows.append(dict(base, test=test, steps=int(group.attrs["steps"]),
                                 wall_s=float(group.attrs["wall_s"]),
                                 peak_axial_strain=float(summary.get("peak_axial_strain",
                                                                     math.nan)),
                                 **{k: float(summary[k]) for k in TEST_OUTPUTS[test]}))
    return rows


def _compared(row: dict) -> dict:
    """What a run's row and the ensemble's own must share: the test's outputs and its steps."""
    return {k: row[k] for k in TEST_OUTPUTS[row["test"]] + ("steps",)}


def check_run(folder: Path, material: str, raw: Path) -> int:
    """Print the rows of the run in ``folder`` beside this script's own rows of the same unit;
    the exit code: 0 when every such pair agrees to the last digit and step, else 1 (also when
    no unit is in both)."""
    have = {unit_key(r): r for r in read_rows(raw) if "source" not in r}
    pairs = [(r, have[unit_key(r)]) for r in rows_from_run(folder, material)
             if unit_key(r) in have]
    for run_row, own in pairs:
        print(unit_key(run_row), "run:", _compared(run_row), "ensemble:", _compared(own))
    differ = sum(_compared(a) != _compared(b) for a, b in pairs)
    print(f"{len(pairs)} rows in both, {differ} differ")
    return 1 if differ or not pairs else 0


def take_run(folder: Path, material: str, raw: Path) -> None:
    """Append to ``raw`` the rows of the run in ``folder`` whose unit it does not hold yet."""
    have = {unit_key(r) for r in read_rows(raw)}
    taken = rows_from_run(folder, material)
    new = [r for r in taken if unit_key(r) not in have]
    with raw.open("a") as fh:
        for r in new:
            fh.write(json.dumps(r) + "\n")
    print(f"{len(new)} rows taken from {folder} ({len(taken) - len(new)} already there)")


def read_rows(path: Path = RAW) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def change_label(test: str, key: str) -> str:
    """How a property is named among the changes: the triaxials' peaks by their confinement
    (three tests share the key ``sigma1_peak_mpa``)."""
    if test.startswith("triaxial_"):
        return f"{key} at {test.split('_', 1)[1]} MPa"
    return key


def paired_changes(rows: list[dict], loading: str, fast: float, slow: float,
                   slow_loading: str | None = None) -> dict:
    """Per property: the seed-paired change (slow - fast) / fast in %, its mean, sd, 95 % CI.

    ``fast`` is the velocity under ``loading``; ``slow`` the velocity under ``slow_loading``
    (default: the same loading). Only seeds run in both conditions are paired."""
    slow_loading = loading if slow_loading is None else slow_loading
    by = {(r["test"], r["loading"], r["platen_velocity_m_s"], r["seed"]): r for r in rows}
    out = {}
    for test, keys in TEST_OUTPUTS.items():
        seeds = sorted({s for (t, lo, v, s) in by if t == test and lo == loading and v == fast}
                       & {s for (t, lo, v, s) in by
                          if t == test and lo == slow_loading and v == slow})
        for k in keys:
            d = np.array([100 * (by[(test, slow_loading, slow, s)][k]
                                 - by[(test, loading, fast, s)][k])
                          / by[(test, loading, fast, s)][k] for s in seeds])
            if len(d) < 2:
                continue
            mean, sd = float(d.mean()), float(d.std(ddof=1))
            half = float(stats.t.ppf(0.975, len(d) - 1) * sd / math.sqrt(len(d)))
            lo_, hi_ = mean - half, mean + half
            lim = LIMITS.get(k)
            if lim is None:
                verdict = "reported"
            elif -lim < lo_ and hi_ < lim:
                verdict = "holds"
            elif lo_ >= lim or hi_ <= -lim:
                verdict = "fails"
            else:
                verdict = "unresolved"
            out[change_label(test, k)] = dict(n_seeds=len(d), mean_percent=mean, sd_percent=sd,
                          ci95_low_percent=lo_, ci95_high_percent=hi_, limit_percent=lim,
                          verdict=verdict)
    return out


def summarize(rows: list[dict], material: str = "step6") -> dict:
    conds = sorted({(r["test"], r["loading"], r["platen_velocity_m_s"]) for r in rows},
                   key=lambda c: (c[0], c[1], -c[2]))
    conditions = []
    for test, loading, v in conds:
        sel = [r for r in rows if (r["test"], r["loading"], r["platen_velocity_m_s"]) ==
               (test, loading, v)]
        c = dict(test=test, loading=loading, platen_velocity_m_s=v, n_seeds=len(sel),
                 steps_mean=float(np.mean([r["steps"] for r in sel])),
                 # a row taken from a lab-programme run has no wall time of its own
                 wall_s_median=float(np.median([r["wall_s"] for r in sel
                                                if r["wall_s"] is not None] or [math.nan])))
        for k in TEST_OUTPUTS[test]:
            vals = np.array([r[k] for r in sel])
            c[f"{k}_mean"] = float(vals.mean())
            c[f"{k}_sd"] = float(vals.std(ddof=1)) if len(vals) > 1 else float("nan")
        conditions.append(c)
    halvings = []
    for loading in sorted({r["loading"] for r in rows}):
        vs = sorted({r["platen_velocity_m_s"] for r in rows if r["loading"] == loading},
                    reverse=True)
        for fast in vs:
            slow = fast / 2
            if any(math.isclose(slow, v) for v in vs):
                slow = next(v for v in vs if math.isclose(slow, v))
                halvings.append(dict(loading=loading, from_m_s=fast, to_m_s=slow,
                                     changes=paired_changes(rows, loading, fast, slow)))
    # every other condition against the default (constant loading at the default velocity),
    # as (condition - default) / default: what a faster schedule changes (the constant ones at
    # twice and half the default are already the halvings above)
    halved = {("constant", 2 * DEFAULT_V), ("constant", DEFAULT_V), ("constant", DEFAULT_V / 2)}
    schedules = sorted({(lo, v) for _, lo, v in conds}, key=lambda s: (s[0], -s[1]))
    against = []
    if ("constant", DEFAULT_V) in schedules:
        against = [dict(loading=lo, platen_velocity_m_s=v,
                        changes=paired_changes(rows, "constant", DEFAULT_V, v, slow_loading=lo))
                   for lo, v in schedules
                   if not any(lo == h_lo and math.isclose(v, h_v) for h_lo, h_v in halved)]
    return dict(material=MATERIAL_LABELS[material], raw=raw_path(material).name,
                rule="|dUCS| < 2 %, |dE| < 1 %, |dnu| < 2 % when the velocity is halved; "
                     "verdict on the 95 % CI of the seed-paired mean change",
                conditions=conditions, halvings=halvings, against_default=against)


def _change_cells(c: dict) -> str:
    """The table cells of one paired change: seeds, mean, sd, 95 % CI, limit, verdict."""
    lim = "—" if c["limit_percent"] is None else f"{c['limit_percent']:g}"
    return (f"{c['n_seeds']} | {c['mean_percent']:+.2f} | {c['sd_percent']:.2f} | "
            f"[{c['ci95_low_percent']:+.2f}, {c['ci95_high_percent']:+.2f}] | {lim} | "
            f"{c['verdict']} |")


def _change_table(title: str, lead_header: str, groups: list[tuple[str, dict]]) -> list[str]:
    """A section of paired changes: one row per (group, property); ``lead_header`` and each
    group's lead cells name what was compared."""
    ncols = lead_header.count("|") + 7
    lines = ["", f"## {title}", "",
             lead_header + "| property | seeds | mean % | sd % | 95 % CI % | limit % | verdict |",
             "|" + "---|" * ncols]
    for lead, changes in groups:
        lines += [f"{lead}| {k} | " + _change_cells(c) for k, c in changes.items()]
    return lines


def markdown(doc: dict) -> str:
    lines = ["# Rate effect of the platen velocity, on an ensemble of packings",
             "",
             f"Written by `rate_ensemble.py` from `{doc['raw']}` (one row per test). "
             f"Material: {doc['material']}. Packings: seeds of the paper's specimens. "
             f"Rule: {doc['rule']}.",
             "",
             "## Per velocity (mean ± sd over seeds)",
             "",
             "| test | loading | v (m/s) | seeds | steps (mean) | wall s (median) | outputs |",
             "|---|---|---|---|---|---|---|"]
    for c in doc["conditions"]:
        outs = ", ".join(f"{k} {c[f'{k}_mean']:.4g} ± {c[f'{k}_sd']:.2g}"
                         for k in TEST_OUTPUTS[c["test"]])
        lines.append(f"| {c['test']} | {c['loading']} | {c['platen_velocity_m_s']:g} | "
                     f"{c['n_seeds']} | {c['steps_mean']:,.0f} | {c['wall_s_median']:.1f} | "
                     f"{outs} |")
    lines += _change_table(
        "Halving the velocity: seed-paired change (slow − fast)/fast",
        "| loading | from → to (m/s) ",
        [(f"| {h['loading']} | {h['from_m_s']:g} → {h['to_m_s']:g} ", h["changes"])
         for h in doc["halvings"]])
    if doc.get("against_default"):
        lines += _change_table(
            f"Against the default (constant, {DEFAULT_V:g} m/s): seed-paired change "
            "(schedule − default)/default",
            "| loading | v (m/s) ",
            [(f"| {a['loading']} | {a['platen_velocity_m_s']:g} ", a["changes"])
             for a in doc["against_default"]])
    return "\n".join(lines) + "\n"


def render(material: str = "step6") -> None:
    """Print the tables (blank-line separated blocks) that ``rate_ensemble.md`` (or the
    material's own report) embeds."""
    print(markdown(summarize(read_rows(raw_path(material)), material)), end="")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs=2, default=[1, 12], metavar=("FIRST", "LAST"))
    ap.add_argument("--velocities", type=float, nargs="+", default=[0.1, 0.05, 0.025])
    ap.add_argument("--loading", nargs="+", default=["constant"],
                    choices=["constant", "adaptive"])
    ap.add_argument("--tests", nargs="+", default=["ucs", "brazilian"],
                    choices=sorted(TEST_OUTPUTS))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--material", default="step6", choices=sorted(MATERIAL_LABELS))
    ap.add_argument("--render", action="store_true", help="only print the tables")
    ap.add_argument("--from-run", type=Path, metavar="DIR",
                    help="append the rows a `rocklab run` of the material's spec with "
                         "run.packing_seeds computed (DIR/result.h5), except "
                         "those already there; no simulation")
    ap.add_argument("--check-run", type=Path, metavar="DIR",
                    help="compare the rows of that run with the rows this script computed for "
                         "the same test, schedule and seed (equal to the last digit, or exit 1)")
    args = ap.parse_args()
    if args.render:
        render(args.material)
        return
    raw = raw_path(args.material)
    if args.check_run:
        raise SystemExit(check_run(args.check_run, args.material, raw))
    if args.from_run:
        take_run(args.from_run, args.material, raw)
        return
    done = {unit_key(r) for r in read_rows(raw)}
    units = [dict(test=t, loading=lo, platen_velocity_m_s=v, seed=s, material=args.material)
             for s in range(args.seeds[0], args.seeds[1] + 1)
             for t in args.tests for lo in args.loading for v in args.velocities]
    units = [u for u in units if unit_key(u) not in done]
    commit = build_commit()  # once, in the parent: the workers compute on this checkout
    for u in units:
        u["commit"] = commit
    # seed order first (a cut-off run leaves whole seeds), the slowest test of a seed first
    units.sort(key=lambda u: (u["seed"], -unit_cost(u)))
    os.environ["NUMBA_NUM_THREADS"] = "1"
    with ProcessPoolExecutor(args.workers) as pool, raw.open("a") as fh:
        futs = {pool.submit(run_unit, u): u for u in units}
        for f in as_completed(futs):
            row = f.result()
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            print(json.dumps(row), flush=True)
    render(args.material)


if __name__ == "__main__":
    main()
