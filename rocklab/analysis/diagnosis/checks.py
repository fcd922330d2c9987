"""The checks of one measured/simulated pair, one function per effect.

Each ``check_*`` takes a :class:`~.measured.MeasuredView`, a :class:`~.simulation.SimulatedSet`
and a :class:`CheckContext` and returns an :class:`~.effects.EffectResult`; the
statistics themselves live in :mod:`.effects`. Which check belongs to which
effect (with its cause and extension) is :mod:`.catalogue`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats
from statsmodels.stats.multitest import multipletests

from rocklab.analysis.diagnosis import effects as fx
from rocklab.analysis.diagnosis.effects import EffectResult
from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.simulation import SimulatedSet

__all__ = ["CheckContext", "family_reach", "table_reach", "check_crack_closure", "check_envelope_curvature",
           "check_envelope_convexity",
           "check_strength_scatter", "check_strength_ratio", "check_envelope_intercept", "holm"]


@dataclass(frozen=True)
class CheckContext:
    """What every check may use besides the two data sides.

    ``design_ranges`` (``{"ucs_over_ts": (lo, hi), "friction_angle_deg": ...,
    "intercept_ratio": ...}``) overrides the reach of the family; by default it is
    :func:`family_reach` of ``model`` on specimens of ``genesis``.
    """

    alpha: float = 0.01
    design_ranges: dict | None = None
    model: str = "parallel_bond"
    genesis: dict | None = None

    def reach(self) -> tuple[dict, str]:
        """The design ranges that apply and where they come from."""
        if self.design_ranges is not None:
            return self.design_ranges, "given"
        return family_reach(self.model, self.genesis)


def family_reach(model: str, genesis: dict | None = None) -> tuple[dict, str]:
    """What contact model ``model`` reaches, measured with rocklab's engine: the ranges of
    UCS/TS, friction angle [deg] and envelope intercept ratio ``R`` [-] over its reach table
    (``rocklab/data/reach/<model>.csv``, :func:`rocklab.analysis.calibration.family_design`),
    and a description of the source.

    A reach table was measured on the *default* specimen genesis, so it is no evidence for
    specimens made otherwise (at ``installation_gap_ratio`` 0.5 the parallel bond reaches
    UCS/TS ~20, against 9.2 in its table): with non-default ``genesis``, or without a table,
    the ranges are empty and only the diagnosed material's own simulation decides.
    """
    from rocklab.analysis.calibration import family_design

    if genesis:
        return {}, (f"none: the {model} reach table was measured on the default specimen genesis, "
                    f"not {genesis}; only the material's own simulation decides")
    d = family_design(model)
    if d is None:
        return {}, f"none: no measured reach table for {model}; only the material's own simulation decides"
    out = table_reach(d)
    return out, f"rocklab/data/reach/{model}.csv ({len(d)} runs of {model}, default genesis)"


def table_reach(design, columns: dict[str, str] | None = None) -> dict[str, tuple[float, float]]:
    """The ranges of UCS/TS, friction angle [deg] and envelope intercept ratio ``R`` [-] over the
    runs of a design table (``columns`` maps the data-set property keys to its columns, e.g.
    :data:`rocklab.analysis.calibration.TABLE5_COLUMNS` for the paper's Table 5)."""
    from rocklab.mechanics import envelope_intercept_ratio

    c = {k: (columns or {}).get(k, k) for k in ("ucs_mpa", "tensile_strength_mpa",
                                                 "friction_angle_deg", "cohesion_mpa")}
    u, t = (design[c[k]].to_numpy(float) for k in ("ucs_mpa", "tensile_strength_mpa"))
    th, coh = (design[c[k]].to_numpy(float) for k in ("friction_angle_deg", "cohesion_mpa"))
    out = {}
    for key, v in (("ucs_over_ts", u / t), ("friction_angle_deg", th),
                   ("intercept_ratio", envelope_intercept_ratio(u, th, coh))):
        v = v[np.isfinite(v)]
        if v.size:
            out[key] = (float(v.min()), float(v.max()))
    return out


def check_crack_closure(meas: MeasuredView, sim: SimulatedSet, ctx: CheckContext) -> EffectResult:
    """Closure toe per measured curve against the simulated mean curve; Fisher-combined p."""
    alpha = ctx.alpha
    if not meas.ucs_curves:
        return EffectResult("crack_closure", None, {},
                            "no measured stress–strain curves (summary values only): the shape "
                            "of the pre-peak curve cannot be examined")
    sc = sim.ucs_curves()
    if not sc:
        return EffectResult("crack_closure", None, {}, "no simulated UCS curve")
    se, ss = fx.mean_curve(sc)
    per = {}
    results = []
    for sid, e, s in meas.ucs_curves:
        r = fx.crack_closure_test(e, s, se, ss, alpha=alpha, where=sid)
        results.append(r)
        per[sid] = {"detected": r.detected, "reason": r.reason,
                    **{k: r.evidence.get(k) for k in ("F", "p_value", "delta_bic", "eps_c",
                                                       "toe_fraction", "sigma_cc_mpa",
                                                       "secant_over_tangent_measured",
                                                       "secant_over_tangent_simulated")}}
    testable = [r for r in results if r.testable]
    ev: dict[str, Any] = {"per_specimen": per, "n_curves": len(results), "n_testable": len(testable),
                          "simulated_seeds": sim.seeds}
    where = ", ".join(sid for sid, _, _ in meas.ucs_curves)
    if not testable:
        return EffectResult("crack_closure", None, ev, results[0].reason, where)

    ps = [max(r.evidence["p_value"], 1e-300) for r in testable]
    ev["fisher_combined_p"] = float(stats.combine_pvalues(ps, method="fisher")[1])
    ev["median_toe_fraction"] = float(np.median([r.evidence["toe_fraction"] for r in testable]))
    ev["median_eps_c"] = float(np.median([r.evidence["eps_c"] for r in testable]))
    ev["median_delta_bic"] = float(np.median([r.evidence["delta_bic"] for r in testable]))
    ev["p_value"] = ev["fisher_combined_p"]
    ev["effect_size"] = {"median_eps_c": ev["median_eps_c"],
                         "median_toe_fraction": ev["median_toe_fraction"]}
    n_hit = sum(bool(r.detected) for r in testable)
    n_strong = sum(bool(r.evidence.get("criteria_met")) for r in testable)
    ev["n_detected"] = n_hit  # curves found on their own nominal p-value
    ev["n_criteria_met"] = n_strong  # curves with a toe of practical size and Delta BIC >= 10
    # a majority of the curves must show a toe of practical size; the p-value is Fisher's
    # combination over the curves (Fisher 1932), which the Holm step then adjusts
    ev["criteria_met"] = bool(n_strong * 2 >= len(testable) and n_strong > 0)
    hit = ev["criteria_met"] and ev["p_value"] < alpha
    reason = (f"{n_strong} of {len(testable)} measured curves show a closure toe the simulation "
              f"lacks (median toe {100 * ev['median_toe_fraction']:.1f} % of the 0–50 % strain "
              f"span, median Delta BIC {ev['median_delta_bic']:.0f}, Fisher p "
              f"{ev['fisher_combined_p']:.2g})")
    return EffectResult("crack_closure", bool(hit), ev, reason, where)


def _envelope_shape(test, effect: str, meas: MeasuredView, sim: SimulatedSet,
                    ctx: CheckContext) -> EffectResult:
    """``test`` (an envelope-shape test of :mod:`.effects`) on the measured
    peaks against the simulated ones."""
    if not meas.sigma3.size:
        return EffectResult(effect, None, {},
                            "no individual peak strengths (summary values only): the envelope "
                            "shape cannot be examined")
    t3, t1 = sim.peaks()
    return test(meas.sigma3, meas.sigma1, t3 if t3.size else None, t1 if t1.size else None,
                sigma_ci_mpa=meas.ucs_for_scaling(), alpha=ctx.alpha,
                where="confinements " + ", ".join(f"{v:g}" for v in np.unique(meas.sigma3))
                + " MPa")


def check_envelope_curvature(meas: MeasuredView, sim: SimulatedSet, ctx: CheckContext) -> EffectResult:
    """Concave envelope residual (measured - simulated peaks) against sigma3."""
    return _envelope_shape(fx.envelope_curvature_test, "envelope_curvature", meas, sim, ctx)


def check_envelope_convexity(meas: MeasuredView, sim: SimulatedSet, ctx: CheckContext) -> EffectResult:
    """Convex envelope residual (measured - simulated peaks) against sigma3: confined strength
    gained faster than the model's (grain interlock)."""
    return _envelope_shape(fx.envelope_convexity_test, "envelope_convexity", meas, sim, ctx)


def check_strength_scatter(meas: MeasuredView, sim: SimulatedSet, ctx: CheckContext) -> EffectResult:
    """Replicate spread against the simulation's seed-to-seed spread."""
    if not meas.groups:
        return EffectResult("strength_scatter", None, {},
                            "no individual specimens (summary values only): replicate spread is "
                            "not known")
    return fx.strength_scatter_test(meas.groups, sim.groups(), alpha=ctx.alpha,
                                    where=", ".join(f"{k[0]}@{k[1]:g}MPa" for k in meas.groups))


def check_strength_ratio(meas: MeasuredView, sim: SimulatedSet, ctx: CheckContext) -> EffectResult:
    """UCS/TS and the friction angle against what the model family reaches."""
    sim_ratio = None
    u, t = sim.ucs_values(), sim.ts_values()
    if u.size and t.size:
        # the ratio of the means: a mean of per-seed ratios is biased high when TS scatters
        # (Jensen; 15.1 against 8.0 on a tiny-fidelity data set with 40 % TS scatter)
        sim_ratio = float(u.mean() / t.mean())
    sf = sim.friction_angles()
    dr, source = ctx.reach()
    res = fx.strength_ratio_test(meas.ucs if meas.ucs.size else None,
                                 meas.ts if meas.ts.size else None,
                                 friction_angle_deg=meas.friction_angle_deg,
                                 design_ratio_range=dr.get("ucs_over_ts"),
                                 design_friction_range=dr.get("friction_angle_deg"),
                                 simulated_ratio=sim_ratio,
                                 simulated_friction_deg=sf if sf.size else None,
                                 alpha=ctx.alpha, where="UCS/TS and friction angle",
                                 design_source=source)
    res.evidence["friction_angle_source"] = meas.friction_source
    res.evidence["model"] = ctx.model
    return res


def check_envelope_intercept(meas: MeasuredView, sim: SimulatedSet,
                             ctx: CheckContext) -> EffectResult:
    """The envelope intercept ratio ``R = 2 C sqrt(q)/UCS`` against what the family reaches."""
    value, source = meas.intercept_ratio()
    dr, design = ctx.reach()
    res = fx.intercept_ratio_test(value, design_range=dr.get("intercept_ratio"),
                                  simulated_ratio=sim.intercept_ratio(), source=source,
                                  design_source=design, se_log=meas.intercept_log_se(),
                                  alpha=ctx.alpha,
                                  where="UCS, friction angle and cohesion together")
    res.evidence["model"] = ctx.model
    return res


def holm(results: list[EffectResult], alpha: float | None = None) -> None:
    """Holm's step-down adjustment (Holm 1979) across the effects checked, and the decision.

    The family is every testable result with a finite ``p_value``; each gets
    ``holm_p_value``. With ``alpha`` the detection is re-decided on it: found only if the
    check's other conditions hold (``criteria_met``) and ``holm_p_value < alpha``, so the
    family-wise error rate of the whole diagnosis of one data set is at most ``alpha``.
    Results without a p-value (comparisons of summary values with a range) keep their
    deterministic decision, recorded in ``evidence["decision"]``.
    """
    idx = [i for i, r in enumerate(results)
           if r.testable and isinstance(r.evidence.get("p_value"), float)
           and math.isfinite(r.evidence["p_value"])]
    if idx:
        ps = [results[i].evidence["p_value"] for i in idx]
        adj = multipletests(ps, method="holm")[1] if len(idx) > 1 else ps
        for i, a in zip(idx, adj):
            results[i].evidence["holm_p_value"] = float(a)
            results[i].evidence["holm_family_size"] = len(idx)
    if alpha is None:
        return
    for i, r in enumerate(results):
        if not r.testable:
            continue
        ev = r.evidence
        det = ev.get("deterministic_finding") or []
        if i not in idx:
            ev["decision"] = "deterministic (no p-value)" if r.detected else "not found"
            continue
        hp = ev["holm_p_value"]
        meets = bool(ev.get("criteria_met", r.detected))
        found = bool(det) or (meets and hp < alpha)
        ev["decision"] = (f"Holm-adjusted p {hp:.2g} {'<' if hp < alpha else '>='} family-wise "
                          f"alpha {alpha:g} over {ev['holm_family_size']} effects; other "
                          f"conditions {'met' if meets else 'not met'}"
                          + (f"; deterministic: {', '.join(det)}" if det else ""))
        if found != bool(r.detected):
            lead = ("not significant across the effects checked" if not found
                    else "significant across the effects checked")
            r.reason = f"{lead} ({ev['decision']}): {r.reason}"
        r.detected = found
