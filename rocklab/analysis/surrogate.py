"""The surrogate the unattended calibrator searches on: dimensionless responses of a contact
model family, learned by Gaussian processes over its shape and genesis parameters.

Why dimensionless: the bonded-particle model's exact scalings (quasi-static limit; Potyondy &
Cundall 2004 §3) make E proportional to the moduli and UCS, TS and C proportional to the bond
strengths. So a point of the search is its *shape* ``z`` (stiffness ratio, strength ratio,
friction, installation gap, ...), and what the lab programme gives there is a set of ratios that
no modulus or strength changes:

* ``poisson`` (nu), ``friction_angle_deg`` (theta), ``log_ucs_over_ts`` (ln UCS/TS) and
  ``log_c_over_ucs`` (ln C/UCS), which decide the errors;
* ``log_e_per_modulus`` (ln E / E_ref) and ``log_ucs_per_strength`` (ln UCS / S_ref), with E_ref
  and S_ref the family's first modulus and strength parameters, which give the moduli and
  strengths that put E and the strengths on their targets (:func:`scaled_params`).

For any ``z`` the strengths are scaled to balance the errors of UCS, TS and C (their ratios to
the targets have equal and opposite extremes), so the worst predicted error is a closed form of
the ratios (:func:`worst_error`). Each response gets a Gaussian process (scikit-learn's
``GaussianProcessRegressor``, Matérn 5/2 with automatic relevance and a white-noise term for
the packing-seed scatter; Rasmussen & Williams 2006, eq. 4.17), and batches are chosen where the
posterior expects the worst error to be small, by Monte-Carlo over posterior draws
(:meth:`Surrogate.acquisition`, a lower-confidence bound of the worst error).

Multi-fidelity: a verification at the target geometry measures the responses there; their
difference to the cheap surrogate's prediction at the same ``z`` is an additive offset (a
constant bridge function, Kennedy & O'Hagan 2000 with unit scale), which the search adds to
every prediction afterwards, so it steers the cheap surrogate towards what the target geometry
gives. The offset is the one measured at the best evaluation of the geometry so far (judged
after the exact scalings), and it is trusted only near that point: each correction moves within
a trust region about it, halved after a verification that did not improve (Alexandrov, Dennis,
Lewis & Torczon 1998, Structural Optimization 15:16-23); once a correction has mispredicted, a
new best point far off its strength or modulus scale is first verified on its exact scalings
alone. The offset also has a gradient: the minimum-norm secant through the geometry's other
measured points (:meth:`Surrogate.correct`; Broyden 1965), so that the corrected surrogate is
exact wherever that geometry was measured: at the verification geometry from its second
evaluation on, at a bridge (two-seed points) once its constant offset has mispredicted
(``Calibrator.finish``).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

#: the responses the surrogate learns (see the module docstring)
RESPONSES = ("poisson", "friction_angle_deg", "log_ucs_over_ts", "log_c_over_ucs",
             "log_e_per_modulus", "log_ucs_per_strength")


def responses_of(mean: dict[str, float], params: dict[str, float], modulus: str,
                 strength: str) -> dict[str, float]:
    """The dimensionless responses of one evaluation's mean properties (those it has)."""
    out: dict[str, float] = {}
    u, t, c, e = (mean.get(k) for k in ("ucs_mpa", "tensile_strength_mpa", "cohesion_mpa",
                                        "young_gpa"))
    if mean.get("poisson") is not None:
        out["poisson"] = float(mean["poisson"])
    if mean.get("friction_angle_deg") is not None:
        out["friction_angle_deg"] = float(mean["friction_angle_deg"])
    if u and t and u > 0 and t > 0:
        out["log_ucs_over_ts"] = math.log(u / t)
    if u and c and u > 0 and c > 0:
        out["log_c_over_ucs"] = math.log(c / u)
    if e and e > 0 and params.get(modulus, 0) > 0:
        out["log_e_per_modulus"] = math.log(e / params[modulus])
    if u and u > 0 and params.get(strength, 0) > 0:
        out["log_ucs_per_strength"] = math.log(u / params[strength])
    return {k: v for k, v in out.items() if math.isfinite(v)}


