"""Statistical checks that name a bonded-particle-model deficiency from measured data.

Each check takes measured arrays (and, where it matters, the simulated counterparts of the
calibrated base model) and returns an :class:`EffectResult`: ``detected`` is True (the
measured data show the effect and the simulation does not), False (tested, not found) or
None (*not testable*: the data cannot tell, with the ``reason``). The statistics (nested F
tests, information criteria, Holm's step-down adjustment) are named and cited per check:

``crack_closure``
    The pre-peak curve up to 50 % of the peak, strain as a function of stress, fitted by a
    straight line ``eps = e0 + sigma/E`` and by the exponential closure law
    ``eps = e0 + sigma/E + eps_c (1 - exp(-sigma/sigma_c))`` (two extra parameters); nested F
    test and Delta BIC. With a simulated curve the same pair is fitted to the *residual*
    ``eps_meas(sigma) - eps_sim(sigma)`` (the straight part absorbs a modulus mismatch, so only
    a toe the simulation lacks remains).
``envelope_curvature``
    Peaks (sigma3, sigma1) with replicates: straight line vs quadratic in sigma3 (nested F test
    by ``statsmodels`` ``compare_f_test``; concave = negative quadratic term), Hoek–Brown vs
    Mohr–Coulomb by BIC, and, with simulated peaks, the same on the residual
    ``sigma1_meas - sigma1_sim(sigma3)`` together with the Spearman correlation of
    ``|residual of the model's line|`` with sigma3 (Dang's "misfit grows with confinement").
    Needs >= 3 distinct confinements and sigma3_max >= 0.3 sigma_ci (Hoek & Brown 1997; §3.6).
    With replicates on both sides at >= 4 shared levels the decisive test is
    :func:`curvature_lr_test` (the residual's level means weighted by the measured and the
    simulated replicate variances, a one-sided likelihood-ratio t test); otherwise the F test of
    the residual, made one-sided (the hypothesis is a concave residual).
``strength_scatter``
    Replicate spread vs the simulation's seed-to-seed spread, on log values (so the variance is
    CoV^2 and a different mean does not matter), pooled within groups: one-sided F test of the
    pooled variances, Levene (median-centred) and Bartlett beside it, CoV ratio as effect size.
``strength_ratio``
    UCS/TS and the friction angle against what the model family reaches (rocklab's measured
    reach table of the family, ``rocklab/data/reach``, widened by the simulated values); with
    replicates a one-sided t test of log(UCS/TS) against the edge of the range.
``envelope_intercept``
    The envelope's intercept ratio ``R = 2 C sqrt(q)/UCS`` against what the family reaches
    (same reach, deterministic): UCS, theta and C cannot all be matched outside it.

The p-values of the single checks are nominal; each check also records ``criteria_met``, its
detection conditions other than the p-value (effect size floors, sign), so the diagnosis can
decide on the Holm-adjusted p-value across the effects checked
(:func:`rocklab.analysis.diagnosis.checks.holm`). For the closure law the extra amplitude sits on its boundary under
H0 (the Davies problem, §3.2), so detection also requires Delta BIC >= ``min_delta_bic``
(10 by default: "very strong" on the Kass–Raftery scale) which keeps the nominal level
conservative.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import optimize, stats

from rocklab.jsonio import jsonable

__all__ = [
    "EffectResult",
    "closure_law",
    "fit_closure",
    "pre_peak_part",
    "mean_curve",
    "crack_closure_test",
    "envelope_curvature_test",
    "envelope_convexity_test",
    "strength_scatter_test",
    "strength_ratio_test",
    "intercept_ratio_test",
    "reach_range",
    "curvature_lr_test",
    "quadratic_wls",
    "curvature_power_bound",
    "detectable_quadratic",
    "bic_gaussian",
    "aic_gaussian",
]


@dataclass
class EffectResult:
    """Outcome of one check.

    Attributes
    ----------
    effect : str
        A name in :data:`~.catalogue.CATALOGUE`.
    detected : bool or None
        True found, False tested and not found, None not testable.
    evidence : dict
        Statistics (test statistic, p-value, information criteria, effect size, fitted values).
    reason : str
        Why it was (not) detected, or why it cannot be tested.
    where : str
        The data it concerns (specimens, groups, confinements).
    """

    effect: str
    detected: bool | None
    evidence: dict[str, Any] = field(default_factory=dict)
    reason: str = ""
    where: str = ""

    @property
    def testable(self) -> bool:
        return self.detected is not None

    def as_dict(self) -> dict[str, Any]:
        return jsonable(asdict(self))


# --------------------------------------------------------------------------------------------
# information criteria (Gaussian residuals; k counts the noise variance too)
# --------------------------------------------------------------------------------------------
def bic_gaussian(rss: float, n: int, k: int) -> float:
    """BIC = n ln(RSS/n) + k ln n (constant dropped; ``k`` includes the noise variance)."""
    return n * math.log(max(rss, 1e-300) / n) + k * math.log(n)


def aic_gaussian(rss: float, n: int, k: int) -> float:
    """AIC = n ln(RSS/n) + 2k (constant dropped)."""
    return n * math.log(max(rss, 1e-300) / n) + 2 * k


def _nested_f(rss0: float, k0: int, rss1: float, k1: int, n: int) -> tuple[float, float]:
    """F statistic and p-value of a nested pair (k = number of mean parameters)."""
    dk = k1 - k0
    dfd = n - k1
    if dk <= 0 or dfd <= 0:
        return math.nan, math.nan
    if rss1 <= 0:
        return math.inf, 0.0
    f = max((rss0 - rss1) / dk, 0.0) / (rss1 / dfd)
    return float(f), float(stats.f.sf(f, dk, dfd))


# --------------------------------------------------------------------------------------------
# crack closure
# --------------------------------------------------------------------------------------------
def closure_law(sigma, compliance, eps0, eps_c, sigma_c):
    """Exponential closure law: ``eps = eps0 + compliance*sigma + eps_c (1 - exp(-sigma/sigma_c))``.

    ``compliance`` is 1/E [1/MPa] and ``sigma_c`` [MPa] the closure stress scale; 95 % of the
    closure strain ``eps_c`` is reached at ``sigma_c ln 20`` (= sigma_cc, notes §3.5).
    """
    sigma = np.asarray(sigma, dtype=float)
    return eps0 + compliance * sigma + eps_c * (1.0 - np.exp(-sigma / sigma_c))


def pre_peak_part(strain, stress, upto: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The loading part of a curve up to ``upto`` of its peak (points before the peak only)."""
    eps = np.asarray(strain, dtype=float)
    sig = np.asarray(stress, dtype=float)
    k = int(np.argmax(sig))
    eps, sig = eps[: k + 1], sig[: k + 1]
    keep = sig <= upto * sig[-1]
    return eps[keep], sig[keep]


