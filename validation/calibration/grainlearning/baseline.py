"""GrainLearning's iterative Bayesian filter against `rocklab calibrate`, on one simulator and one
budget (issue 28 item 1): the lab tests each needs until its best point is within the tolerance.

The comparison (the report says why it is fair):

* **target, a tiny twin**: the lab-programme means (UCS, Brazilian, triaxial at 5, 10 and
  20 MPa) of the hidden parallel-bond material ``pb_gap03`` of
  :mod:`validation.calibration.twins.twins`, measured at the *tiny* fidelity on packing seeds
  201-203, which neither calibrator uses; so a point within 5 % on every property exists at the
  search fidelity;
* **both search** the parallel-bond family at tiny fidelity, each evaluation one packing seed
  (seed 1), the same lab programme (5 lab tests per evaluation, rocklab's
  ``n_simulated_tests`` count), the same parameters and bounds (rocklab's searched shape and
  genesis parameters, their ranges and log/linear mapping; friction, lambda and E_bar/E_c fixed at
  rocklab's start), the same tolerance (5 % on each of the six properties);
* **reached**: the first *simulated* evaluation whose worst error over the six properties is
  within the tolerance, counted in lab tests in the order they were run; a method's own stop
  rule is reported beside it.

GrainLearning gets, in variant ``raw``, every parameter rocklab searches *and* the two scales
rocklab sets by its exact scalings (E_c with E_bar = 0.6 E_c, and the bond tensile strength,
over the plugin's physical bounds, log-mapped); in variant ``scaled``, only rocklab's four
shape/genesis parameters, with rocklab's exact scalings as a wrapper (each sample's properties
as the scaled point would give them; a sample predicted within the tolerance is simulated at its
scaled point, and that simulation decides).

    python -m validation.calibration.grainlearning.baseline twin        # the target (15 tests)
    python -m validation.calibration.grainlearning.baseline truth       # the twin on seeds 1-8
    python -m validation.calibration.grainlearning.baseline rocklab     # rocklab's calibrator
    python -m validation.calibration.grainlearning.baseline gl raw      # GrainLearning (venv)
    python -m validation.calibration.grainlearning.baseline gl scaled
    python -m validation.calibration.grainlearning.baseline verify raw  # best point, seeds 2-8
    python -m validation.calibration.grainlearning.baseline report      # baseline.md from raw

Raw files (JSON, written as the runs go): ``twin.json``, ``rocklab.json``, ``gl_raw.json``,
``gl_scaled.json``, ``verify_raw.json``, ``verify_scaled.json``, ``truth.json``; lab tests are
kept in ``labtests/`` (pickles, not committed), so a killed run resumes without losing a finished
test. GrainLearning runs in its own virtual environment (``$ROCKLAB_GL_PYTHON``, default
``.venv-gl/bin/python`` at the repository root; made with ``python -m venv .venv-gl &&
.venv-gl/bin/pip install -r validation/calibration/grainlearning/requirements-gl.txt``) and
calls back into this module's ``serve`` command, which runs the lab tests in rocklab's
interpreter.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
STORE = HERE / "labtests"
TWIN = "pb_gap03"
TWIN_SEEDS = (201, 202, 203)
SEARCH_SEEDS = (1,)
FIDELITY = "tiny"
MODEL = "parallel_bond"
TOLERANCE = 5.0
PROPS = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson", "friction_angle_deg",
         "cohesion_mpa")
LABELS = {"ucs_mpa": "UCS", "tensile_strength_mpa": "TS", "young_gpa": "E", "poisson": "ν",
          "friction_angle_deg": "θ", "cohesion_mpa": "C"}
#: the properties but TS (whose seed scatter at tiny fidelity exceeds the tolerance)
FIVE = tuple(k for k in PROPS if k != "tensile_strength_mpa")
#: the two scales rocklab sets by its exact scalings (GrainLearning's variant ``raw`` searches
#: them over the plugin's physical bounds, log-mapped; E_bar follows E_c at the start's ratio)
SCALES = ("emod_gpa", "pb_tensile_mpa")
#: GrainLearning's settings: ~100 samples per iteration, 4 iterations (issue 28), the filter and
#: the Gaussian-mixture resampling of GrainLearning's DEM triaxial tutorial
GL_SETTINGS = {"num_samples": 100, "num_iter": 4,
               "Bayes_filter": {"ess_target": 0.3, "scale_cov_with_max": True},
               "sampling": {"max_num_components": 5, "covariance_type": "tied",
                            "slice_sampling": True, "random_state": 0}}


# ---------------------------------------------------------------------------------------------
# the shared pieces: targets, searched space, one evaluation
# ---------------------------------------------------------------------------------------------
def _load(name: str) -> dict | None:
    try:
        return json.loads((HERE / name).read_text())
    except (OSError, ValueError):
        return None


def _dump(name: str, data: dict) -> None:
    tmp = HERE / (name + ".part")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=True) + "\n")
    tmp.replace(HERE / name)


def targets() -> dict[str, float]:
    twin = _load("twin.json")
    if twin is None:
        raise SystemExit("no twin.json: run `... baseline twin` first")
    return dict(twin["means"])


def worst_error(props: dict, tgt: dict, keys=PROPS) -> float:
    """Worst |simulated/target - 1| [%] over ``keys`` (the six properties; inf if one is
    missing or not finite)."""
    w = 0.0
    for k in keys:
        v = props.get(k)
        if v is None or not math.isfinite(v):
            return math.inf
        w = max(w, 100.0 * abs(v / tgt[k] - 1.0))
    return w


def _calibrator(tgt: dict, verify: str | None = FIDELITY, log=print, cls=None):
    from rocklab.analysis.calibration import CalibrationOptions, Calibrator

    opts = CalibrationOptions(model=MODEL, seeds=SEARCH_SEEDS, fidelity=FIDELITY,
                              verify_fidelity=verify, store=str(STORE))
    return (cls or Calibrator)(tgt, opts, log=log, workers=1)


def setup(tgt: dict) -> dict:
    """What both methods search: rocklab's space (name, kind, lo, hi, log), its start (the
    parameters not searched), and the scales' physical bounds."""
    from rocklab.analysis.calibration import parameter_bounds
    from rocklab import plugins

    cal = _calibrator(tgt)
    space = [list(s) for s in cal._space()]
    base = cal._clip(dict(cal.family.start(tgt)))
    bounds = parameter_bounds(plugins.contact_models.get(MODEL).Params)
    scales = [[k, "scale", float(bounds[k][0]), float(bounds[k][1]), True] for k in SCALES]
    return {"space": space, "scales": scales, "base": base, "targets": tgt,
            "tolerance_percent": TOLERANCE, "model": MODEL, "fidelity": FIDELITY,
            "seeds": list(SEARCH_SEEDS), "moduli": list(cal.family.moduli),
            "strengths": list(cal.family.strengths), "ties": dict(cal.family.ties)}