def worst_error(r: dict[str, np.ndarray], targets: dict[str, float],
                deciding: Sequence[str]) -> np.ndarray:
    """Worst relative error [-] over the deciding targets for responses ``r`` (arrays of one
    shape), after the exact scalings: E is met by the moduli; UCS, TS and C by one strength
    factor chosen so that their ratios to the targets have equal and opposite extremes
    (``(q_max - q_min) / (q_max + q_min)``); nu and theta as they are."""
    shape = np.shape(next(iter(r.values())))
    worst = np.zeros(shape)
    if "poisson" in targets and "poisson" in deciding and "poisson" in r:
        worst = np.maximum(worst, np.abs(r["poisson"] / targets["poisson"] - 1.0))
    if "friction_angle_deg" in targets and "friction_angle_deg" in deciding \
            and "friction_angle_deg" in r:
        worst = np.maximum(worst, np.abs(r["friction_angle_deg"] / targets["friction_angle_deg"]
                                         - 1.0))
    qs = _strength_ratios(r, targets, deciding, shape)
    if len(qs) > 1:
        q = np.stack(qs)
        worst = np.maximum(worst, (q.max(0) - q.min(0)) / (q.max(0) + q.min(0)))
    return worst


def _strength_ratios(r: dict, targets: dict[str, float], deciding: Sequence[str],
                     shape) -> list[np.ndarray]:
    """The deciding strengths relative to the UCS, each over its target's:
    ``q_k = (sim_k / sim_ucs) / (t_k / t_ucs)`` (the UCS itself: 1); none without a UCS
    target."""
    if "ucs_mpa" not in targets:
        return []
    qs = [np.ones(shape)]
    if "tensile_strength_mpa" in targets and "tensile_strength_mpa" in deciding \
            and "log_ucs_over_ts" in r:
        qs.append(np.exp(-np.asarray(r["log_ucs_over_ts"]))
                  / (targets["tensile_strength_mpa"] / targets["ucs_mpa"]))
    if "cohesion_mpa" in targets and "cohesion_mpa" in deciding and "log_c_over_ucs" in r:
        qs.append(np.exp(np.asarray(r["log_c_over_ucs"]))
                  / (targets["cohesion_mpa"] / targets["ucs_mpa"]))
    return qs


def strength_factor(r: dict[str, float], targets: dict[str, float],
                    deciding: Sequence[str]) -> float:
    """The factor on the UCS that balances the strength errors (see :func:`worst_error`): the
    UCS to aim at is ``factor * targets['ucs_mpa']``."""
    qs = [float(q) for q in _strength_ratios(r, targets, deciding, ())] or [1.0]
    # with the UCS at s * target, each strength sits at s * q_k times its target: s = 2/(max+min)
    return 2.0 / (max(qs) + min(qs))


