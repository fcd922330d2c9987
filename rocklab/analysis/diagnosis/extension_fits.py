"""Extension fits: switch the mechanism of a finding on, fit its parameter, measure the gain.

Each ``extend_*`` takes an :class:`ExtensionRun` (the measured side and the base programme), runs a bounded 1-D search (:func:`search`) of one extension parameter over
engine simulations (memoised per value), then reports the misfit before and after on the data
used to fit and on held-out data (:func:`verdict`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from scipy.optimize import minimize_scalar

from rocklab.analysis.calibration import CalibrationOptions, Calibrator, errors_percent
from rocklab.analysis.diagnosis import effects as fx
from rocklab.analysis.diagnosis.checks import CheckContext, check_crack_closure
from rocklab.analysis.diagnosis.gain import cross_validated_gain
from rocklab.analysis.diagnosis.material import rescale
from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.simulation import SimulatedSet, count_tests
from rocklab.analysis.diagnosis.simulation import simulate as run_programme
from rocklab.mechanics import mohr_coulomb_fit

__all__ = ["ExtensionRun", "CLOSURE_CRACK_FRACTION", "FLAT_JOINT_FIT", "FLAT_JOINT_PREDICT",
           "FLAT_JOINT_ITERATIONS", "search", "extend_closure", "extend_scatter",
           "extend_interlock", "extend_flat_joint", "verdict"]



@dataclass(frozen=True)
class ExtensionRun:
    """What an extension fit needs: the measured side and the base programme.

    Attributes
    ----------
    meas : MeasuredView
        The measured data set.
    params : dict
        Parameters of the base material (contact model ``model``).
    seeds : list of int
        Packing seeds of every simulation.
    fidelity : str
        Specimen size of the simulations.
    tests : tuple of str
        The lab tests the data set holds.
    conf : tuple of float
        Its triaxial confinements [MPa].
    executor : optional
        Executor of the simulations (None: in-process).
    log : callable
        Progress messages.
    genesis : dict, optional
        Specimen genesis options of every simulation ({}/None: the default genesis).
    base : SimulatedSet, optional
        The base material's simulation (the "before" of an extension that re-fits the model).
    model : str
        Contact model of the base material.
    """

    meas: MeasuredView
    params: dict
    seeds: list[int]
    fidelity: str
    tests: tuple[str, ...]
    conf: tuple[float, ...]
    executor: Any = None
    log: Callable[[str], None] = lambda m: None
    genesis: dict | None = None
    base: SimulatedSet | None = None
    model: str = "parallel_bond"


CLOSURE_CRACK_FRACTION = 0.1
"""crack_fraction held fixed while crack_closure_strain is searched (the toe strain grows
monotonically with crack_closure_strain at this fraction; see validation/diagnosis)."""


FLAT_JOINT_FIT = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson")
"""What the flat-joint fit sees: the properties of the UCS and Brazilian tests."""
FLAT_JOINT_PREDICT = ("friction_angle_deg", "cohesion_mpa")
"""What it predicts without having seen them: the envelope of the triaxial tests."""
FLAT_JOINT_ITERATIONS = 6
"""Calibration iterations of the flat-joint fit (each one evaluation over up to 3 seeds)."""


def _gain(n: int, rss_before: float, rss_after: float, k_added: int, k_base: int = 1) -> dict:
    """Delta AIC / BIC (before - after, > 0 = the extension pays for its parameters)."""
    n = max(n, 1)
    return {"n": n, "k_added": k_added,
            "delta_aic": fx.aic_gaussian(rss_before, n, k_base) - fx.aic_gaussian(rss_after, n, k_base + k_added),
            "delta_bic": fx.bic_gaussian(rss_before, n, k_base) - fx.bic_gaussian(rss_after, n, k_base + k_added)}


def _memoised(digits: int):
    """Decorator: call a one-parameter simulation once per value (rounded to ``digits``), since
    the 1-D searches come back to the same points and each evaluation is a set of lab tests."""
    def wrap(fn: Callable[[float], "SimulatedSet"]) -> Callable[[float], "SimulatedSet"]:
        cache: dict[float, SimulatedSet] = {}

        def call(value: float) -> SimulatedSet:
            key = round(value, digits)
            if key not in cache:
                cache[key] = fn(value)
            return cache[key]
        call.cache = cache  # every value evaluated: the candidates of the cross-validation
        return call
    return wrap


def _candidates(simulate) -> tuple[list[float], list[SimulatedSet]]:
    """The evaluated values of a memoised search (sorted; 0 = extension off comes first)."""
    keys = sorted(simulate.cache)
    return keys, [simulate.cache[k] for k in keys]


def _cv(out: dict, loss, keys: list[float], units: list[str], what: str) -> dict:
    """Attach the cross-validated gain (:func:`~.gain.cross_validated_gain`) to ``out``."""
    cv = cross_validated_gain(loss, base=keys.index(0.0), units=units, candidates=keys)
    cv["loss"] = what
    out["cross_validation"] = cv
    return out


def search(objective: Callable[[float], float], lo: float, hi: float, log: bool, maxiter: int,
            grid: Sequence[float] | None = None) -> tuple[float, list[dict]]:
    """Bounded 1-D search (Brent, in log space if asked); returns the best x and the trail.

    With a ``grid`` every grid value is evaluated and then the minimum is refined once: to the
    vertex of the parabola through it and its two neighbours, or, at an end of the grid, to the
    midpoint towards its neighbour (one more evaluation; the grid alone left the interlock fit
    a whole grid step from the hidden value, 0.15 for 0.4, see test_diagnosis_interlock).
    """

    trail: list[dict] = []

    def f(z):
        x = math.exp(z) if log else z
        v = objective(x)
        trail.append({"x": x, "objective": v})
        return v

    if grid is not None:
        zs = [math.log(x) if log else x for x in grid]
        vs = [f(z) for z in zs]
        k = int(np.argmin(vs))
        if len(zs) >= 3:
            if 0 < k < len(zs) - 1:
                a, b, c = zs[k - 1], zs[k], zs[k + 1]
                fa, fb, fc = vs[k - 1], vs[k], vs[k + 1]
                den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
                num = (b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)
                z = b - 0.5 * num / den if den != 0 else b
                z = min(max(z, a + 0.1 * (b - a)), c - 0.1 * (c - b))  # strictly inside (a, c)
            else:
                z = 0.5 * (zs[k] + zs[1 if k == 0 else k - 1])
            f(z)
    else:
        a, b = (math.log(lo), math.log(hi)) if log else (lo, hi)
        minimize_scalar(f, bounds=(a, b), method="bounded",
                        options={"maxiter": maxiter, "xatol": 0.05 if log else 0.02 * (hi - lo)})
    best = min(trail, key=lambda r: r["objective"])
    return best["x"], trail


def _curve_rss(meas_curves, sim: SimulatedSet, upto: float = 0.5) -> tuple[float, int, list[float]]:
    """Strain misfit of measured 0–upto curves against the simulated mean curve, after the
    exact scalings (strength: the curve to the measured peak; stiffness: one least-squares
    compliance factor), summed over curves; also the RMS per curve."""
    se, ss = fx.mean_curve(sim.ucs_curves())
    rss, n, rms = 0.0, 0, []
    for _, e, s in meas_curves:
        eps, sig = fx.pre_peak_part(e, s, upto)
        pk = float(np.max(s))
        scale = pk / float(ss.max())
        model = np.interp(sig, ss * scale, se * scale)
        a = float(np.dot(model, eps) / max(np.dot(model, model), 1e-300))  # stiffness scaling
        r = eps - a * model
        rss += float(np.sum(r ** 2))
        n += r.size
        rms.append(float(math.sqrt(np.mean(r ** 2))))
    return rss, n, rms


def extend_closure(run: ExtensionRun) -> dict:
    """crack_closure_strain (pb_microcracks, crack_fraction fixed at
    :data:`CLOSURE_CRACK_FRACTION`) against the measured 0–50 % UCS curves (fit: the first
    half of the curves; held out: the rest)."""
    curves = run.meas.ucs_curves
    if len(curves) >= 2:
        k = max(1, len(curves) // 2)
        fit, held = curves[:-k] if len(curves) - k >= 1 else curves[:1], curves[-k:]
    else:
        fit, held = curves, []
    ucs_only = ("ucs",)

    @_memoised(12)
    def simulate(ccs: float) -> SimulatedSet:
        p = dict(run.params)
        if ccs > 0:
            p.update(crack_fraction=CLOSURE_CRACK_FRACTION, crack_closure_strain=ccs)
        return run_programme(p, run.seeds, run.fidelity, ucs_only, (), run.executor,
                             genesis=run.genesis)

    def objective(ccs: float) -> float:
        rss, n, _ = _curve_rss(fit, simulate(ccs))
        run.log(f"  crack_closure_strain {ccs:.4g}: curve RMS {math.sqrt(rss / n):.3g}")
        return rss

    best, trail = search(objective, 5e-4, 3e-2, True, 8)
    before, after = simulate(0.0), simulate(best)
    rb, nb, rmsb = _curve_rss(fit, before)
    ra, na, rmsa = _curve_rss(fit, after)
    out = {"effect": "crack_closure", "parameters": {"crack_fraction": CLOSURE_CRACK_FRACTION,
                                                      "crack_closure_strain": best},
           "searched": "crack_closure_strain (Brent in log space, 5e-4–3e-2); crack_fraction fixed",
           "fit_on": [c[0] for c in fit], "trail": trail,
           "objective": "strain RMS of the 0–50 % UCS curve after exact strength and stiffness "
                        "scalings",
           "fit": {"rms_before": math.sqrt(rb / nb), "rms_after": math.sqrt(ra / na),
                   **_gain(nb, rb, ra, k_added=2)}}
    if held:
        hb, hn, _ = _curve_rss(held, before)
        ha, _, _ = _curve_rss(held, after)
        out["held_out"] = {"specimens": [c[0] for c in held], "rms_before": math.sqrt(hb / hn),
                           "rms_after": math.sqrt(ha / hn), **_gain(hn, hb, ha, k_added=2)}
    keys, sims = _candidates(simulate)
    loss = [[_curve_rss([c], sm)[0] / _curve_rss([c], sm)[1] for sm in sims] for c in curves]
    _cv(out, loss, keys, [c[0] for c in curves],
        "mean squared strain misfit of the 0–50 % curve per specimen (leave one specimen out)")
    # the toe the model still lacks after the extension
    res = check_crack_closure(run.meas, after, CheckContext(alpha=0.01))
    out["remaining_toe_fraction"] = res.evidence.get("median_toe_fraction")
    out["params_after"] = {**after.params}
    out["_simulated"] = {"before": before, "after": after}
    return verdict(out)


def _scatter_loss(groups: dict, sims: list[SimulatedSet]) -> tuple[list[list[float]], list[str]]:
    """Per replicate: -log N(x_k; mean of its group's other log values, s_c^2 (1 + 1/(n-1)))
    with s_c the pooled within-group log sd of candidate c's seeds (Gaussian predictive density
    of a new value, known spread)."""
    sds = []
    for sm in sims:
        g = sm.groups()
        ss, df = 0.0, 0
        for k in groups:
            if k in g and len(g[k]) >= 2:
                v = np.log(np.asarray(g[k], float))
                ss += float(np.sum((v - v.mean()) ** 2))
                df += v.size - 1
        sds.append(math.sqrt(ss / df) if df else math.nan)
    loss, units = [], []
    for k, vals in groups.items():
        x = np.log(np.asarray(vals, float))
        for i in range(x.size):
            rest = np.delete(x, i)
            row = []
            for s in sds:
                v = max(s, 1e-6) ** 2 * (1 + 1 / rest.size)
                row.append(0.5 * math.log(2 * math.pi * v) + (x[i] - rest.mean()) ** 2 / (2 * v))
            loss.append(row)
            units.append(f"{k[0]}@{k[1]:g} #{i + 1}")
    return loss, units


def extend_scatter(run: ExtensionRun) -> dict:
    """strength_cov (pb_weibull) against the measured replicate spread (fit: the largest
    replicate group; held out: the other groups of >= 3)."""
    groups = {k: v for k, v in run.meas.groups.items() if len(v) >= 3}
    keys = sorted(groups, key=lambda k: -len(groups[k]))
    fit_keys, held_keys = keys[:1], keys[1:]

    @_memoised(6)
    def simulate(cov: float) -> SimulatedSet:
        p = dict(run.params)
        if cov > 0:
            p.update(strength_distribution="weibull", strength_cov=cov)
        return run_programme(p, run.seeds, run.fidelity, run.tests, run.conf, run.executor,
                             genesis=run.genesis)

    def logsd(vals) -> float:
        v = np.log(np.asarray(vals, float))
        return float(v.std(ddof=1))

    def misfit(sim: SimulatedSet, ks) -> tuple[float, int]:
        g = sim.groups()
        r = [math.log(logsd(groups[k]) / max(logsd(g[k]), 1e-12)) for k in ks if k in g]
        return float(np.sum(np.square(r))), len(r)

    def objective(cov: float) -> float:
        v, _ = misfit(simulate(cov), fit_keys)
        run.log(f"  strength_cov {cov:.3g}: log CoV-ratio^2 {v:.3g}")
        return v

    best, trail = search(objective, 0.0, 0.8, False, 6, grid=(0.0, 0.2, 0.4, 0.6, 0.8))
    before, after = simulate(0.0), simulate(best)
    fb, nf = misfit(before, fit_keys)
    fa, _ = misfit(after, fit_keys)
    out = {"effect": "strength_scatter",
           "parameters": {"strength_distribution": "weibull", "strength_cov": best},
           "searched": "strength_cov on a grid 0–0.8 refined once (Weibull bond strengths); "
                       "bond strengths re-scaled to the measured mean by the exact strength "
                       "scaling",
           "fit_on": [f"{k[0]}@{k[1]:g}" for k in fit_keys], "trail": trail,
           "objective": "squared log ratio of measured to simulated CoV",
           "fit": {"misfit_before": fb, "misfit_after": fa, **_gain(max(nf, 1) * 2, fb + 1e-12, fa + 1e-12, 1)}}
    if held_keys:
        hb, hn = misfit(before, held_keys)
        ha, _ = misfit(after, held_keys)
        out["held_out"] = {"groups": [f"{k[0]}@{k[1]:g}" for k in held_keys],
                           "misfit_before": hb, "misfit_after": ha,
                           **_gain(max(hn, 1) * 2, hb + 1e-12, ha + 1e-12, 1)}
    keys, sims = _candidates(simulate)
    loss, units = _scatter_loss(groups, sims)
    if units:
        _cv(out, loss, keys, units, "negative log predictive density of each replicate's log "
            "strength given its group's other replicates and the simulated log spread (leave one "
            "specimen out) [nats]")
    u = after.ucs_values()
    p = dict(after.params)
    if run.meas.ucs.size and u.size:
        p["pb_tensile_mpa"] *= float(run.meas.ucs.mean()) / float(u.mean())
    out["params_after"] = p
    out["cov_after"] = {f"{k[0]}@{k[1]:g}": float(np.std(v, ddof=1) / np.mean(v))
                        for k, v in after.groups().items() if len(v) > 1}
    out["_simulated"] = {"before": before, "after": after}
    return verdict(out, key_before="misfit_before", key_after="misfit_after")


def extend_interlock(run: ExtensionRun, effects_found: list[str]) -> dict:
    """rolling_friction (pb_rolling) against the envelope (fit: all but the highest
    confinement; held out: the highest) and the UCS/TS ratio; ``effects_found`` names the
    findings the record answers."""
    meas = run.meas  # short name: the misfit helpers below all read the measured peaks
    levels = np.unique(meas.sigma3)
    hold = float(levels[-1]) if levels.size >= 3 else None

    @_memoised(6)
    def simulate(mu: float) -> SimulatedSet:
        p = dict(run.params, rolling_friction=mu)
        first = run_programme(p, run.seeds, run.fidelity, ("ucs",), (), run.executor,
                              genesis=run.genesis)
        p = rescale(p, meas, first)  # exact strength/stiffness re-scaling to the UCS and E
        return run_programme(p, run.seeds, run.fidelity, run.tests, run.conf, run.executor,
                             genesis=run.genesis)

    def env_rss(sim: SimulatedSet, held: bool) -> tuple[float, int]:
        t3, t1 = sim.peaks()
        if not t3.size or not meas.sigma3.size:
            return 0.0, 0
        means = {v: t1[t3 == v].mean() for v in np.unique(t3)}
        sel = (meas.sigma3 == hold) if held else (meas.sigma3 != hold)
        r = [s1 - means[s3] for s3, s1 in zip(meas.sigma3[sel], meas.sigma1[sel]) if s3 in means]
        return float(np.sum(np.square(r))), len(r)

    def _level_sse(sim: SimulatedSet, level: float) -> float:
        t3, t1 = sim.peaks()
        at = t1[t3 == level]
        if not at.size:
            return math.nan
        return float(np.sum((meas.sigma1[meas.sigma3 == level] - at.mean()) ** 2))

    def ratio_err(sim: SimulatedSet) -> float:
        u, t = sim.ucs_values(), sim.ts_values()
        if not (u.size and t.size and meas.ucs.size and meas.ts.size):
            return 0.0
        return math.log((meas.ucs.mean() / meas.ts.mean()) / (u.mean() / t.mean())) ** 2

    # the envelope is what rolling friction changes most (its slope, the friction angle), so it
    # is fitted whenever the data hold peaks at >= 2 confinements: a strength_ratio finding can
    # be the friction angle alone, which the UCS/TS term cannot see
    use_env = np.unique(meas.sigma3).size >= 2

    def objective(mu: float) -> float:
        sim = simulate(mu)
        v = (env_rss(sim, False)[0] / max(float(np.var(meas.sigma1)), 1e-9) if use_env else 0.0) + ratio_err(sim)
        run.log(f"  rolling_friction {mu:.3g}: objective {v:.4g}")
        return v

    best, trail = search(objective, 0.0, 1.0, False, 4, grid=(0.0, 0.15, 0.4, 0.8))
    before, after = simulate(0.0), simulate(best)
    named = ("envelope_curvature", "envelope_convexity", "strength_ratio")
    out: dict[str, Any] = {"effect": "+".join(e for e in named if e in effects_found),
                           "parameters": {"rolling_friction": best},
                           "searched": "rolling_friction on a grid 0–0.8 refined once around its "
                                       "minimum; moduli and bond strengths re-scaled to E and "
                                       "UCS at each value",
                           "trail": trail, "params_after": after.params}
    if use_env:
        rb, nb = env_rss(before, False)
        ra, _ = env_rss(after, False)
        out["fit"] = {"on": "peaks below the highest confinement",
                      "rms_before_mpa": math.sqrt(rb / max(nb, 1)), "rms_after_mpa": math.sqrt(ra / max(nb, 1)),
                      **_gain(nb, rb, ra, 1)}
        if hold is not None:
            hb, hn = env_rss(before, True)
            ha, _ = env_rss(after, True)
            out["held_out"] = {"on": f"peaks at the highest confinement {hold:g} MPa",
                               "rms_before_mpa": math.sqrt(hb / max(hn, 1)),
                               "rms_after_mpa": math.sqrt(ha / max(hn, 1)), **_gain(hn, hb, ha, 1)}
    if use_env:
        keys, sims = _candidates(simulate)
        lv = [float(v) for v in levels]
        loss = [[_level_sse(sm, v) for sm in sims] for v in lv]
        _cv(out, loss, keys, [f"{v:g} MPa" for v in lv],
            "squared misfit of the measured peaks at one confinement to the simulated mean "
            "there (leave one confinement out) [MPa^2]")
    u, t = after.ucs_values(), after.ts_values()
    if u.size and t.size:
        out["ucs_over_ts_after"] = float(u.mean() / t.mean())
        ub, tb = before.ucs_values(), before.ts_values()
        out["ucs_over_ts_before"] = float(ub.mean() / tb.mean())
        if meas.ucs.size and meas.ts.size:
            out["ucs_over_ts_measured"] = float(meas.ucs.mean() / meas.ts.mean())
    sf = after.friction_angles()
    if sf.size:
        out["friction_angle_after_deg"] = float(np.nanmean(sf))
        out["friction_angle_before_deg"] = float(np.nanmean(before.friction_angles()))
    if "fit" not in out and "ucs_over_ts_after" in out:
        m = out.get("ucs_over_ts_measured", math.nan)
        out["fit"] = {"on": "UCS/TS", "error_before": abs(math.log(m / out["ucs_over_ts_before"])),
                      "error_after": abs(math.log(m / out["ucs_over_ts_after"]))}
    out["_simulated"] = {"before": before, "after": after}
    return verdict(out, key_before="rms_before_mpa" if use_env else "error_before",
                    key_after="rms_after_mpa" if use_env else "error_after")


def _measured_envelope(meas) -> dict[str, float]:
    """Measured theta [deg] and C [MPa]: the summary values, else the Mohr–Coulomb line through
    the confined peaks (as the triaxial test fits it)."""
    p = meas.properties
    if all(k in p for k in FLAT_JOINT_PREDICT):
        return {k: float(p[k]) for k in FLAT_JOINT_PREDICT}
    conf = meas.sigma3 > 0
    if np.unique(meas.sigma3[conf]).size < 2:
        return {}
    line = mohr_coulomb_fit(meas.sigma3[conf], meas.sigma1[conf])
    return {k: float(line[k]) for k in FLAT_JOINT_PREDICT}


def _errors(sim: SimulatedSet, targets: dict[str, float]) -> dict[str, Any]:
    """Signed errors [%] of ``sim``'s seed-mean properties against ``targets`` and the worst."""
    err = errors_percent(sim.properties(), targets)
    return {"errors_percent": err,
            "worst_percent": max((abs(v) for v in err.values()), default=math.nan)}