def point(x, variables, st: dict) -> tuple[dict, dict]:
    """(params, genesis) of GrainLearning's coordinates ``x`` (the log of a log variable)."""
    cal = _calibrator(st["targets"])
    base = st["base"]
    params, genesis = dict(base), {}
    for v, (name, kind, lo, hi, log) in zip(x, variables):
        val = float(math.exp(v) if log else v)
        if kind == "genesis":
            genesis[name] = val
        elif name == "emod_gpa":  # the moduli move together (E_bar / E_c as at the start)
            for m in st["moduli"]:
                params[m] = val * base[m] / base["emod_gpa"]
        else:
            params[name] = val
    for tied, source in st["ties"].items():
        params[tied] = params[source]
    return cal._clip(params), genesis


def simulate(params: dict, genesis: dict, seeds=SEARCH_SEEDS) -> dict:
    """The programme's mean properties over ``seeds`` at the search fidelity, its lab tests kept
    in :data:`STORE`; the lab tests it counts, its wall and CPU seconds."""
    import numpy as np

    from rocklab.programme import Programme, run_programme

    prog = Programme()
    t0, c0 = time.perf_counter(), time.process_time()
    runs = [run_programme(prog.spec_data(MODEL, params, s, FIDELITY, genesis or None),
                          store=str(STORE))["properties"] for s in seeds]
    mean = {k: float(np.mean([r.get(k, math.nan) for r in runs])) for k in PROPS}
    return {"properties": mean, "n_tests": len(seeds) * prog.n_tests,
            "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


# ---------------------------------------------------------------------------------------------
# the twin
# ---------------------------------------------------------------------------------------------
def twin() -> None:
    import numpy as np

    from rocklab.programme import Programme, run_programme
    from validation.calibration.twins.twins import TWINS

    tw = TWINS[TWIN]
    runs = []
    for seed in TWIN_SEEDS:
        t0 = time.perf_counter()
        out = run_programme(Programme().spec_data(tw["model"], tw["params"], seed, FIDELITY,
                                                  tw["genesis"]), store=str(STORE))
        runs.append({"seed": seed, "properties": {k: out["properties"][k] for k in PROPS},
                     "wall_s": time.perf_counter() - t0})
        print(json.dumps(runs[-1]), flush=True)
    means = {k: float(np.mean([r["properties"][k] for r in runs])) for k in PROPS}
    sds = {k: float(np.std([r["properties"][k] for r in runs], ddof=1)) for k in PROPS}
    _dump("twin.json", {"twin": TWIN, "material": tw, "fidelity": FIDELITY,
                        "seeds": list(TWIN_SEEDS), "runs": runs, "means": means, "sd": sds,
                        "host": platform.node()})


def truth(seeds=tuple(range(1, 9))) -> None:
    """The twin's own material on the calibrators' packing seeds (1-8), written as each seed
    finishes: how close the answer itself comes on one seed, and on a mean."""
    from validation.calibration.twins.twins import TWINS

    tw = TWINS[TWIN]
    tgt = targets()
    runs = []
    for s in seeds:
        r = simulate(dict(tw["params"]), dict(tw["genesis"]), seeds=(s,))
        runs.append({"seed": s, "properties": r["properties"], "cpu_s": r["cpu_s"],
                     "worst_error_percent": worst_error(r["properties"], tgt),
                     "worst5_error_percent": worst_error(r["properties"], tgt, FIVE)})
        _dump("truth.json", {"twin": TWIN, "runs": runs})
        print(json.dumps(runs[-1]), flush=True)


# ---------------------------------------------------------------------------------------------
# rocklab's calibrator, every evaluation logged as it finishes
# ---------------------------------------------------------------------------------------------
def run_rocklab() -> None:
    from rocklab.analysis.calibration import Calibrator, verification_record
    from rocklab.programme import Programme

    tgt = targets()
    record = {"method": "rocklab", "targets": tgt, "setup": setup(tgt), "evaluations": [],
              "options": _calibrator(tgt).options.model_dump(mode="json"),
              "host": platform.node(), "cpus": os.cpu_count(), "log": []}
    t_start, c_start = time.perf_counter(), time.process_time()

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)
        record["log"].append(msg)

    class Logged(Calibrator):
        def evaluate_many(self, points, fidelity=None, stage="search", seeds=None, before=None):
            t0, c0 = time.perf_counter(), time.process_time()
            evs = super().evaluate_many(points, fidelity, stage, seeds, before)
            per_seed = Programme(self._tests(), self.confining_mpa, self.velocity).n_tests
            n_new = len(points) * len(self.seeds if seeds is None else seeds) * per_seed
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            done = sum(e["n_tests"] for e in record["evaluations"])
            for k, ev in enumerate(evs):
                record["evaluations"].append({
                    "stage": stage, "params": ev.params, "genesis": ev.genesis,
                    "seeds": list(ev.seeds), "properties": {p: ev.mean.get(p) for p in PROPS},
                    "worst_error_percent": worst_error(ev.mean, tgt),
                    "n_tests": n_new // len(points),
                    "tests_so_far": done + (k + 1) * (n_new // len(points)),
                    "wall_s": wall / len(points), "cpu_s": cpu / len(points)})
            _dump("rocklab.json", record)
            return evs

    cal = _calibrator(tgt, FIDELITY, log, Logged)
    result = cal.run()
    ver = verification_record(result)
    record["result"] = {"converged": bool(result.converged),
                        "n_simulated_tests": int(result.n_simulated_tests),
                        "final_params": result.final.params, "genesis": result.genesis,
                        "verification": ver,
                        "wall_s": time.perf_counter() - t_start,
                        "cpu_s": time.process_time() - c_start}
    _dump("rocklab.json", record)
    log(f"rocklab: converged {result.converged}, {result.n_simulated_tests} lab tests")


# ---------------------------------------------------------------------------------------------
# the evaluation server GrainLearning's driver (another interpreter) talks to
# ---------------------------------------------------------------------------------------------
def _scaled(params: dict, genesis: dict, props: dict, st: dict) -> tuple[dict, dict]:
    """rocklab's exact scalings as a wrapper: the params that put E on its target and balance
    the strengths, and the properties they give by the scalings (E and the strengths scale
    with the moduli and bond strengths; nu and theta do not move)."""
    from rocklab.analysis.surrogate import responses_of, scaled_params

    tgt = st["targets"]
    cal = _calibrator(tgt)
    r = responses_of(props, params, st["moduli"][0], st["strengths"][0])
    sp = scaled_params(params, r, tgt, list(tgt), st["moduli"], st["strengths"])
    for tied, source in st["ties"].items():
        sp[tied] = sp[source]
    sp = cal._clip(sp)
    fe = sp[st["moduli"][0]] / params[st["moduli"][0]]
    fs = sp[st["strengths"][0]] / params[st["strengths"][0]]
    out = dict(props)
    out["young_gpa"] = props["young_gpa"] * fe
    for k in ("ucs_mpa", "tensile_strength_mpa", "cohesion_mpa"):
        out[k] = props[k] * fs
    return sp, out


def serve() -> None:
    """JSON lines on stdin -> JSON lines on stdout (rocklab's own prints go to stderr):
    ``{"op": "eval", "variant": "raw"|"scaled", "x": [...]}``, ``{"op": "sim", "params",
    "genesis"}``, ``{"op": "setup"}``."""
    out = os.fdopen(os.dup(sys.stdout.fileno()), "w")
    sys.stdout = sys.stderr
    st = setup(targets())
    for line in sys.stdin:
        req = json.loads(line)
        if req["op"] == "setup":
            resp = st
        elif req["op"] == "eval":
            variables = st["space"] + (st["scales"] if req["variant"] == "raw" else [])
            params, genesis = point(req["x"], variables, st)
            resp = {"params": params, "genesis": genesis, **simulate(params, genesis)}
            resp["worst_error_percent"] = worst_error(resp["properties"], st["targets"])
            if req["variant"] == "scaled":
                try:
                    sp, sprops = _scaled(params, genesis, resp["properties"], st)
                    resp.update(scaled_params=sp, scaled_properties=sprops,
                                scaled_worst_error_percent=worst_error(sprops, st["targets"]))
                except (KeyError, ValueError, ZeroDivisionError) as exc:
                    resp.update(scaled_params=None, scaled_properties=None,
                                scaled_worst_error_percent=math.inf, scaled_error=str(exc))
        elif req["op"] == "sim":
            resp = {"params": req["params"], "genesis": req["genesis"],
                    **simulate(req["params"], req["genesis"])}
            resp["worst_error_percent"] = worst_error(resp["properties"], st["targets"])
        else:
            break
        out.write(json.dumps(resp) + "\n")
        out.flush()


def run_gl(variant: str, budget_samples: int | None = None) -> int:
    python = os.environ.get("ROCKLAB_GL_PYTHON", str(ROOT / ".venv-gl" / "bin" / "python"))
    cmd = [python, str(HERE / "gl_driver.py"), variant, "--out", str(HERE / f"gl_{variant}.json"),
           "--server", f"{sys.executable} -m validation.calibration.grainlearning.baseline serve",
           "--settings", json.dumps(GL_SETTINGS)]
    return subprocess.run(cmd, cwd=ROOT).returncode


def _gl_best(g: dict) -> dict | None:
    """A GrainLearning run's best simulated evaluation (worst error over the six), a scaled
    sample's confirmation run included."""
    cands = []
    for e in g.get("evaluations", []):
        cands.append(e)
        if e.get("confirm"):
            cands.append(e["confirm"])
    cands = [c for c in cands if c.get("worst_error_percent") is not None]
    return min(cands, key=lambda c: c["worst_error_percent"]) if cands else None


def verify(variant: str, seeds=tuple(range(2, 9))) -> None:
    """A GrainLearning run's best point re-run on packing seeds 2-8, so that its mean over
    seeds 1-8 compares with rocklab's verification (which ran on the same seeds); these lab
    tests are reported apart, not in the search budgets. Writes ``verify_<variant>.json``."""
    import numpy as np

    tgt = targets()
    g = _load(f"gl_{variant}.json")
    best = _gl_best(g) if g else None
    if best is None:
        raise SystemExit(f"no evaluation in gl_{variant}.json")
    runs = [best["properties"]]
    if variant == "scaled":
        # the wrapper's answer is a sample's scaled point: the one the scalings predict best,
        # never simulated unless predicted within the tolerance, so seed 1 runs too
        cands = [e for e in g["evaluations"] if e.get("scaled_params")]
        e = min(cands, key=lambda c: c["scaled_worst_error_percent"])
        best = {"params": e["scaled_params"], "genesis": e["genesis"],
                "worst_error_percent": e["scaled_worst_error_percent"]}
        runs, seeds = [], (1, *seeds)
    sim = []
    for s in seeds:
        sim.append(simulate(best["params"], best["genesis"], seeds=(s,)))
        print(f"seed {s}: {json.dumps(sim[-1]['properties'])}", flush=True)
    runs += [r["properties"] for r in sim]
    mean = {k: float(np.mean([r[k] for r in runs])) for k in PROPS}
    sd = {k: float(np.std([r[k] for r in runs], ddof=1)) for k in PROPS}
    _dump(f"verify_{variant}.json", {
        "variant": variant, "params": best["params"], "genesis": best["genesis"],
        "seed1_worst_error_percent": best["worst_error_percent"],
        "seeds": sorted({1, *seeds}),
        "mean": mean, "sd": sd, "worst_error_percent": worst_error(mean, tgt),
        "worst5_error_percent": worst_error(mean, tgt, FIVE),
        "n_tests": sum(r["n_tests"] for r in sim), "cpu_s": sum(r["cpu_s"] for r in sim)})


# ---------------------------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------------------------
def _best(evals: list[dict], key: str) -> tuple[float, int | None]:
    """The lowest ``key`` of ``evals`` and the lab tests run when it came."""
    best = (math.inf, None)
    for e in evals:
        w = e.get(key)
        if w is not None and w < best[0]:
            best = (w, e["tests_so_far"])
    return best


def _reach(evals: list[dict], key: str = "worst_error_percent") -> dict:
    """The first evaluation within the tolerance (lab tests up to it), or the best one."""
    done, best = 0, None
    for i, e in enumerate(evals):
        done += e["n_tests"]
        w = e.get(key)
        w = math.inf if w is None else w
        if best is None or w < best[0]:
            best = (w, done, i)
        if w <= TOLERANCE:
            return {"reached": True, "tests": done, "index": i, "worst": w, "total": None}
    return {"reached": False, "tests": None, "index": None,
            "worst": best[0] if best else math.inf, "best_at": best[1] if best else 0,
            "total": done}


def _fmt_pct(v) -> str:
    from validation.report import MINUS

    if v is None or not math.isfinite(v):
        return "–"
    return f"{v:+.1f} %".replace("-", MINUS)


def _design(roc: dict | None, gls: dict) -> list[str]:
    """The comparison's design, from what the raw files say was run."""
    st = (roc or {}).get("setup") or next((g for g in gls.values() if g), {}) or {}
    space = st.get("space") or st.get("variables", [])[:4]
    scales = st.get("scales") or st.get("variables", [])[4:]

    def var(v):
        name, kind, lo, hi, log = v
        return f"{name} {lo:g}-{hi:g}{' (log)' if log else ''}"

    g = next((g for g in gls.values() if g), None)
    s = (g or {}).get("settings", GL_SETTINGS)
    opts = (roc or {}).get("options", {})
    return [
        "## Design, and why it is fair", "",
        "- **Same simulator, fidelity, programme and seeds.** Both call rocklab's lab programme "
        "(UCS, Brazilian, triaxial at 5, 10 and 20 MPa) through the same function and lab-test "
        f"store, at the {FIDELITY} fidelity, each evaluation on packing seed "
        f"{', '.join(map(str, SEARCH_SEEDS))} (one seed each: GrainLearning's filter runs one "
        "simulation per sample, and rocklab is given the same). A lab test is what rocklab's "
        "`n_simulated_tests` counts: 5 per seed's programme.",
        "- **Same targets and tolerance.** The twin's means above (a point within 5 % exists at "
        "this fidelity: the twin itself, up to the seed scatter); reached = the first simulated "
        "evaluation within 5 % on all six properties, the same oracle for both, applied in the "
        "order the lab tests ran (so GrainLearning is credited at the sample, not at the end of "
        "its iteration).",
        "- **Same parameters and bounds.** rocklab's searched variables: "
        + ", ".join(var(v) for v in space)
        + "; friction, lambda, E_bar/E_c and the tie k_bar = k at rocklab's start (the regression "
        "start of the parallel-bond family). rocklab sets the two scales by its exact scalings; "
        "GrainLearning (raw) searches them too: " + ", ".join(var(v) for v in scales)
        + " (the plugin's physical bounds, log-mapped so that the prior is not wasted on the "
        "upper decade). Variant scaled gives GrainLearning rocklab's scalings as a wrapper "
        "instead (each sample's properties as its scaled point gives them; a sample predicted "
        "within 5 % is simulated at that point, and the simulation decides; its lab tests "
        "count).",
        f"- **GrainLearning's standard settings**: `BayesianCalibration` with the "
        f"`IterativeBayesianFilter`, {s['num_samples']} samples per iteration up to "
        f"{s['num_iter']} iterations (issue 28's figures), unscrambled Halton start, SMC with "
        f"ess_target {s['Bayes_filter']['ess_target']} and scale_cov_with_max "
        f"(likelihood relative to each target), Gaussian-mixture resampling with the DEM "
        f"triaxial tutorial's settings (max_num_components "
        f"{s['sampling']['max_num_components']}, covariance {s['sampling']['covariance_type']}, "
        f"slice sampling, random_state {s['sampling']['random_state']}); observations: the six "
        "properties. GrainLearning 2.0.5 in its own environment (numpy 1.26.4; "
        "`requirements-gl.txt`), its lab tests run by rocklab's interpreter.",
        "- **rocklab**: `Calibrator` with its defaults (surrogate search: Sobol' design of "
        f"{opts.get('design_points') or 4 * len(space)} points, batches of "
        f"{opts.get('batch_size', 4)}, exact scalings, then its verification at the search "
        f"fidelity with packing seeds added while a standard error exceeds half the tolerance, "
        f"up to {opts.get('max_seeds', 8)} seeds: its own stop rule, which also counts).",
        "- **Not equal**: rocklab knows the exact scalings and the dimensionless responses; that "
        "knowledge is what is being compared. The twin's ratio E_bar/E_c (0.583) differs "
        "slightly from the start's (0.6), the same for both.", ""]


def report() -> str:
    from validation.report import fmt, publish

    twin_rec = _load("twin.json")
    roc = _load("rocklab.json")
    gls = {v: _load(f"gl_{v}.json") for v in ("raw", "scaled")}
    L = ["# GrainLearning's iterative Bayesian filter against `rocklab calibrate` (issue 28)", "",
         "Rendered by `python -m validation.calibration.grainlearning.baseline report` from the "
         "raw files beside it (`twin.json`, `rocklab.json`, `gl_raw.json`, `gl_scaled.json`, "
         "`verify_raw.json`, `verify_scaled.json`, `truth.json`, each written as its run "
         "went); the runs: "
         "the module docstring of `baseline.py`.", ""]
    if twin_rec is None:
        L.append("No twin measured yet.")
        return publish(HERE / "baseline.md", "\n".join(L) + "\n")
    tgt = twin_rec["means"]
    L += ["## The target: a tiny twin", "",
          f"`{twin_rec['twin']}` (a hidden {twin_rec['material']['model']} material, "
          f"installation gap {twin_rec['material']['genesis']['installation_gap_ratio']}) at "
          f"{twin_rec['fidelity']} fidelity on packing seeds "
          f"{', '.join(map(str, twin_rec['seeds']))}; both methods evaluate on seed "
          f"{', '.join(map(str, SEARCH_SEEDS))} at the same fidelity.", "",
          "| | " + " | ".join(LABELS[k] for k in PROPS) + " |",
          "|---|" + "---|" * len(PROPS),
          "| mean | " + " | ".join(fmt(tgt[k], ".4g") for k in PROPS) + " |",
          "| seed sd | " + " | ".join(fmt(twin_rec["sd"][k], ".3g") for k in PROPS) + " |",
          "| sd / mean | " + " | ".join(fmt(100 * twin_rec["sd"][k] / abs(tgt[k]), ".1f") + " %"
                                       for k in PROPS) + " |", ""]
    rv0 = ((roc or {}).get("result") or {}).get("verification")
    sd8 = {}
    if rv0:
        sd8 = {r["property"]: r["seed_std"] for r in rv0["comparison"]}
        L[-1:-1] = ["| sd / mean, 8 seeds at rocklab's final point | " + " | ".join(
            fmt(100 * sd8[k] / abs(tgt[k]), ".1f") + " %" for k in PROPS) + " |"]
    noisy = [LABELS[k] for k in PROPS
             if max(twin_rec["sd"][k], sd8.get(k, 0.0)) / abs(tgt[k]) > TOLERANCE / 100]
    if noisy:
        L += [f"The seed scatter of {', '.join(noisy)} at this fidelity exceeds the tolerance "
              "(three seeds of the twin under-state it; eight seeds of rocklab's final point "
              "give the last row), so the twin's three-seed mean is itself uncertain by about "
              "the scatter over the square root of three, and "
              "a one-seed evaluation comes within 5 % of the mean on it partly by chance, for "
              "both methods alike (a method that evaluates more points draws more chances), and "
              "a mean over seeds needs many of them before its standard error is half the "
              "tolerance (rocklab's stop rule).", ""]
    tr = _load("truth.json")
    if tr and tr.get("runs"):
        import statistics

        runs = tr["runs"]
        mean = {k: statistics.fmean(r["properties"][k] for r in runs) for k in PROPS}
        L += [f"**The answer itself on the calibrators' seeds** (`baseline truth`: the twin's "
              f"material on packing seed{'s' if len(runs) > 1 else ''} "
              f"{', '.join(str(r['seed']) for r in runs)}, not counted in any budget):", "",
              "| seed | " + " | ".join(LABELS[k] for k in PROPS) + " | worst, six | worst, "
              "five |", "|---|" + "---|" * (len(PROPS) + 2)]
        for r in runs + ([{"seed": "mean", "properties": mean}] if len(runs) > 1 else []):
            m = r["properties"]
            L.append(f"| {r['seed']} | " + " | ".join(_fmt_pct(100 * (m[k] / tgt[k] - 1))
                                                       for k in PROPS)
                     + f" | {fmt(worst_error(m, tgt), '.1f')} % | "
                     f"{fmt(worst_error(m, tgt, FIVE), '.1f')} % |")
        L.append("")
    L += _design(roc, gls)
    seqs = {}
    if roc is not None and roc.get("evaluations"):
        seqs["rocklab"] = [dict(e) for e in roc["evaluations"]]
    for v, g in gls.items():
        if g is None or not g.get("evaluations"):
            continue
        seq = []
        for e in g["evaluations"]:  # a scaled sample's confirmation run follows the sample
            seq.append({k: e[k] for k in ("n_tests", "worst_error_percent", "properties",
                                          "cpu_s")})
            if e.get("confirm"):
                seq.append({k: e["confirm"][k] for k in ("n_tests", "worst_error_percent",
                                                         "properties", "cpu_s")})
        seqs[v] = seq
    for seq in seqs.values():
        done = 0
        for e in seq:
            done += e["n_tests"]
            e["tests_so_far"] = done
            e["worst5"] = worst_error(e["properties"], tgt, FIVE)
    names = {"rocklab": "rocklab calibrate (surrogate, exact scalings)",
             "raw": "GrainLearning IBF, all 6 parameters (scales too)",
             "scaled": "GrainLearning IBF, 4 shape parameters + rocklab's exact scalings"}
    rows, summary = [], {}
    for m, seq in seqs.items():
        r = _reach(seq)
        summary[m] = r
        b6 = _best(seq, "worst_error_percent")
        b5 = _best(seq, "worst5")
        if m == "rocklab":
            res = roc.get("result")
            stop = (f"its own rule: {res['n_simulated_tests']} lab tests, converged "
                    f"{'yes' if res['converged'] else 'no'}") if res else "run not finished"
            n_ev = str(len(seq))
        else:
            g = gls[m]
            stop = g.get("stop", "stopped for the session's time (partial)")
            n_ev = f"{len(g['evaluations'])} ({len({e['iteration'] for e in g['evaluations']})}"\
                   " iter.)"
        rows.append([names[m], n_ev, str(seq[-1]["tests_so_far"]),
                     str(r["tests"]) if r["reached"] else "not reached",
                     f"{fmt(b6[0], '.1f')} % ({b6[1]})", f"{fmt(b5[0], '.1f')} % ({b5[1]})",
                     fmt(sum(e["cpu_s"] for e in seq) / 60, ".1f") + " min", stop])
    L += ["## Lab tests to the tolerance (5 % on every property)", "",
          "Lab tests counted as rocklab's `n_simulated_tests` counts them (one seed's UCS, "
          "Brazilian and each triaxial stage: 5 per evaluation; a re-evaluation read from the "
          "store counts again, as rocklab counts it), in the order they ran, up to the first "
          "simulated evaluation whose worst error over the six properties is within 5 %. "
          "*best*: the lowest worst error of any simulated evaluation, with the lab tests run "
          "when it came; *five*: the same without TS (whose seed scatter exceeds the tolerance, "
          "above). rocklab's design and batch points run at its start's moduli and strength "
          "(unscaled); its surrogate optimum and verifications at the scaled ones; an added "
          "verification seed is a row of its own. CPU: the simulations' process time.", "",
          "| method | evaluations | lab tests run | lab tests to 5 % | best, six (at lab tests) "
          "| best, five without TS (at lab tests) | CPU | stop |",
          "|---|---|---|---|---|---|---|---|"]
    L += ["| " + " | ".join(r) + " |" for r in rows]
    L.append("")
    if "rocklab" in seqs and seqs["rocklab"]:
        rseq = seqs["rocklab"]
        rt = rseq[-1]["tests_so_far"]
        rb6, rb5 = _best(rseq, "worst_error_percent"), _best(rseq, "worst5")
        L += ["### At the same budget", ""]
        for v in ("raw", "scaled"):
            if v not in seqs:
                continue
            within = [e for e in seqs[v] if e["tests_so_far"] <= rt]
            g6, g5 = _best(within, "worst_error_percent"), _best(within, "worst5")
            L.append(f"- GrainLearning ({v}) within rocklab's {rt} lab tests: best "
                     f"{fmt(g6[0], '.1f')} % on six, {fmt(g5[0], '.1f')} % on five "
                     f"(rocklab: {fmt(rb6[0], '.1f')} % and {fmt(rb5[0], '.1f')} %); "
                     f"over all its {seqs[v][-1]['tests_so_far']} lab tests: "
                     f"{fmt(_best(seqs[v], 'worst_error_percent')[0], '.1f')} % and "
                     f"{fmt(_best(seqs[v], 'worst5')[0], '.1f')} %.")
        rr = summary["rocklab"]
        for v in ("raw", "scaled"):
            if v not in summary:
                continue
            s_ = summary[v]
            if rr["reached"] and s_["reached"]:
                L.append(f"- rocklab / GrainLearning ({v}), lab tests to 5 %: {rr['tests']} / "
                         f"{s_['tests']} = {rr['tests'] / s_['tests']:.2f} (goal: 0.25 or "
                         "less).")
            elif rr["reached"]:
                L.append(f"- GrainLearning ({v}) did not reach 5 % in {s_['total']} lab tests: "
                         f"rocklab's {rr['tests']} are at most {rr['tests'] / s_['total']:.2f} "
                         "of what it needs (goal: 0.25 or less).")
            else:
                L.append(f"- Neither rocklab nor GrainLearning ({v}) reached 5 % on all six in "
                         "its run: the goal's ratio was not measured.")
        L.append("")
    # what was measured, what was not, and what it cost
    # per programme (5 lab tests): an entry of several seeds is divided by its seeds; one read
    # from the store (no CPU) is left out
    raw_entries = [e for m in seqs for e in
                   ((roc or {}).get("evaluations", []) if m == "rocklab"
                    else gls[m]["evaluations"]) if e.get("cpu_s", 0) > 0.5]
    cpus = [5 * e["cpu_s"] / e["n_tests"] for e in raw_entries]
    walls = [5 * e["wall_s"] / e["n_tests"] for e in raw_entries]
    if cpus:
        per = sum(cpus) / len(cpus)
        budget = GL_SETTINGS["num_samples"] * GL_SETTINGS["num_iter"]
        L += ["### What was measured, what was not, and the cost", ""]
        for v, g in gls.items():
            if g is None or not g.get("evaluations"):
                continue
            n = len(g["evaluations"])
            if "stop" not in g:
                last = max(e["iteration"] for e in g["evaluations"])
                L.append(f"- GrainLearning ({v}) ran {n} of its {budget} samples, up to "
                         f"iteration {last} (of 0-{GL_SETTINGS['num_iter'] - 1}; iteration 0 is "
                         "its Halton start, the filter's resampling begins with iteration 1) "
                         "before it was stopped for the session's time: a partial run.")
            else:
                L.append(f"- GrainLearning ({v}): {g['stop']}.")
        L += [f"- A tiny-fidelity programme (5 lab tests, one seed) cost {per:.1f} s of CPU on "
              f"average ({min(cpus):.1f}-{max(cpus):.1f} s) and {min(walls):.0f}-"
              f"{max(walls):.0f} s of wall on the shared 2-core host, whose load average "
              "stood at 10-15 from other jobs during these runs (read with uptime). "
              f"GrainLearning's full budget of {budget} samples is then about "
              f"{budget * per / 3600:.1f} CPU-hours (about half that in wall on two free "
              "cores); rocklab's run cost "
              f"{sum(e['cpu_s'] for e in seqs.get('rocklab', [])) / 60:.1f} CPU-minutes.", ""]
    ver = {v: _load(f"verify_{v}.json") for v in ("raw", "scaled")}
    ver = {v: r for v, r in ver.items() if r}
    rv = ((roc or {}).get("result") or {}).get("verification")
    if rv or ver:
        L += ["### The best points on packing seeds 1-8", "",
              "One seed's errors carry its scatter, and the best of many one-seed evaluations "
              "is partly luck. rocklab's own verification averages seeds 1-8 at its final "
              "point; GrainLearning (raw)'s best point (lowest worst error on seed 1) was "
              "re-run on seeds 2-8, and GrainLearning (scaled)'s answer, the scaled point of "
              "the sample whose scaled errors were predicted lowest, on seeds 1-8 (`baseline "
              "verify raw|scaled`; these lab tests are not in the search budgets above). "
              "Errors of the 8-seed means:", "",
              "| point | " + " | ".join(LABELS[k] for k in PROPS) + " | worst, six | worst, five "
              "|", "|---|" + "---|" * (len(PROPS) + 2)]
        if rv:
            rows_v = {r["property"]: r for r in rv["comparison"]}
            m = {k: rows_v[k]["simulated"] for k in PROPS}
            L.append("| rocklab, its last verification | " + " | ".join(
                _fmt_pct(100 * (m[k] / tgt[k] - 1)) for k in PROPS) + f" | "
                f"{fmt(worst_error(m, tgt), '.1f')} % | "
                f"{fmt(worst_error(m, tgt, FIVE), '.1f')} % |")
        tr8 = _load("truth.json")
        truth_worst = None
        if tr8 and len(tr8.get("runs", [])) > 1:
            import statistics

            m = {k: statistics.fmean(r["properties"][k] for r in tr8["runs"]) for k in PROPS}
            L.append(f"| the twin's own material (seeds 1-{len(tr8['runs'])}) | " + " | ".join(
                _fmt_pct(100 * (m[k] / tgt[k] - 1)) for k in PROPS) + f" | "
                f"{fmt(worst_error(m, tgt), '.1f')} % | "
                f"{fmt(worst_error(m, tgt, FIVE), '.1f')} % |")
            truth_worst = worst_error(m, tgt)
        for v in ("raw", "scaled"):
            if v in ver:
                m = ver[v]["mean"]
                L.append(f"| GrainLearning ({v}), best point | " + " | ".join(
                    _fmt_pct(100 * (m[k] / tgt[k] - 1)) for k in PROPS) + f" | "
                    f"{fmt(ver[v]['worst_error_percent'], '.1f')} % | "
                    f"{fmt(ver[v]['worst5_error_percent'], '.1f')} % |")
        L.append("")
        if truth_worst is not None and truth_worst > TOLERANCE:
            L += ["Reading: the twin's own material, averaged over the calibrators' seeds, is "
                  "itself outside 5 % of its three-seed target (the twin's row): on this "
                  "target at tiny fidelity 5 % on all six is not a property of a material but "
                  "of seed luck, so 'lab tests to 5 %' could not be measured for either "
                  "method. What was measured is the quality at a budget: the errors of each "
                  "method's answer on eight seeds, against the same errors of the true "
                  "material.", ""]
    for v, g in gls.items():
        if g is None or not g.get("evaluations"):
            continue
        L += [f"### GrainLearning ({v}): per iteration", "",
              "| iteration | samples | best worst error | median worst error | sigma |",
              "|---|---|---|---|---|"]
        key = "scaled_worst_error_percent" if v == "scaled" else "worst_error_percent"
        sig = {s["iteration"]: s for s in g.get("iterations", [])}
        for it in sorted({e["iteration"] for e in g["evaluations"]}):
            ws = sorted(e[key] if e.get(key) is not None else math.inf
                        for e in g["evaluations"] if e["iteration"] == it)
            med = ws[len(ws) // 2]
            L.append(f"| {it} | {len(ws)} | {fmt(ws[0], '.1f')} % | {fmt(med, '.1f')} % | "
                     f"{fmt(sig.get(it, {}).get('sigma'), '.3g')} |")
        if v == "scaled":
            L.append("")
            L.append("(scaled: the errors are those the exact scalings predict for each "
                     "sample's scaled point; a sample predicted within 5 % is simulated there, "
                     "and only that simulation counts as reaching the tolerance.)")
        L.append("")
    if roc is not None and roc.get("evaluations"):
        L += ["### rocklab: evaluations", "",
              "| # | stage | seeds | lab tests so far | worst error | " +
              " | ".join(LABELS[k] for k in PROPS) + " |",
              "|---|---|---|---|---|" + "---|" * len(PROPS)]
        for i, e in enumerate(roc["evaluations"]):
            err = [_fmt_pct(100 * (e["properties"][k] / tgt[k] - 1))
                   if e["properties"].get(k) is not None else "–" for k in PROPS]
            L.append(f"| {i + 1} | {e['stage']} | {len(e['seeds'])} | {e['tests_so_far']} | "
                     f"{fmt(e['worst_error_percent'], '.1f')} % | " + " | ".join(err) + " |")
        L.append("")
    return publish(HERE / "baseline.md", "\n".join(L) + "\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("twin")
    sub.add_parser("truth")
    sub.add_parser("rocklab")
    g = sub.add_parser("gl")
    g.add_argument("variant", choices=("raw", "scaled"))
    sub.add_parser("serve")
    vp = sub.add_parser("verify")
    vp.add_argument("variant", choices=("raw", "scaled"))
    sub.add_parser("report")
    args = ap.parse_args(argv)
    if args.cmd == "twin":
        twin()
    elif args.cmd == "truth":
        truth()
    elif args.cmd == "rocklab":
        run_rocklab()
    elif args.cmd == "gl":
        sys.exit(run_gl(args.variant))
    elif args.cmd == "serve":
        serve()
    elif args.cmd == "verify":
        verify(args.variant)
    else:
        report()


if __name__ == "__main__":
    main()