def fit_closure(sigma, y) -> dict[str, float]:
    """Fit ``y(sigma)`` by a straight line and by :func:`closure_law`; the nested statistics.

    Returns
    -------
    dict
        ``n``, ``rss_linear``, ``rss_closure``, ``F`` (df 2, n-4), ``p_value``,
        ``delta_bic`` (BIC linear - BIC closure; > 0 favours the toe), ``delta_aic``,
        ``eps_c``, ``sigma_c_mpa``, ``sigma_cc_mpa`` (95 % closure), ``compliance_per_mpa``,
        ``young_gpa`` (1/compliance of the closure fit), ``lr_stat`` and ``lr_p_value``.
    """
    s = np.asarray(sigma, dtype=float)
    y = np.asarray(y, dtype=float)
    n = s.size
    A = np.column_stack([np.ones(n), s])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    rss0 = float(np.sum((y - A @ coef) ** 2))
    smax = float(max(np.max(s), 1e-9))
    yspan = float(max(np.ptp(y), 1e-12))
    best = None
    # profile over sigma_c on a grid, then polish: for fixed sigma_c the model is linear
    # in (eps0, compliance, eps_c) with eps_c >= 0
    for sc in np.geomspace(smax * 2e-3, smax * 2.0, 40):
        B = np.column_stack([np.ones(n), s, 1.0 - np.exp(-s / sc)])
        c, *_ = np.linalg.lstsq(B, y, rcond=None)
        if c[2] < 0:
            c = np.array([coef[0], coef[1], 0.0])
        r = float(np.sum((y - B @ c) ** 2))
        if best is None or r < best[0]:
            best = (r, sc, c)
    r0, sc0, c0 = best
    lo = [-np.inf, -np.inf, 0.0, smax * 1e-3]
    hi = [np.inf, np.inf, np.inf, smax * 5.0]
    x0 = [c0[0], c0[1], max(c0[2], 0.0), sc0]
    x0 = [min(max(v, l + 1e-15 if np.isfinite(l) else v), h) for v, l, h in zip(x0, lo, hi)]
    try:
        res = optimize.least_squares(
            lambda p: closure_law(s, p[1], p[0], p[2], p[3]) - y, x0=x0, bounds=(lo, hi),
            x_scale=[yspan, yspan / smax, yspan, smax], method="trf")
        p = res.x
        r1 = float(np.sum(res.fun ** 2))
        if r1 > r0:
            p, r1 = np.array([c0[0], c0[1], max(c0[2], 0.0), sc0]), r0
    except (ValueError, np.linalg.LinAlgError):  # pragma: no cover - defensive
        p, r1 = np.array([c0[0], c0[1], max(c0[2], 0.0), sc0]), r0
    r1 = min(r1, rss0)
    f, pv = _nested_f(rss0, 2, r1, 4, n)
    # strain the toe adds relative to the closure fit's final tangent (the "constant offset"
    # the residual decays to, notes §2.9): eps_c (1 - (1 + x) e^-x), x = sigma_max / sigma_c
    x = smax / p[3]
    toe = float(p[2] * (1.0 - (1.0 + x) * math.exp(-x)))
    lr = n * math.log(max(rss0, 1e-300) / max(r1, 1e-300))
    return {
        "n": int(n),
        "rss_linear": rss0, "rss_closure": r1,
        "F": f, "df": [2, n - 4], "p_value": pv,
        "lr_stat": float(lr), "lr_p_value": float(stats.chi2.sf(lr, 2)),
        "delta_bic": bic_gaussian(rss0, n, 3) - bic_gaussian(r1, n, 5),
        "delta_aic": aic_gaussian(rss0, n, 3) - aic_gaussian(r1, n, 5),
        "eps_c": float(p[2]), "sigma_c_mpa": float(p[3]),
        "sigma_cc_mpa": float(p[3] * math.log(20.0)),
        "compliance_per_mpa": float(p[1]),
        "young_gpa": float(1e-3 / p[1]) if p[1] > 0 else math.nan,
        "noise_sd": float(math.sqrt(r1 / max(n - 4, 1))),
        "toe_strain": toe,
    }


def mean_curve(curves: Sequence[tuple[np.ndarray, np.ndarray]], n: int = 200
               ) -> tuple[np.ndarray, np.ndarray]:
    """Representative pre-peak curve of several simulated seeds.

    Each seed's loading branch is brought to the mean peak by the exact strength scaling
    (stress and strain times ``mean_peak / peak``) and the strains are averaged at common
    stresses from 0 to the mean peak.
    """
    peaks = [float(np.max(s)) for _, s in curves]
    mp = float(np.mean(peaks))
    grid = np.linspace(0.0, mp, n)
    acc = []
    for (e, s), pk in zip(curves, peaks):
        e, s = pre_peak_part(np.asarray(e, float) * mp / pk, np.asarray(s, float) * mp / pk, 1.0)
        env = np.maximum.accumulate(s)
        uniq, idx = np.unique(env, return_index=True)
        acc.append(np.interp(grid, uniq, e[idx]))
    return np.mean(acc, axis=0), grid


def _secant_tangent_ratio(eps: np.ndarray, sig: np.ndarray, peak: float) -> float:
    """E_s50 / E_t50 (notes §4.1: 1 for a plain BPM, < 1 with a toe)."""
    half = 0.5 * peak
    if sig.size < 4 or sig.max() < 0.45 * peak:
        return math.nan
    e50 = float(np.interp(half, sig, eps)) if np.all(np.diff(sig) > 0) else float(
        eps[np.argmin(np.abs(sig - half))])
    band = (sig >= 0.3 * peak) & (sig <= 0.5 * peak)
    if band.sum() < 3 or e50 <= 0:
        return math.nan
    et = np.polyfit(eps[band], sig[band], 1)[0]
    return float((half / e50) / et) if et > 0 else math.nan