def extend_flat_joint(run: ExtensionRun, effects_found: list[str]) -> dict:
    """Fit the flat joint to what the UCS and Brazilian tests give (:data:`FLAT_JOINT_FIT`)
    with the calibration (:class:`rocklab.analysis.calibration.Calibrator`, model
    ``flat_joint``, :data:`FLAT_JOINT_ITERATIONS` iterations, at most 3 seeds of the run), then
    predict theta and C (:data:`FLAT_JOINT_PREDICT`), which the fit did not see, from triaxial
    tests at the data set's confinements; errors before (the base material, ``run.base``) and
    after (the flat joint) on both."""
    t0, c0 = time.perf_counter(), time.process_time()
    targets = run.meas.targets()
    fit_t = {k: targets[k] for k in FLAT_JOINT_FIT if k in targets}
    held_t = _measured_envelope(run.meas)
    conf = tuple(run.conf) or (5.0, 10.0, 20.0)
    cal = Calibrator(fit_t, CalibrationOptions(
        seeds=tuple(run.seeds[:3]), fidelity=run.fidelity, confining_mpa=conf,
        max_iterations=FLAT_JOINT_ITERATIONS, model="flat_joint", genesis=run.genesis or {},
        search="newton"),
        executor=run.executor, log=run.log)
    res = cal.run()
    count_tests(res.n_simulated_tests)
    params = dict(res.final.params)
    run.log("extension flat_joint: predicting theta and C from triaxial tests ...")
    after = run_programme(params, run.seeds, run.fidelity, ("ucs", "brazilian", "triaxial"), conf,
                          run.executor, model="flat_joint", genesis=run.genesis)
    before = run.base
    out: dict[str, Any] = {
        "effect": "+".join(effects_found), "contact_model": "flat_joint", "parameters": params,
        "searched": (f"rocklab calibration of flat_joint on {', '.join(fit_t)} "
                     f"({len(res.history)} iterations, seeds {list(cal.seeds)}, "
                     f"{run.fidelity} fidelity); theta and C predicted, not fitted"),
        "calibration": {"iterations": len(res.history), "converged": res.converged,
                        "unreachable": list(res.unreachable), "on_bounds": res.on_bounds,
                        "n_simulated_tests": res.n_simulated_tests,
                        "errors_percent": errors_of(res)},
        "fit": {"on": list(fit_t), **_before_after(before, after, fit_t)},
        "held_out": {"on": list(held_t), **_before_after(before, after, held_t)},
        "ucs_over_ts_after": _ratio(after), "ucs_over_ts_before": _ratio(before),
        "intercept_ratio_after": after.intercept_ratio(),
        "intercept_ratio_before": before.intercept_ratio() if before is not None else None,
        "intercept_ratio_measured": run.meas.intercept_ratio()[0],
        "n_simulated_tests": res.n_simulated_tests + after.n_tests,
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0 if run.executor is None else None,
        "params_after": params, "_simulated": {"before": before, "after": after}}
    return flat_joint_verdict(out)