@dataclass
class Surrogate:
    """Gaussian processes of the responses over the unit cube of the search variables.

    ``z`` rows are points scaled to [0, 1]^d; ``y[name]`` the responses measured there (NaN
    where an evaluation gave none). ``offset[name]``: the multi-fidelity offset added to every
    prediction (module docstring); ``offset_slope[name]``, where given, its gradient in the
    unit-cube coordinates about ``offset_centre`` (the offset at ``z`` is then
    ``offset[name] + (z - offset_centre) @ offset_slope[name]``)."""

    seed: int = 0
    models: dict = field(default_factory=dict)
    offset: dict[str, float] = field(default_factory=dict)
    offset_slope: dict[str, np.ndarray] = field(default_factory=dict)
    offset_centre: np.ndarray | None = None

    def fit(self, z: np.ndarray, y: dict[str, np.ndarray]) -> "Surrogate":
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        d = z.shape[1]
        self.models = {}
        for name, values in y.items():
            ok = np.isfinite(values)
            if ok.sum() < 3:
                continue
            kernel = (ConstantKernel(1.0, (1e-3, 1e3))
                      * Matern(length_scale=np.full(d, 0.5), length_scale_bounds=(0.05, 20.0),
                               nu=2.5)
                      + WhiteKernel(1e-2, (1e-6, 1.0)))
            gp = GaussianProcessRegressor(kernel=kernel, normalize_y=True,
                                          n_restarts_optimizer=3, random_state=self.seed)
            with warnings.catch_warnings():
                # a hyperparameter on its bound is a fit, not an error (a flat response)
                warnings.simplefilter("ignore", ConvergenceWarning)
                gp.fit(z[ok], values[ok])
            self.models[name] = gp
        return self

    def predict(self, z: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Posterior mean (with the offset) and standard deviation of each response at ``z``."""
        mean, sd = {}, {}
        for name, gp in self.models.items():
            m, s = gp.predict(z, return_std=True)
            mean[name] = m + self.offset.get(name, 0.0)
            if name in self.offset_slope:
                mean[name] = mean[name] + (z - self.offset_centre) @ self.offset_slope[name]
            sd[name] = s
        return mean, sd

    def uncorrected(self, z: np.ndarray) -> dict[str, np.ndarray]:
        """The posterior mean of each response at ``z`` without any offset (the search
        fidelity's own prediction)."""
        return {name: gp.predict(z) for name, gp in self.models.items()}

    def correct(self, centre: np.ndarray, measured: dict[str, float],
                others: Sequence[tuple[np.ndarray, dict[str, float]]] = ()) -> None:
        """Set the multi-fidelity offset from the responses ``measured`` at ``centre`` (the
        corrected mean is then exact there) and, with ``others`` (points of the same geometry
        and the responses measured at each), its gradient: the minimum-norm secant that makes
        the corrected mean exact at those points too, where their steps from the centre are
        independent (least squares where they are more than the dimensions).

        The secant is Broyden's (1965, Math. Comp. 19:577-593) for the discrepancy between the
        two fidelities, as space mapping updates its mapping from the fine model's evaluations
        (Bandler et al. 1995, IEEE Trans. MTT 43:2874-2882): from one step it is the rank-one
        update ``dd (du)^T / |du|^2``, which leaves the offset unchanged across the step."""
        cheap = self.uncorrected(np.vstack([centre[None, :]] + [u[None, :] for u, _ in others]))
        self.offset = {n: measured[n] - float(cheap[n][0]) for n in measured if n in cheap}
        self.offset_centre, self.offset_slope = np.array(centre, dtype=float), {}
        if not others:
            return
        steps = np.array([u - centre for u, _ in others])
        for name, off in self.offset.items():
            rows = [i for i, (_, r) in enumerate(others) if name in r]
            if not rows:
                continue
            change = np.array([others[i][1][name] - float(cheap[name][i + 1]) - off
                               for i in rows])
            self.offset_slope[name] = np.linalg.lstsq(steps[rows], change, rcond=None)[0]

    def acquisition(self, z: np.ndarray, targets: dict[str, float], deciding: Sequence[str],
                    draws: int = 64, kappa: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(mean, sd) of the worst error at each row of ``z`` over ``draws`` posterior draws
        (independent per response and point); a batch minimises ``mean - kappa * sd``."""
        rng = np.random.default_rng(self.seed)
        mean, sd = self.predict(z)
        samples = {k: mean[k][None, :] + sd[k][None, :] * rng.standard_normal((draws, len(z)))
                   for k in mean}
        worst = worst_error(samples, targets, deciding)
        return worst.mean(0), worst.std(0)


def unit_design(n: int, d: int, seed: int) -> np.ndarray:
    """``n`` space-filling points of [0, 1]^d: a scrambled Sobol' sequence (scipy.stats.qmc;
    Owen scrambling), its first ``n`` points."""
    from scipy.stats import qmc

    m = max(1, math.ceil(math.log2(max(n, 2))))
    return qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)[:n]


def choose_batch(surrogate: Surrogate, targets: dict[str, float], deciding: Sequence[str],
                 done: np.ndarray, size: int, seed: int, kappa: float = 1.0,
                 candidates: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """``size`` new points of [0, 1]^d where the surrogate expects the smallest worst error
    (lower confidence bound), kept apart from each other and from the points done (at least
    0.1 of the cube's diagonal), and their predicted mean worst errors."""
    d = done.shape[1]
    rng = np.random.default_rng(seed)
    cand = np.vstack([rng.random((candidates, d)), _near(done, rng, candidates // 4)])
    mean, sd = surrogate.acquisition(cand, targets, deciding)
    score = mean - kappa * sd
    order = np.argsort(score)
    gap = 0.1 * math.sqrt(d)
    picked: list[int] = []
    for i in order:
        pts = np.vstack([done] + [cand[picked]]) if picked else done
        if np.min(np.linalg.norm(pts - cand[i], axis=1)) >= gap:
            picked.append(int(i))
        if len(picked) == size:
            break
    return cand[picked], mean[picked]


def _near(done: np.ndarray, rng, n: int) -> np.ndarray:
    # local candidates around the points done (a quarter of the pool), for refinement
    base = done[rng.integers(0, len(done), n)]
    return np.clip(base + 0.08 * rng.standard_normal(base.shape), 0.0, 1.0)


def scaled_params(params: dict[str, float], r: dict[str, float], targets: dict[str, float],
                  deciding: Sequence[str], moduli: Sequence[str],
                  strengths: Sequence[str]) -> dict[str, float]:
    """``params`` with the moduli and strengths that put E and the balanced strengths on the
    targets, by the exact scalings, for responses ``r`` (predicted or measured) at their shape:
    E = E_ref exp(log_e_per_modulus), UCS = S_ref exp(log_ucs_per_strength)."""
    p = dict(params)
    if "young_gpa" in targets and "log_e_per_modulus" in r:
        e_now = p[moduli[0]] * math.exp(r["log_e_per_modulus"])
        s = targets["young_gpa"] / e_now
        for k in moduli:
            p[k] *= s
    if "ucs_mpa" in targets and "log_ucs_per_strength" in r:
        u_now = p[strengths[0]] * math.exp(r["log_ucs_per_strength"])
        s = strength_factor(r, targets, deciding) * targets["ucs_mpa"] / u_now
        for k in strengths:
            p[k] *= s
    return p


#: how :func:`sensitivities` says what it computed (calibration.json's ``sensitivities.method``)
SENSITIVITY_METHOD = (
    "first_order, total: Sobol' indices of the Gaussian process's posterior mean over the "
    "searched box (each parameter uniform on its unit-cube coordinate, i.e. on its range, "
    "geometrically for a log parameter), by the Saltelli et al. 2010 estimators "
    "(scipy.stats.sobol_indices); range_effect: the posterior mean at the parameter's upper "
    "bound less at its lower bound, the others at the optimum, in the response's unit; "
    "length_scale: the fitted Matern length-scale in unit-cube coordinates (small: the "
    "response varies fast along it; at the upper bound 20: flat); noise_sd: the fitted "
    "white-noise standard deviation in the response's unit (the packing-seed scatter as the "
    "process sees it)")


def sensitivities(surrogate: Surrogate, names: Sequence[str], optimum: np.ndarray,
                  n: int = 1024, seed: int = 0) -> dict[str, dict]:
    """What the surrogate learned about each response: per searched parameter its Sobol'
    first-order and total indices, its range effect and its fitted length-scale.

    ``names``: the searched parameters, in the order of the unit cube's coordinates;
    ``optimum``: the point of [0, 1]^d at which the range effects are taken.

    Sobol' indices (Sobol' 2001, Math. Comput. Simul. 55, 271-280) of the posterior mean
    ``m(z)`` with ``z`` uniform on [0, 1]^d: the first-order index ``S_i = V[E(m | z_i)] /
    V[m]`` is the share of the mean's variance over the box that ``z_i`` explains alone, the
    total index ``S_Ti = E[V(m | z_~i)] / V[m]`` the share it has a part in (with
    interactions); estimated on ``n (d + 2)`` evaluations of the mean by the Saltelli et al.
    2010 estimators (Comput. Phys. Commun. 181, 259-270, Table 2 (b) and (f)) as
    :func:`scipy.stats.sobol_indices` implements them. They are indices of the *mean*, not of
    the simulator: where the process has few points, its mean is smooth and the indices say
    what it has seen. ``range_effect``: ``m(optimum with z_i = 1) - m(optimum with z_i = 0)``,
    in the response's unit (nu [-], theta [deg], the logs of ratios [-]).
    ``length_scale`` (unit-cube coordinates) and ``noise_sd`` (response unit) are read from the
    fitted kernel ``C * Matern(l) + White(s2)`` (``normalize_y``: the process works on the
    response scaled by its training sd, which ``noise_sd`` undoes).

    Returns ``{response: {"first_order": {name: S_i}, "total": {name: S_Ti},
    "range_effect": {name: dm}, "length_scale": {name: l}, "noise_sd": float,
    "n_points": int}}`` for each fitted response (a response whose mean is constant over the
    box gets indices of 0). The offset (multi-fidelity) is a constant and changes none of them.
    """
    from scipy.stats import sobol_indices, uniform

    d = len(names)
    optimum = np.asarray(optimum, dtype=float).reshape(d)
    n = 2 ** max(4, math.ceil(math.log2(max(n, 2))))  # a power of 2 (Sobol' sampling)
    out: dict[str, dict] = {}
    for name, gp in surrogate.models.items():
        def mean_of(x, gp=gp):
            return gp.predict(np.asarray(x).T)[None, :]

        lines = np.repeat(optimum[None, :], 2 * d, axis=0)
        for i in range(d):
            lines[2 * i, i], lines[2 * i + 1, i] = 0.0, 1.0
        ends = gp.predict(lines)
        effect = {p: float(ends[2 * i + 1] - ends[2 * i]) for i, p in enumerate(names)}
        first = total = np.zeros(d)
        probe = gp.predict(np.random.default_rng(seed).random((256, d)))
        if np.ptp(probe) > 1e-12 * max(1.0, float(np.max(np.abs(probe)))):
            with np.errstate(invalid="ignore", divide="ignore"):
                res = sobol_indices(func=mean_of, n=n, dists=[uniform(0.0, 1.0)] * d,
                                    rng=np.random.default_rng(seed))
            first = np.nan_to_num(np.ravel(res.first_order))
            total = np.nan_to_num(np.ravel(res.total_order))
        ls, noise = _kernel_parts(gp)
        out[name] = {
            "first_order": {p: float(v) for p, v in zip(names, first)},
            "total": {p: float(v) for p, v in zip(names, total)},
            "range_effect": effect,
            "length_scale": {p: float(v) for p, v in zip(names, np.broadcast_to(ls, (d,)))},
            "noise_sd": noise,
            "n_points": int(gp.X_train_.shape[0]),
        }
    return out


def _kernel_parts(gp) -> tuple[np.ndarray, float]:
    """(length-scales, white-noise sd in the response's unit) of a fitted
    ``C * Matern + White`` process (:meth:`Surrogate.fit`); NaN where the kernel is another."""
    from sklearn.gaussian_process.kernels import Matern, WhiteKernel

    ls, noise = np.array([math.nan]), math.nan
    parts = [gp.kernel_]
    while parts:
        k = parts.pop()
        if isinstance(k, Matern):
            ls = np.atleast_1d(np.asarray(k.length_scale, dtype=float))
        elif isinstance(k, WhiteKernel):
            noise = float(math.sqrt(k.noise_level))
        else:
            parts.extend(getattr(k, a) for a in ("k1", "k2") if hasattr(k, a))
    scale = np.ravel(getattr(gp, "_y_train_std", 1.0))
    return ls, noise * float(scale[0]) if np.isfinite(noise) else noise