def crack_closure_test(strain, stress, sim_strain=None, sim_stress=None, *, upto: float = 0.5,
                       min_points: int = 10, min_low_points: int = 3, low_fraction: float = 0.15,
                       alpha: float = 0.01, min_delta_bic: float = 10.0,
                       min_toe_fraction: float = 0.05, where: str = "") -> EffectResult:
    """Concave-up toe in the measured pre-peak curve that the simulated one lacks.

    Parameters
    ----------
    strain, stress : array_like
        Measured curve (axial strain [-], axial stress [MPa]) in loading order.
    sim_strain, sim_stress : array_like, optional
        Simulated curve of the calibrated base model. With it the closure law is fitted to the
        residual ``eps_meas(sigma) - eps_sim(sigma)`` over the common stress range; without it
        to the measured curve alone (an absolute test: any toe counts).
    upto : float
        Part of the pre-peak curve used (fraction of the peak).
    min_points, min_low_points, low_fraction : int, int, float
        Testable only with at least ``min_points`` points up to ``upto`` of the peak and
        ``min_low_points`` below ``low_fraction`` of the peak (the toe lives there).
    alpha, min_delta_bic : float
        Detection needs p < alpha, Delta BIC >= min_delta_bic and eps_c > 0 ...
    min_toe_fraction : float
        ... and a toe of practical size: the strain the toe adds relative to the final tangent
        (``toe_strain``, see :func:`fit_closure`) at least this fraction of the strain span of
        the fitted part. Smooth noise-free simulated curves make any slight non-linearity
        "significant"; this floor keeps packing-to-packing differences in curve shape (up to
        ~3 % at tiny fidelity) from counting as a toe.

    Returns
    -------
    EffectResult
        Evidence: the fits of the measured curve (``measured``), of the simulated curve
        (``simulated``) and of the residual (``residual``, the decisive one when a simulation is
        given), ``eps_c`` (the toe strain the model lacks), E_s50/E_t50 for both curves.
    """
    eps, sig = pre_peak_part(strain, stress, upto)
    peak = float(np.max(np.asarray(stress, dtype=float)))
    n = eps.size
    n_low = int(np.sum(sig <= low_fraction * peak))
    ev: dict[str, Any] = {"n_points": int(n), "n_points_below_%g_peak" % low_fraction: n_low,
                          "upto_fraction_of_peak": upto, "alpha": alpha,
                          "min_delta_bic": min_delta_bic}
    if n < min_points:
        return EffectResult("crack_closure", None, ev,
                            f"only {n} curve points up to {upto:.0%} of the peak (need "
                            f">= {min_points}): a toe cannot be told from noise", where)
    if n_low < min_low_points:
        return EffectResult("crack_closure", None, ev,
                            f"only {n_low} points below {low_fraction:.0%} of the peak (need "
                            f">= {min_low_points}): the curve does not resolve the toe region",
                            where)
    ev["secant_over_tangent_measured"] = _secant_tangent_ratio(eps, sig, peak)
    meas = fit_closure(sig, eps)
    ev["measured"] = meas
    decisive = meas
    if sim_strain is not None and sim_stress is not None:
        speak = float(np.max(np.asarray(sim_stress, dtype=float)))
        se_fit, ss_fit = pre_peak_part(sim_strain, sim_stress, upto)
        if ss_fit.size >= min_points:
            ev["simulated"] = fit_closure(ss_fit, se_fit)
            ev["secant_over_tangent_simulated"] = _secant_tangent_ratio(se_fit, ss_fit, speak)
        # the simulated curve after the exact strength scaling to the measured peak (stress and
        # strain scale together, E is kept); a remaining modulus mismatch is absorbed by the
        # straight part of the residual model
        scale = peak / speak
        se, ss = pre_peak_part(np.asarray(sim_strain, float) * scale,
                               np.asarray(sim_stress, float) * scale, 1.0)
        ev["simulated_peak_scale"] = scale
        order_s = np.maximum.accumulate(ss)
        uniq, idx = np.unique(order_s, return_index=True)
        se_u = se[idx]
        common = (sig >= uniq[0]) & (sig <= min(uniq[-1], upto * peak))
        ev["n_points_common"] = int(common.sum())
        if common.sum() < min_points or np.sum(sig[common] <= low_fraction * peak) < min_low_points:
            return EffectResult("crack_closure", None, ev,
                                "the simulated curve covers too little of the measured stress "
                                f"range (common points {int(common.sum())})", where)
        resid = eps[common] - np.interp(sig[common], uniq, se_u)
        decisive = fit_closure(sig[common], resid)
        ev["residual"] = decisive
        ev["residual_strain"] = resid.tolist()
        ev["residual_stress_mpa"] = sig[common].tolist()
    span = float(np.max(eps) - np.min(eps))
    ev["toe_strain"] = decisive["toe_strain"]
    ev["toe_fraction"] = decisive["toe_strain"] / span if span > 0 else math.nan
    ev["min_toe_fraction"] = min_toe_fraction
    ev["eps_c"] = decisive["eps_c"]
    ev["sigma_cc_mpa"] = decisive["sigma_cc_mpa"]
    ev["F"], ev["p_value"], ev["delta_bic"] = decisive["F"], decisive["p_value"], decisive["delta_bic"]
    ev["effect_size"] = {"eps_c": decisive["eps_c"],
                         "eps_c_over_noise": decisive["eps_c"] / max(decisive["noise_sd"], 1e-300)}
    ev["criteria_met"] = bool(decisive["delta_bic"] >= min_delta_bic and decisive["eps_c"] > 0
                              and ev["toe_fraction"] >= min_toe_fraction)
    hit = decisive["p_value"] < alpha and ev["criteria_met"]
    basis = "residual measured - simulated" if "residual" in ev else "measured curve"
    if hit:
        reason = (f"concave-up toe: closure law beats a straight line on the {basis} "
                  f"(F = {decisive['F']:.3g}, p = {decisive['p_value']:.2g}, "
                  f"Delta BIC = {decisive['delta_bic']:.1f}); eps_c = {decisive['eps_c']:.3g} "
                  f"(toe {100 * ev['toe_fraction']:.1f} % of the strain span), "
                  f"sigma_cc = {decisive['sigma_cc_mpa']:.3g} MPa")
    else:
        reason = (f"no toe beyond noise on the {basis} (p = {decisive['p_value']:.2g}, "
                  f"Delta BIC = {decisive['delta_bic']:.1f}, toe {100 * ev['toe_fraction']:.1f} % "
                  f"of the strain span, floor {100 * min_toe_fraction:.0f} %)")
    return EffectResult("crack_closure", bool(hit), ev, reason, where)


# --------------------------------------------------------------------------------------------
# envelope curvature
# --------------------------------------------------------------------------------------------
def _ols_pair(x: np.ndarray, y: np.ndarray) -> dict[str, Any]:
    """Straight line vs quadratic in x (statsmodels compare_f_test)."""
    import statsmodels.api as sm

    X1 = sm.add_constant(np.column_stack([x]))
    X2 = sm.add_constant(np.column_stack([x, x ** 2]))
    m1 = sm.OLS(y, X1).fit()
    m2 = sm.OLS(y, X2).fit()
    f, p, _ = m2.compare_f_test(m1)
    lr, lrp, _ = m2.compare_lr_test(m1)
    return {"F": float(f), "p_value": float(p), "df": [1, int(m2.df_resid)],
            "lr_stat": float(lr), "lr_p_value": float(lrp),
            "quadratic_coef": float(m2.params[2]), "quadratic_t": float(m2.tvalues[2]),
            "linear_coefs": [float(v) for v in m1.params],
            "delta_bic": float(m1.bic - m2.bic), "delta_aic": float(m1.aic - m2.aic),
            "rss_linear": float(m1.ssr), "rss_quadratic": float(m2.ssr),
            "residuals_linear": m1.resid.tolist()}