def errors_of(res) -> dict[str, float]:
    """Signed errors [%] of a calibration's final evaluation against its targets."""
    return errors_percent(res.final.mean, res.targets)


def _ratio(sim: SimulatedSet | None) -> float | None:
    if sim is None:
        return None
    u, t = sim.ucs_values(), sim.ts_values()
    return float(u.mean() / t.mean()) if u.size and t.size else None


def _before_after(before: SimulatedSet | None, after: SimulatedSet, targets: dict) -> dict:
    """Errors before (base material) and after (extension) on ``targets``."""
    b = _errors(before, targets) if before is not None else {"errors_percent": {},
                                                             "worst_percent": math.nan}
    a = _errors(after, targets)
    return {"measured": targets, "simulated_before": before.properties() if before else {},
            "simulated_after": after.properties(),
            "errors_before_percent": b["errors_percent"], "errors_after_percent": a["errors_percent"],
            "worst_before_percent": b["worst_percent"], "worst_after_percent": a["worst_percent"]}


def flat_joint_verdict(out: dict) -> dict:
    """The verdict of :func:`extend_flat_joint`: does the flat joint predict the properties its
    fit did not see (theta, C) better than the base material? Gains are reductions of the
    worst |error| [percentage points]; with two held-out properties there is nothing to
    cross-validate, so no interval."""
    fit, held = out["fit"], out["held_out"]
    out["fit_gain"] = fit["worst_before_percent"] - fit["worst_after_percent"]
    out["held_out_gain"] = held["worst_before_percent"] - held["worst_after_percent"]
    out["held_out_gain_ci"] = None
    out["split_held_out_gain"] = out["held_out_gain"]
    per = ", ".join(f"{k} {held['errors_before_percent'].get(k, math.nan):+.1f} % -> "
                    f"{held['errors_after_percent'].get(k, math.nan):+.1f} %" for k in held["on"])
    if not held["on"]:
        out["verdict"] = "no held-out property: the data set gives no friction angle or cohesion"
    elif out["held_out_gain"] > 0:
        out["verdict"] = (f"the flat joint predicts the unseen {per} (worst |error| "
                          f"{held['worst_before_percent']:.1f} % -> {held['worst_after_percent']:.1f} %)")
    else:
        out["verdict"] = (f"no gain on the unseen properties: {per} (worst |error| "
                          f"{held['worst_before_percent']:.1f} % -> {held['worst_after_percent']:.1f} %)")
    return out