def quadratic_wls(x: np.ndarray, y: np.ndarray, var: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted least squares of ``y`` on ``1, x, x^2`` with known variances ``var``: the
    coefficients, their covariance and the residuals."""
    X = np.column_stack([np.ones(x.size), x, x ** 2])
    XtW = X.T * (1.0 / var)
    cov = np.linalg.inv(XtW @ X)
    beta = cov @ (XtW @ y)
    return beta, cov, y - X @ beta


def curvature_power_bound(levels, residual_mpa, variance_mpa2, alpha: float) -> float:
    """Upper bound on the power of any level-``alpha`` test of "the residual envelope is a
    straight line in sigma3" against one known residual ``residual_mpa`` (level means of
    measured - simulated at ``levels`` [MPa], variances ``variance_mpa2`` [MPa^2] known).

    With Gaussian level means and known variances the most powerful test of the line against
    that one alternative is the likelihood-ratio (Neyman–Pearson) test on the component of the
    residual orthogonal to ``1, sigma3`` in the metric ``W = diag(1/v)`` (Lehmann & Romano 2005,
    *Testing Statistical Hypotheses*, §3.2 and §6.4): power ``Phi(||P_perp d||_W - z_{1-alpha})``.
    A test that estimates the variances, or does not know the shape of the alternative, has less.
    """
    x = np.asarray(levels, float)
    d = np.asarray(residual_mpa, float)
    w = 1.0 / np.asarray(variance_mpa2, float)
    X = np.column_stack([np.ones(x.size), x])
    XtW = X.T * w
    perp = d - X @ np.linalg.solve(XtW @ X, XtW @ d)
    return float(stats.norm.cdf(math.sqrt(float(np.sum(w * perp ** 2))) - stats.norm.ppf(1 - alpha)))


def detectable_quadratic(se: float, df: float, alpha: float, power: float = 0.8) -> float:
    """The smallest |quadratic term| [1/MPa] a one-sided t test with standard error ``se`` and
    ``df`` degrees of freedom finds with probability ``power`` at level ``alpha``:
    ``(t_{1-alpha, df} + t_{power, df}) se`` (the t-test sample-size approximation; Chow, Shao &
    Wang 2008, *Sample Size Calculations in Clinical Research*, §3.1)."""
    return float((stats.t.ppf(1 - alpha, df) + stats.t.ppf(power, df)) * se)


def _default_sigma_ci(s3: np.ndarray, s1: np.ndarray, levels: np.ndarray) -> float:
    """The envelope tests' sigma_ci [MPa]: the mean UCS peak if there is one, else the
    Mohr–Coulomb intercept (NaN below two confinements)."""
    if levels.size and levels[0] == 0:
        return float(np.mean(s1[s3 == 0]))
    return float(np.polyfit(s3, s1, 1)[1]) if levels.size >= 2 else math.nan


def curvature_lr_test(sigma3, sigma1, sim_sigma3, sim_sigma1, *, min_df: int = 3
                      ) -> dict[str, Any] | None:
    """Concavity of the residual envelope with the simulation's own variance (weighted LR test).

    At each confinement level ``i`` shared by both sides, the residual of the means
    ``d_i = mean(sigma1_meas) - mean(sigma1_sim)`` has variance
    ``v_i = s_m^2 ybar_i^2 / n_i + s_s^2 zbar_i^2 / m_i``, with ``s_m`` and ``s_s`` the pooled
    within-level relative (CoV) spreads of the measured replicates and of the simulated seeds
    (pure error: Draper & Smith 1998, *Applied Regression Analysis*, §2.1). ``d`` is fitted by
    weighted least squares on ``1, sigma3, sigma3^2``; with the variances known, the likelihood
    ratio of "quadratic" against "line" is ``t^2`` with ``t = c / se(c)`` of the quadratic term
    ``c``. The estimated variances make ``t`` a Student t with the Welch–Satterthwaite degrees of
    freedom of ``v`` (Satterthwaite 1946). One-sided p-value for a concave residual (``c < 0``).
    The weighted lack of fit of the quadratic (chi-square, ``levels - 3`` df) is reported, not
    used: a Hoek–Brown residual is not a parabola, and inflating ``se`` by it (a quasi-likelihood
    dispersion) took the p-value of the closed-form programme data set from 1e-9 to 0.04. What
    it would guard against, level-to-level scatter beyond the replicate spread, is measured on
    null data in ``validation/diagnosis/power.md``.

    Returns None when either side has fewer than ``min_df`` pure-error degrees of freedom or
    fewer than 4 shared levels.
    """
    s3 = np.asarray(sigma3, float)
    s1 = np.asarray(sigma1, float)
    t3 = np.asarray(sim_sigma3, float)
    t1 = np.asarray(sim_sigma1, float)
    levels = np.array([v for v in np.unique(s3) if np.any(t3 == v)])
    if levels.size < 4:
        return None

    def pooled(x3, x1):
        ss, df, n, mean = 0.0, 0, [], []
        for v in levels:
            y = x1[x3 == v]
            n.append(y.size)
            mean.append(float(y.mean()))
            if y.size >= 2:
                ss += float(np.sum((y / y.mean() - 1.0) ** 2))
                df += y.size - 1
        return (ss / df if df else math.nan), df, np.asarray(n, float), np.asarray(mean)

    vm, dfm, nm, ym = pooled(s3, s1)
    vs, dfs, ns, zs = pooled(t3, t1)
    if dfm < min_df or dfs < min_df:
        return None
    a = vm * ym ** 2 / nm
    b = vs * zs ** 2 / ns
    v = a + b
    beta, cov, r = quadratic_wls(levels, ym - zs, v)
    lof_df = levels.size - 3
    chi2 = float(np.sum((1.0 / v) * r ** 2))
    df_ws = float(np.sum(v) ** 2 / (np.sum(a) ** 2 / dfm + np.sum(b) ** 2 / dfs))
    se = math.sqrt(cov[2, 2])
    t = float(beta[2] / se)
    p = float(stats.t.cdf(t, df_ws))
    return {"t": t, "df": df_ws, "p_value": p, "lr_stat": t ** 2, "quadratic_coef": float(beta[2]),
            "quadratic_se": se, "lack_of_fit_chi2": chi2, "lack_of_fit_df": lof_df,
            "lack_of_fit_p_value": float(stats.chi2.sf(chi2, lof_df)) if lof_df > 0 else None,
            "cov_measured": math.sqrt(vm), "cov_simulated": math.sqrt(vs),
            "df_measured": dfm, "df_simulated": dfs, "levels_mpa": levels.tolist(),
            "one_sided": "concave (quadratic term < 0)"}


def envelope_curvature_test(sigma3, sigma1, sim_sigma3=None, sim_sigma1=None, *,
                            sigma_ci_mpa: float | None = None, min_confinements: int = 3,
                            min_range_fraction: float = 0.3, alpha: float = 0.01,
                            where: str = "") -> EffectResult:
    """Measured peaks bend away from the straight Mohr–Coulomb line; misfit grows with sigma3.

    Parameters
    ----------
    sigma3, sigma1 : array_like
        Measured peaks (replicates kept apart), MPa; a UCS peak has sigma3 = 0.
    sim_sigma3, sim_sigma1 : array_like, optional
        Simulated peaks (per seed) of the calibrated base model. With them the decisive test is
        on the residual ``sigma1_meas - mean sim sigma1 at that sigma3`` (straight vs concave
        quadratic), so curvature the model shares is not counted.
    sigma_ci_mpa : float, optional
        UCS used for the range condition; by default the mean measured peak at the lowest
        confinement if that is 0, else the Mohr–Coulomb intercept.
    min_confinements, min_range_fraction : int, float
        Testable only with >= ``min_confinements`` distinct sigma3 values, more points than 3
        (quadratic + variance) and ``sigma3_max >= min_range_fraction * sigma_ci`` (notes
        §3.6: curvature is only detectable when sigma3 reaches about 0.3–0.4 sigma_ci).
    alpha : float
        Detection needs the quadratic term negative with p < alpha.
    """
    from rocklab.mechanics import hoek_brown_fit, mohr_coulomb_fit

    s3 = np.asarray(sigma3, dtype=float)
    s1 = np.asarray(sigma1, dtype=float)
    levels = np.unique(s3)
    ev: dict[str, Any] = {"n_points": int(s3.size), "confinements_mpa": levels.tolist(),
                          "alpha": alpha}
    if levels.size < min_confinements:
        return EffectResult("envelope_curvature", None, ev,
                            f"peaks at {levels.size} distinct confinement(s) (need >= "
                            f"{min_confinements} to tell a curve from a line)", where)
    if s3.size < 5:
        return EffectResult("envelope_curvature", None, ev,
                            f"only {s3.size} peaks: a quadratic with its noise variance needs "
                            ">= 5 for a nested F test with usable power", where)
    if sigma_ci_mpa is None:
        sigma_ci_mpa = _default_sigma_ci(s3, s1, levels)
    ratio = float(levels[-1] / sigma_ci_mpa) if sigma_ci_mpa > 0 else math.nan
    ev["sigma_ci_mpa"] = sigma_ci_mpa
    ev["sigma3_max_over_sigma_ci"] = ratio
    if not (ratio >= min_range_fraction):
        return EffectResult("envelope_curvature", None, ev,
                            f"confinement range too small: sigma3_max = {levels[-1]:g} MPa is "
                            f"{ratio:.2f} sigma_ci (need >= {min_range_fraction:g} sigma_ci); "
                            "Hoek–Brown and Mohr–Coulomb cannot be told apart — add tests at "
                            f"sigma3 ~ {0.4 * sigma_ci_mpa:.0f} MPa", where)
    meas = _ols_pair(s3, s1)
    ev["measured"] = {k: v for k, v in meas.items() if k != "residuals_linear"}
    try:
        mc = mohr_coulomb_fit(s3, s1)
        hb = hoek_brown_fit(s3, s1)
        n = s3.size
        rss_mc = float(np.sum(np.square(mc["residuals_mpa"])))
        rss_hb = float(np.sum(np.square(hb["residuals_mpa"])))
        ev["mohr_coulomb"] = {k: mc[k] for k in ("slope_k", "intercept_mpa", "friction_angle_deg",
                                                  "cohesion_mpa", "rms_residual_mpa")}
        ev["hoek_brown"] = {k: hb[k] for k in ("sigma_ci_mpa", "m_i", "rms_residual_mpa")}
        ev["delta_bic_hb_vs_mc"] = bic_gaussian(rss_mc, n, 3) - bic_gaussian(rss_hb, n, 3)
    except (ValueError, RuntimeError):  # pragma: no cover - defensive
        pass
    decisive = meas
    basis = "measured peaks"
    if sim_sigma3 is not None and sim_sigma1 is not None:
        t3 = np.asarray(sim_sigma3, dtype=float)
        t1 = np.asarray(sim_sigma1, dtype=float)
        sim_levels = np.unique(t3)
        means = np.array([t1[t3 == v].mean() for v in sim_levels])
        if not np.all(np.isin(levels, sim_levels)):
            if sim_levels.size >= 2:
                sim_at = np.polyval(np.polyfit(t3, t1, 1), s3)
            else:
                return EffectResult("envelope_curvature", None, ev,
                                    "the simulation has no peaks at the measured confinements",
                                    where)
        else:
            sim_at = means[np.searchsorted(sim_levels, s3)]
        resid = s1 - sim_at
        rp = _ols_pair(s3, resid)
        ev["residual"] = {k: v for k, v in rp.items() if k != "residuals_linear"}
        ev["residual_mpa"] = resid.tolist()
        # Dang's symptom: |misfit of the model's straight line| grows with sigma3
        line = np.polyfit(t3, t1, 1)
        ev["simulated_line"] = {"slope_k": float(line[0]), "intercept_mpa": float(line[1])}
        sim_q = _ols_pair(t3, t1) if sim_levels.size >= 3 and t3.size >= 5 else None
        if sim_q is not None:
            ev["simulated"] = {k: v for k, v in sim_q.items() if k != "residuals_linear"}
        abs_res = np.abs(resid)
        rho, prho = stats.spearmanr(s3, abs_res) if np.ptp(abs_res) > 0 else (math.nan, math.nan)
        ev["spearman_abs_residual_vs_sigma3"] = {"rho": float(rho), "p_value": float(prho)}
        decisive = rp
        basis = "residual measured - simulated"
        gls = curvature_lr_test(s3, s1, t3, t1)
        if gls is not None:
            ev["likelihood_ratio"] = gls
            decisive = dict(rp, p_value=gls["p_value"], quadratic_coef=gls["quadratic_coef"],
                            F=gls["t"] ** 2)
            basis = ("level means of the residual measured - simulated, weighted by the measured "
                     "and the simulated replicate variances")
    # the hypothesis is directional (a concave residual): one-sided p of the quadratic term
    if "likelihood_ratio" not in ev:
        p2 = decisive["p_value"]
        decisive = dict(decisive, p_value=float(p2 / 2 if decisive["quadratic_coef"] < 0
                                                else 1 - p2 / 2))
        ev["p_value_two_sided"] = p2
    ev["F"], ev["p_value"], ev["delta_bic"] = decisive["F"], decisive["p_value"], decisive["delta_bic"]
    # effect size: the quadratic term times the range squared, relative to sigma_ci
    span = float(levels[-1] - levels[0])
    ev["effect_size"] = {"curvature_drop_mpa": decisive["quadratic_coef"] * span ** 2 / 4.0,
                         "curvature_drop_over_sigma_ci":
                             decisive["quadratic_coef"] * span ** 2 / 4.0 / sigma_ci_mpa}
    ev["criteria_met"] = bool(decisive["quadratic_coef"] < 0)
    if "likelihood_ratio" in ev:
        # what these data could find: a "not found" is only as strong as this (issue 14 item 4)
        lr = ev["likelihood_ratio"]
        q = detectable_quadratic(lr["quadratic_se"], lr["df"], alpha)
        ev["detectable"] = {"power": 0.8, "alpha": alpha, "quadratic_coef": -q,
                            "curvature_drop_mpa": -q * span ** 2 / 4.0,
                            "curvature_drop_over_sigma_ci": -q * span ** 2 / 4.0 / sigma_ci_mpa,
                            "note": "at the check's own alpha; after Holm across k checks the "
                                    "first step tests at alpha/k, so the real threshold is higher"}
    hit = decisive["p_value"] < alpha and ev["criteria_met"]
    if hit:
        reason = (f"concave envelope: quadratic in sigma3 beats the straight line on the {basis} "
                  f"(F = {decisive['F']:.3g}, p = {decisive['p_value']:.2g}, Delta BIC = "
                  f"{decisive['delta_bic']:.1f}, quadratic term {decisive['quadratic_coef']:.3g} "
                  "1/MPa)")
    else:
        reason = (f"no curvature beyond scatter on the {basis} (p = {decisive['p_value']:.2g}, "
                  f"quadratic term {decisive['quadratic_coef']:.3g} 1/MPa)")
    return EffectResult("envelope_curvature", bool(hit), ev, reason, where)


def envelope_convexity_test(sigma3, sigma1, sim_sigma3, sim_sigma1, *,
                            sigma_ci_mpa: float | None = None, min_range_fraction: float = 0.3,
                            alpha: float = 0.01, where: str = "") -> EffectResult:
    """Measured peaks rise faster with confinement than the model's: a convex residual.

    The mirror of :func:`envelope_curvature_test` on the same statistic: the weighted
    likelihood-ratio test of :func:`curvature_lr_test` on the level means of
    ``sigma1_meas - sigma1_sim`` (measured replicate and simulated seed variances), one-sided
    for a convex residual (quadratic term > 0). A slope difference alone (a friction angle the
    base material misses, which a calibration of phi_bar and mu can reach) is linear in sigma3
    and does not count; what counts is confined strength gained faster and faster with
    sigma3, which rotation resistance gives interlocked grains (Iwashita & Oda 1998, rolling
    resistance; in rocklab's engine data measured in ``validation/diagnosis/interlock_tiny.json``
    and ``interlock_fast.jsonl``).

    Not testable without simulated peaks, with fewer than 4 confinement levels shared by both
    sides or fewer than 3 pure-error degrees of freedom on either, or when the confinement range
    is below ``min_range_fraction`` sigma_ci (as for curvature).
    """
    s3 = np.asarray(sigma3, dtype=float)
    s1 = np.asarray(sigma1, dtype=float)
    levels = np.unique(s3)
    ev: dict[str, Any] = {"n_points": int(s3.size), "confinements_mpa": levels.tolist(),
                          "alpha": alpha}
    if sim_sigma3 is None or sim_sigma1 is None or not np.size(sim_sigma3):
        return EffectResult("envelope_convexity", None, ev,
                            "no simulated peaks to compare the envelope's shape with", where)
    if sigma_ci_mpa is None:
        sigma_ci_mpa = _default_sigma_ci(s3, s1, levels)
    ratio = float(levels[-1] / sigma_ci_mpa) if levels.size and sigma_ci_mpa > 0 else math.nan
    ev["sigma_ci_mpa"], ev["sigma3_max_over_sigma_ci"] = sigma_ci_mpa, ratio
    if not (ratio >= min_range_fraction):
        return EffectResult("envelope_convexity", None, ev,
                            f"confinement range too small ({ratio:.2f} sigma_ci, need >= "
                            f"{min_range_fraction:g}): the envelope's shape cannot be told from "
                            "its slope", where)
    lr = curvature_lr_test(s3, s1, sim_sigma3, sim_sigma1)
    if lr is None:
        return EffectResult("envelope_convexity", None, ev,
                            "needs >= 4 confinement levels shared with the simulation and >= 3 "
                            "replicate degrees of freedom on each side", where)
    p = float(stats.t.sf(lr["t"], lr["df"]))
    ev["likelihood_ratio"] = dict(lr, one_sided="convex (quadratic term > 0)")
    ev["p_value"] = p
    ev["criteria_met"] = bool(lr["quadratic_coef"] > 0)
    span = float(levels[-1] - levels[0])
    ev["effect_size"] = {"convexity_rise_mpa": lr["quadratic_coef"] * span ** 2 / 4.0,
                         "convexity_rise_over_sigma_ci":
                             lr["quadratic_coef"] * span ** 2 / 4.0 / sigma_ci_mpa}
    hit = p < alpha and ev["criteria_met"]
    if hit:
        reason = (f"convex envelope residual: the measured peaks gain strength with confinement "
                  f"faster than the model's (t = {lr['t']:.2f}, p = {p:.2g}, quadratic term "
                  f"{lr['quadratic_coef']:.3g} 1/MPa)")
    else:
        reason = (f"no convex residual beyond scatter (t = {lr['t']:.2f}, p = {p:.2g})")
    return EffectResult("envelope_convexity", bool(hit), ev, reason, where)


# --------------------------------------------------------------------------------------------
# strength scatter
# --------------------------------------------------------------------------------------------
def _pooled_log_var(groups: Mapping[Any, Sequence[float]]) -> tuple[float, int, list[np.ndarray]]:
    ss = 0.0
    df = 0
    devs = []
    for vals in groups.values():
        v = np.log(np.asarray(vals, dtype=float))
        if v.size < 2:
            continue
        ss += float(np.sum((v - v.mean()) ** 2))
        df += v.size - 1
        devs.append(v - np.median(v))
    return (ss / df if df else math.nan), df, devs


def strength_scatter_test(measured: Mapping[Any, Sequence[float]],
                          simulated: Mapping[Any, Sequence[float]], *, min_replicates: int = 3,
                          min_df: int = 4, alpha: float = 0.01, min_cov_ratio: float = 1.25,
                          where: str = "") -> EffectResult:
    """Replicate spread larger than the model's seed-to-seed spread.

    Parameters
    ----------
    measured, simulated : mapping
        Group key (e.g. ``("ucs", 0.0)``) -> strengths (peak sigma1 or TS, > 0). Groups present
        in both with >= ``min_replicates`` values each are compared.
    min_df : int
        Pooled degrees of freedom needed on each side.
    alpha, min_cov_ratio : float
        Detection: one-sided F test of pooled log variances p < alpha and CoV ratio >=
        ``min_cov_ratio``.
    """
    keys = [k for k in measured if k in simulated
            and len(measured[k]) >= min_replicates and len(simulated[k]) >= min_replicates]
    ev: dict[str, Any] = {"groups": [str(k) for k in keys], "alpha": alpha,
                          "min_replicates": min_replicates}
    if not keys:
        sizes = {str(k): len(v) for k, v in measured.items()}
        return EffectResult("strength_scatter", None, ev,
                            f"no replicate group with >= {min_replicates} measured values and as "
                            f"many simulated seeds (measured group sizes: {sizes}): replicate "
                            "spread cannot be estimated", where)
    m = {k: measured[k] for k in keys}
    s = {k: simulated[k] for k in keys}
    vm, dfm, devm = _pooled_log_var(m)
    vs, dfs, devs = _pooled_log_var(s)
    ev.update(df_measured=dfm, df_simulated=dfs)
    if dfm < min_df or dfs < min_df:
        return EffectResult("strength_scatter", None, ev,
                            f"too few replicates: pooled df measured {dfm}, simulated {dfs} (need "
                            f">= {min_df} each)", where)
    per_group = {}
    for k in keys:
        a = np.asarray(m[k], float)
        b = np.asarray(s[k], float)
        per_group[str(k)] = {"n_measured": int(a.size), "n_simulated": int(b.size),
                             "cov_measured": float(a.std(ddof=1) / a.mean()),
                             "cov_simulated": float(b.std(ddof=1) / b.mean()),
                             "mean_measured": float(a.mean()), "mean_simulated": float(b.mean())}
    ev["per_group"] = per_group
    F = vm / vs if vs > 0 else math.inf
    p = float(stats.f.sf(F, dfm, dfs)) if math.isfinite(F) else 0.0
    dm = np.concatenate(devm)
    ds = np.concatenate(devs)
    lev = stats.levene(dm, ds, center="median")
    bart = stats.bartlett(dm, ds)
    ratio = math.sqrt(vm / vs) if vs > 0 else math.inf
    ev.update(F=float(F), p_value=p, log_sd_measured=math.sqrt(vm), log_sd_simulated=math.sqrt(vs),
              cov_ratio=ratio, levene={"W": float(lev.statistic), "p_value": float(lev.pvalue)},
              bartlett={"T": float(bart.statistic), "p_value": float(bart.pvalue)},
              effect_size={"cov_ratio": ratio, "cov_measured": math.sqrt(vm),
                           "cov_simulated": math.sqrt(vs)})
    # a CI on the ratio of standard deviations from the F distribution
    lo_f = F / stats.f.ppf(0.975, dfm, dfs)
    hi_f = F / stats.f.ppf(0.025, dfm, dfs)
    ev["cov_ratio_ci95"] = [math.sqrt(lo_f), math.sqrt(hi_f)]
    ev["criteria_met"] = bool(ratio >= min_cov_ratio)
    hit = p < alpha and ev["criteria_met"]
    if hit:
        reason = (f"replicate spread (CoV {math.sqrt(vm):.3f}) exceeds the model's seed spread "
                  f"(CoV {math.sqrt(vs):.3f}): F({dfm}, {dfs}) = {F:.3g}, p = {p:.2g}")
    else:
        reason = (f"replicate spread (CoV {math.sqrt(vm):.3f}) is within the model's seed spread "
                  f"(CoV {math.sqrt(vs):.3f}): F = {F:.3g}, p = {p:.2g}")
    return EffectResult("strength_scatter", bool(hit), ev, reason, where)


# --------------------------------------------------------------------------------------------
# strength ratio / friction angle reachability
# --------------------------------------------------------------------------------------------
def reach_range(design_range: Sequence[float] | None, simulated=None) -> tuple[float, float] | None:
    """What a model family reaches: ``design_range`` (lo, hi) widened to the mean of the
    ``simulated`` values (what the diagnosed material itself reached); None when neither is
    known. Single seeds of small specimens scatter too much to count, so the mean does."""
    sim = np.atleast_1d(np.asarray(simulated if simulated is not None else [], float))
    sim = sim[np.isfinite(sim)]
    if design_range is None and not sim.size:
        return None
    lo, hi = map(float, design_range) if design_range is not None else (math.inf, -math.inf)
    if sim.size:
        m = float(np.mean(sim))
        lo, hi = min(lo, m), max(hi, m)
    return lo, hi


def _outside(value: float, reach: tuple[float, float], margin: float) -> dict[str, Any]:
    """``value`` against ``reach`` widened by ``margin`` (relative) on both sides."""
    lo, hi = reach
    lo_m, hi_m = lo * (1 - margin), hi * (1 + margin)
    outside = value > hi_m or value < lo_m
    return {"value": float(value), "reachable_range": [lo, hi], "range_with_margin": [lo_m, hi_m],
            "outside": bool(outside), "direction": ("above" if value > hi_m else "below")
            if outside else None, "edge": hi_m if value > hi_m else lo_m}


def strength_ratio_test(ucs_mpa, tensile_mpa, *, friction_angle_deg: float | None = None,
                        design_ratio_range: Sequence[float] | None = None,
                        design_friction_range: Sequence[float] | None = None,
                        simulated_ratio=None, simulated_friction_deg=None, margin: float = 0.1,
                        alpha: float = 0.01, where: str = "",
                        design_source: str = "given") -> EffectResult:
    """UCS/TS or friction angle outside what the model family reaches at any calibration.

    Parameters
    ----------
    ucs_mpa, tensile_mpa : float or array_like
        Measured UCS and tensile strength [MPa]; arrays are replicates (then a one-sided t test
        of ``log(UCS/TS)`` against the edge of the range gives a p-value; with summary values
        the comparison is deterministic and no p-value exists).
    friction_angle_deg : float, optional
        Measured friction angle [deg].
    design_ratio_range, design_friction_range : (lo, hi), optional
        Range the model family produced: rocklab's measured reach table of the family
        (:func:`rocklab.analysis.calibration.family_design`, via
        :func:`rocklab.analysis.diagnosis.checks.family_reach`); None when no table is
        evidence (another specimen genesis, or none measured): then only the simulation decides.
    simulated_ratio, simulated_friction_deg : float or array_like, optional
        Values of the calibrated simulation (per seed); their mean widens the reachable range
        (:func:`reach_range`) and is reported beside the measured value.
    margin : float
        Relative widening of the range (as in :func:`rocklab.analysis.calibration.reachability`).
    design_source : str
        Where the design ranges come from (recorded as ``evidence["design"]``).
    """
    ev: dict[str, Any] = {"margin": margin, "alpha": alpha, "design": design_source}
    u = np.atleast_1d(np.asarray(ucs_mpa if ucs_mpa is not None else [], dtype=float))
    t = np.atleast_1d(np.asarray(tensile_mpa if tensile_mpa is not None else [], dtype=float))
    parts, found, unknown = [], [], []
    not_significant = False  # a part outside the reach, but its test not significant
    deterministic: list[str] = []  # parts found without a p-value (summary values, theta)
    ev["deterministic_finding"] = deterministic
    directions: list[str] = []  # of each part found: measured above or below the reach
    ev["outside_directions"] = directions
    if u.size and t.size:
        ratio = float(np.mean(u) / np.mean(t))
        reach = reach_range(design_ratio_range, simulated_ratio)
        if simulated_ratio is not None:
            ev["simulated_ucs_over_ts"] = float(np.mean(np.atleast_1d(simulated_ratio)))
        if reach is None:
            unknown.append("UCS/TS")
        else:
            rev = _outside(ratio, reach, margin)
            rev.update(n_ucs=int(u.size), n_ts=int(t.size))
            rev["effect_size_log_ratio_to_edge"] = (math.log(ratio / rev["edge"])
                                                    if rev["outside"] else 0.0)
            sig = _ratio_t_test(u, t, rev, alpha, ev)
            ev["ucs_over_ts"] = rev
            lo, hi = reach
            if rev["outside"] and rev["p_value"] is None:
                deterministic.append("UCS/TS")
            if rev["outside"] and sig:
                directions.append(rev["direction"])
                found.append(f"UCS/TS = {ratio:.3g} outside the reachable {lo:.3g}–{hi:.3g} "
                             f"(±{margin:.0%})")
            if rev["outside"] and not sig:
                not_significant = True
                parts.append(f"UCS/TS {ratio:.3g} {rev['direction']} the reachable "
                             f"{lo:.3g}–{hi:.3g} (±{margin:.0%}) but not significantly "
                             f"(one-sided t test of log(UCS/TS), p {rev['p_value']:.2g})")
            else:
                parts.append(f"UCS/TS {ratio:.3g} vs {lo:.3g}–{hi:.3g}")
    if friction_angle_deg is not None and math.isfinite(friction_angle_deg):
        reach = reach_range(design_friction_range, simulated_friction_deg)
        sf = np.atleast_1d(np.asarray(simulated_friction_deg if simulated_friction_deg is not None
                                      else [], float))
        if np.isfinite(sf).any():
            ev["simulated_friction_angle_deg"] = float(np.mean(sf[np.isfinite(sf)]))
        if reach is None:
            unknown.append("friction angle")
        else:
            fev = _outside(friction_angle_deg, reach, margin)
            fev["effect_size_deg"] = float(friction_angle_deg - fev["edge"]) if fev["outside"] else 0.0
            ev["friction_angle"] = fev
            lo, hi = reach
            if fev["outside"]:
                directions.append(fev["direction"])
                deterministic.append("friction angle")
                found.append(f"friction angle {friction_angle_deg:.3g} deg outside the reachable "
                             f"{lo:.3g}–{hi:.3g} deg (±{margin:.0%})")
            parts.append(f"theta {friction_angle_deg:.3g} deg vs {lo:.3g}–{hi:.3g} deg")
    if not parts:
        why = ("needs UCS and tensile strength (or a friction angle); the data set gives neither "
               "pair" if not unknown else
               f"no reach known for {', '.join(unknown)}: no measured reach table applies and "
               "the material's own simulation gave no value")
        return EffectResult("strength_ratio", None, ev, why, where)
    if found:
        return EffectResult("strength_ratio", True, ev, "; ".join(found), where)
    lead = "not significantly outside the reach: " if not_significant else "within reach: "
    return EffectResult("strength_ratio", False, ev, lead + "; ".join(parts), where)


def _ratio_t_test(u: np.ndarray, t: np.ndarray, rev: dict, alpha: float, ev: dict) -> bool:
    """One-sided Welch t test of ``log(UCS/TS)`` against the edge of the range (replicates on
    both sides); fills ``rev`` (and ``ev``'s ``p_value``, ``criteria_met``). Returns whether
    the outside is significant (True for summary values: a deterministic comparison)."""
    if not (u.size >= 2 and t.size >= 2):
        rev["p_value"] = None
        rev["note"] = "summary values only: a deterministic comparison, no p-value"
        return True
    edge = rev["edge"]
    lu, lt = np.log(u), np.log(t)
    est = lu.mean() - lt.mean()
    a, b = lu.var(ddof=1) / lu.size, lt.var(ddof=1) / lt.size
    se = math.sqrt(a + b)
    # Welch-Satterthwaite degrees of freedom
    dof = (a + b) ** 2 / (a ** 2 / (lu.size - 1) + b ** 2 / (lt.size - 1)) if a + b > 0 else 1e9
    tstat = (est - math.log(edge)) / se if se > 0 else math.copysign(math.inf, est - math.log(edge))
    pv = float(stats.t.sf(tstat, dof)) if rev["value"] > edge else float(stats.t.cdf(tstat, dof))
    rev.update(t_stat=float(tstat), df=float(dof), p_value=pv)
    # the replicate test is the part a family-wise adjustment can act on
    ev["p_value"] = pv
    ev["criteria_met"] = bool(rev["outside"])
    return pv < alpha


def intercept_ratio_test(measured_ratio: float | None, *, design_range: Sequence[float] | None = None,
                         simulated_ratio: float | None = None, margin: float = 0.1,
                         where: str = "", source: str = "", design_source: str = "given",
                         se_log: tuple[float, float] | None = None,
                         alpha: float = 0.01) -> EffectResult:
    """The envelope's intercept ratio ``R = 2 C sqrt(q) / UCS`` outside what the family reaches.

    ``R`` ties UCS, theta and C together (:func:`rocklab.mechanics.envelope_intercept_ratio`):
    1 for a straight Mohr–Coulomb envelope through the UCS, below 1 when the confined peaks lie
    below the line through the UCS (hard rock: the measured theta and C put the intercept under
    the UCS). Strengths scale R not at all, so a value below the family's reach cannot be
    calibrated away: UCS, theta and C cannot all be matched. One-sided: a measured R *above*
    the reach is a concave envelope, which ``envelope_curvature`` tests on the peaks, so it is
    recorded but not found here (one effect is not named twice). From summary values a
    deterministic comparison of one value with a range (no p-value), as
    :func:`strength_ratio_test` does; from individual peaks (``se_log`` given) a one-sided t
    test of ``log R`` against the lower edge, whose p-value joins the Holm family.

    Parameters
    ----------
    measured_ratio : float or None
        Measured R [-] (None: not testable).
    design_range : (lo, hi), optional
        R the family reached in its measured reach table; None when no table is evidence.
    simulated_ratio : float, optional
        R of the diagnosed material's own simulation; widens the reach (:func:`reach_range`).
    margin : float
        Relative widening of the range.
    source, design_source : str
        Where the measured value and the design range come from (for the evidence).
    se_log : (se, dof), optional
        Standard error of ``log R`` and its degrees of freedom (measured from peaks).
    alpha : float
        Nominal level of that test.
    """
    ev: dict[str, Any] = {"margin": margin, "design": design_source, "measured_source": source,
                          "simulated_intercept_ratio": simulated_ratio}
    if measured_ratio is None or not math.isfinite(measured_ratio):
        return EffectResult("envelope_intercept", None, ev,
                            "needs UCS with theta and C (or peaks at >= 2 confinements); the "
                            "data set gives neither", where)
    reach = reach_range(design_range, simulated_ratio)
    if reach is None:
        return EffectResult("envelope_intercept", None, ev,
                            "no reach known: no measured reach table applies and the material's "
                            "own simulation gave no triaxial envelope", where)
    rev = _outside(measured_ratio, reach, margin)
    below = rev["direction"] == "below"
    ev["intercept_ratio"] = rev
    ev["effect_size"] = {"log_ratio_to_edge": math.log(measured_ratio / rev["edge"])
                         if below else 0.0}
    if below and se_log is not None:
        se, dof = se_log
        tstat = (math.log(measured_ratio) - math.log(rev["edge"])) / se if se > 0 else -math.inf
        ev.update(p_value=float(stats.t.cdf(tstat, dof)), t_stat=float(tstat), df=float(dof),
                  se_log=float(se), criteria_met=True)
        below = ev["p_value"] < alpha
    ev["outside_directions"] = ["below"] if below else []
    ev["deterministic_finding"] = ["intercept ratio"] if below and se_log is None else []
    lo, hi = reach
    text = f"envelope intercept ratio R = 2C·sqrt(q)/UCS = {measured_ratio:.3g}"
    if rev["direction"] == "above":
        return EffectResult("envelope_intercept", False, ev,
                            f"not this effect: {text} lies above the reachable {lo:.3g}–{hi:.3g} "
                            "(a concave envelope, the concern of envelope_curvature, which tests "
                            "it on the peaks)", where)
    if below:
        return EffectResult("envelope_intercept", True, ev,
                            f"{text} outside the reachable {lo:.3g}–{hi:.3g} (±{margin:.0%}): "
                            "UCS, theta and C cannot be matched together", where)
    if rev["direction"] == "below":
        return EffectResult("envelope_intercept", False, ev,
                            f"{text} below the reachable {lo:.3g}–{hi:.3g} (±{margin:.0%}) but "
                            f"not significantly (one-sided t test of log R, p "
                            f"{ev['p_value']:.2g})", where)
    return EffectResult("envelope_intercept", False, ev,
                        f"within reach: {text} vs {lo:.3g}–{hi:.3g}", where)