def verdict(out: dict, key_before: str = "rms_before", key_after: str = "rms_after") -> dict:
    """The gain on the fitted data, the single held-out split, and the verdict.

    With a cross-validation (``out["cross_validation"]``, :mod:`.gain`) the verdict is its:
    "survives" only if the bootstrap interval of the cross-validated held-out gain excludes
    zero; ``held_out_gain`` and ``held_out_gain_ci`` are then the cross-validated values (in
    the units of ``cross_validation["loss"]``) and the single split's RMS difference is kept as
    ``split_held_out_gain``. Without one (no units to fold over) no gain can survive.
    """
    fit = out.get("fit", {})
    held = out.get("held_out")
    fit_gain = fit.get(key_before, math.nan) - fit.get(key_after, math.nan) if fit else math.nan
    out["fit_gain"] = fit_gain
    out["split_held_out_gain"] = (held.get(key_before, math.nan) - held.get(key_after, math.nan)
                                  if held is not None else None)
    cv = out.get("cross_validation")
    if cv is None:
        out["held_out_gain"], out["held_out_gain_ci"] = None, None
        out["verdict"] = ("gain on the fitted data; too few units to cross-validate it"
                          if fit_gain > 0 else "no gain: the extension does not improve the fit")
        return out
    out["held_out_gain"], out["held_out_gain_ci"] = cv["held_out_gain"], cv["ci"]
    if cv["survives"]:
        out["verdict"] = f"gain survives cross-validation: {cv['reason']}"
    elif not fit_gain > 0:
        out["verdict"] = f"no gain: the extension does not improve the fit ({cv['reason']})"
    else:
        out["verdict"] = f"gain on the fitted data does NOT survive cross-validation: {cv['reason']}"
    return out
