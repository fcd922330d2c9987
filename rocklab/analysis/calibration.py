"""Calibration of parallel-bond micro-parameters to measured macro-properties.

The paper (Dang et al. 2021 §3.5, Table 6) calibrates by hand in six steps, starting from the
inverse of its regressions (eqs. 11–16). Here the same start is refined on the simulator itself,
using the model's exact scalings (quasi-static limit):

* every stiffness scales with the moduli: multiplying ``E_c`` and ``E_bar`` by ``s`` multiplies
  E by ``s`` and leaves strengths unchanged, so E is matched in one step;
* every strength scales with the bond strengths: multiplying ``sigma_c_bar`` (and ``c_bar``
  through the fixed ``K_sigma``) by ``s`` multiplies UCS, TS and C by ``s`` and leaves E, nu
  and theta unchanged;

and, for the dimensionless targets, a Newton step on a locally fitted Jacobian: the responses
``(ln nu, ln UCS/TS, theta)`` against the parameters ``(ln k_n/k_s, ln K_sigma, phi_bar)``
(``k_n/k_s = kn_bar/ks_bar``, set equal as the paper does after Cundall 1988). The three are
coupled and not monotone everywhere: at ``phi_bar`` near 90 deg a tensile bond loses its shear
strength (``c_bar - sigma tan phi_bar``), so raising ``K_sigma`` *lowers* UCS/TS there (measured at
fast fidelity, K_sigma 1 -> 5: UCS/TS 25.8 -> 12.0). The Jacobian is therefore fitted by least
squares to the evaluations made so far (after one finite-difference probe per parameter), not
assumed. Each evaluation averages the properties over several packing seeds, and the
seed-to-seed spread is reported with them.

Before searching, :func:`reachability` checks each target against what the model family
produced over a design (the paper's Table 5 by default, or a study's results) and whether the
targets are consistent with each other (a straight Mohr–Coulomb line through the UCS).
"""
from __future__ import annotations

import math
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

TARGET_KEYS = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson",
               "friction_angle_deg", "cohesion_mpa")

#: Table 5 column of each target (Dang et al. 2021)
TABLE5_COLUMNS = {"ucs_mpa": "UCS_MPa", "tensile_strength_mpa": "TS_MPa", "young_gpa": "E_GPa",
                  "poisson": "nu", "friction_angle_deg": "theta_deg", "cohesion_mpa": "C_MPa"}

#: specimen sizes per fidelity: (rectangle width, height, disk diameter) in mm; the paper's is 40/80/40
FIDELITY = {"tiny": (8.0, 16.0, 10.0), "fast": (16.0, 32.0, 20.0), "standard": (24.0, 48.0, 30.0),
            "paper": (40.0, 80.0, 40.0)}


def regression_start(targets: dict[str, float]) -> dict[str, float]:
    """Initial micro-parameters from the inverse of the paper's eqs. 11–13 and 15.

    With ``lambda`` fixed at 1.0 and ``E_bar = 0.6 E_c`` (the ratio of the paper's step 6):
    eq. 11 gives sigma_c from UCS, eq. 13 gives E_c from E, eq. 15 gives phi from theta (where
    theta is in its range). ``k_n/k_s`` starts at 2 and ``K_sigma`` at 1.0.
    """
    lam = 1.0
    ucs = targets.get("ucs_mpa", 100.0)
    young = targets.get("young_gpa", 20.0)
    sigma_c = max((ucs + 127.85 - 141.15 * lam) / 2.12, 10.0)  # eq. 11
    ec = max((young + 21.90 - 23.32 * lam) / (0.56 + 1.00 * 0.6), 1.0)  # eq. 13
    theta = targets.get("friction_angle_deg", 40.0)
    # eq. 15: theta = 0.004 phi^2 - 0.09 phi + 32.52 (increasing for phi > 11 deg)
    disc = 0.09**2 - 4 * 0.004 * (32.52 - theta)
    phi = (0.09 + math.sqrt(disc)) / (2 * 0.004) if disc > 0 else 30.0
    return {"emod_gpa": ec, "pb_emod_gpa": 0.6 * ec, "kratio": 2.0, "pb_kratio": 2.0,
            "pb_tensile_mpa": sigma_c, "strength_ratio": 1.0, "friction": 0.5,
            "pb_friction_angle_deg": float(min(max(phi, 5.0), 85.0)),
            "pb_radius_multiplier": lam}


def reachability(targets: dict[str, float], design: pd.DataFrame | None = None,
                 columns: dict[str, str] | None = None, margin: float = 0.1) -> list[dict]:
    """Which targets the model family cannot reach, and why (checked before any search).

    Each target is compared with the range the design produced (widened by ``margin``); the
    UCS/TS ratio likewise, since strengths scale together and only the ratio is structural.
    Cohesion is checked for consistency with UCS and theta: a straight Mohr–Coulomb line
    through the UCS has ``C = UCS (1 - sin theta) / (2 cos theta)``.
    """
    from rocklab.data.reference import paper_table

    if design is None:
        design = paper_table("table5")
        columns = TABLE5_COLUMNS
    columns = columns or {k: k for k in TARGET_KEYS}
    notes = []
    for key, value in targets.items():
        col = columns.get(key)
        if col not in design:
            continue
        lo, hi = float(design[col].min()), float(design[col].max())
        # strengths and moduli scale exactly, so only dimensionless targets have hard limits
        scalable = key in ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "cohesion_mpa")
        if not scalable and not (lo * (1 - margin) <= value <= hi * (1 + margin)):
            notes.append({"target": key, "value": value, "design_range": [lo, hi],
                          "reachable": False,
                          "why": f"{key} = {value:g} lies outside the {lo:g}–{hi:g} the design "
                                 f"produced; strengths and moduli scale, this does not"})
    if "ucs_mpa" in targets and "tensile_strength_mpa" in targets:
        ratio = targets["ucs_mpa"] / targets["tensile_strength_mpa"]
        cu, ct = columns.get("ucs_mpa"), columns.get("tensile_strength_mpa")
        if cu in design and ct in design:
            r = design[cu] / design[ct]
            ok = r.min() * (1 - margin) <= ratio <= r.max() * (1 + margin)
            notes.append({"target": "ucs_over_ts", "value": ratio,
                          "design_range": [float(r.min()), float(r.max())], "reachable": bool(ok),
                          "why": "UCS/TS ratio " + ("within" if ok else "outside") +
                                 " the design's range (bonded disks are known to give low ratios)"})
    if all(k in targets for k in ("ucs_mpa", "friction_angle_deg", "cohesion_mpa")):
        notes.extend(_intercept_check(targets, design, columns))
        th = math.radians(targets["friction_angle_deg"])
        c_line = targets["ucs_mpa"] * (1 - math.sin(th)) / (2 * math.cos(th))
        gap = (targets["cohesion_mpa"] - c_line) / c_line
        notes.append({"target": "cohesion_mpa", "value": targets["cohesion_mpa"],
                      "consistent_value": c_line, "relative_gap": gap,
                      "reachable": abs(gap) < 0.05,
                      "why": (f"a straight Mohr–Coulomb line through UCS {targets['ucs_mpa']:g} MPa "
                              f"at theta {targets['friction_angle_deg']:g} deg has C = {c_line:.2f} "
                              f"MPa; the measured {targets['cohesion_mpa']:g} MPa is "
                              f"{100 * gap:+.1f} % off, so UCS, theta and C can all be met only by "
                              f"an envelope whose intercept lies below the UCS (a curved envelope)")})
    return notes


def envelope_intercept_ratio(ucs_mpa, friction_angle_deg, cohesion_mpa):
    """``2 C sqrt(q) / UCS`` with ``q = (1 + sin theta) / (1 - sin theta)`` [-].

    The Mohr–Coulomb line ``sigma_1 = 2 C sqrt(q) + q sigma_3`` fitted to the triaxial peaks,
    evaluated at ``sigma_3 = 0`` and divided by the measured UCS: 1 for a straight envelope
    through the UCS, above 1 for a concave one (the line through the confined peaks passes over
    the UCS), below 1 when the confined peaks lie low.
    """
    s = np.sin(np.radians(friction_angle_deg))
    return 2.0 * np.asarray(cohesion_mpa) * np.sqrt((1 + s) / (1 - s)) / np.asarray(ucs_mpa)


def _max_intercept_ratio(targets: dict[str, float], tolerance: float) -> tuple[float, float]:
    """Largest and smallest intercept ratio with UCS, theta and C all within ``tolerance``."""
    u, th, c = (targets[k] for k in ("ucs_mpa", "friction_angle_deg", "cohesion_mpa"))
    corners = [float(envelope_intercept_ratio(u * (1 + a), th * (1 + b), c * (1 + g)))
               for a in (-tolerance, tolerance) for b in (-tolerance, tolerance)
               for g in (-tolerance, tolerance)]
    return min(corners), max(corners)


def _intercept_check(targets: dict[str, float], design: pd.DataFrame,
                     columns: dict[str, str], tolerance: float = 0.05) -> list[dict]:
    """Can UCS, theta and C be met together? Compares the intercept ratio the targets imply
    with the range the design produced (its runs, whatever their micro-parameters)."""
    cols = [columns.get(k) for k in ("ucs_mpa", "friction_angle_deg", "cohesion_mpa")]
    if not all(c in design for c in cols):
        return []
    ratio = envelope_intercept_ratio(*(design[c].to_numpy(float) for c in cols))
    ratio = ratio[np.isfinite(ratio)]
    if len(ratio) == 0:
        return []
    lo, hi = float(ratio.min()), float(ratio.max())
    need_lo, need_hi = _max_intercept_ratio(targets, tolerance)
    measured = float(envelope_intercept_ratio(targets["ucs_mpa"], targets["friction_angle_deg"],
                                              targets["cohesion_mpa"]))
    ok = need_hi >= lo and need_lo <= hi
    return [{"target": "ucs_theta_cohesion", "value": measured, "design_range": [lo, hi],
             "required_range": [need_lo, need_hi], "reachable": bool(ok),
             "why": (f"envelope intercept / UCS (2 C sqrt(q) / UCS): measured {measured:.3f}; "
                     f"UCS, theta and C all within {100 * tolerance:g} % need "
                     f"{need_lo:.3f}-{need_hi:.3f}; the design's {len(ratio)} runs gave "
                     f"{lo:.3f}-{hi:.3f}, " + (
                         "so the three can be met together" if ok else
                         "so no run of this model family meets the three together: "
                         "its confined peaks never lie that far below the line through "
                         "the UCS"))}]


def _plausible(ev) -> bool:
    """A result the search may build on: finite, positive strengths and modulus, and a
    Poisson ratio inside the 2D isotropic bounds (0, 1); a collapsed or unstable test gives
    neither."""
    m = ev.mean
    for k in ("ucs_mpa", "tensile_strength_mpa", "young_gpa"):
        if k in m and not (math.isfinite(m[k]) and m[k] > 0):
            return False
    return "poisson" not in m or (math.isfinite(m["poisson"]) and 0.0 < m["poisson"] < 1.0)


@dataclass
class Evaluation:
    """Simulated properties of one parameter set, averaged over packing seeds."""

    params: dict[str, float]
    mean: dict[str, float]
    spread: dict[str, float]
    per_seed: list[dict[str, float]]
    n_tests: int
    wall_s: float
    #: worst error [%] over the required targets (inf if implausible); set by the search
    score: float = math.inf


@dataclass
class CalibrationResult:
    targets: dict[str, float]
    final: Evaluation
    history: list[Evaluation] = field(default_factory=list)
    reachability: list[dict] = field(default_factory=list)
    n_simulated_tests: int = 0
    converged: bool = False
    fidelity: str = "fast"
    seeds: tuple[int, ...] = ()

    def errors_percent(self, ev: Evaluation | None = None) -> dict[str, float]:
        ev = ev or self.final
        return {k: 100.0 * abs(ev.mean[k] - v) / abs(v) for k, v in self.targets.items()
                if k in ev.mean and math.isfinite(ev.mean[k])}


def _evaluate_seed(params: dict, seed: int, fidelity: str, confining: tuple[float, ...],
                   tests: tuple[str, ...], velocity: float) -> dict[str, float]:
    """Run the lab programme for one packing seed; top-level so process pools can pickle it."""
    from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
    from rocklab.genesis.specimen import SpecimenSpec
    from rocklab.labtests.base import TestContext
    from rocklab.labtests.brazilian import BrazilianTest
    from rocklab.labtests.triaxial import TriaxialTest
    from rocklab.labtests.ucs import UCSTest

    w, h, d = FIDELITY[fidelity]
    specs = {"rect": SpecimenSpec(shape="rectangle", width_mm=w, length_mm=h, seed=seed),
             "disk": SpecimenSpec(shape="disk", diameter_mm=d, seed=seed)}
    ctx = TestContext(specs, MODEL.material(ParallelBondParams(**params)), seed=seed)
    common = dict(platen_velocity_m_s=velocity, frames=0)
    out: dict[str, float] = {}
    if "ucs" in tests:
        u = UCSTest().run(ctx, UCSTest.Params(specimen="rect", **common)).summary
        out.update(ucs_mpa=u["ucs_mpa"], young_gpa=u["young_gpa"], poisson=u["poisson"])
    if "brazilian" in tests:
        b = BrazilianTest().run(ctx, BrazilianTest.Params(specimen="disk", **common)).summary
        out["tensile_strength_mpa"] = b["tensile_strength_mpa"]
    if "triaxial" in tests:
        t = TriaxialTest().run(ctx, TriaxialTest.Params(specimen="rect", confining_mpa=list(confining),
                                                        **common)).summary
        out.update(friction_angle_deg=t["friction_angle_deg"], cohesion_mpa=t["cohesion_mpa"])
        for s3 in confining:
            key = f"c{s3:g}_".replace(".", "p") + "sigma1_peak_mpa"
            out[f"sigma1_at_{s3:g}_mpa"] = t[key]
    return out


class Calibrator:
    """Iterative calibration on the simulator (see the module docstring).

    Parameters
    ----------
    targets : dict
        Measured properties under the data-set keys.
    seeds : sequence of int
        Packing seeds averaged per evaluation (at least 3 for a real calibration).
    fidelity : {"tiny", "fast", "standard", "paper"}
        Specimen size (the paper's is 40 x 80 mm).
    executor : concurrent.futures.Executor, optional
        Where seeds run (a process pool, or a dask ``Client.get_executor()``); serial if None.
    """

    def __init__(self, targets: dict[str, float], seeds=(1, 2, 3), fidelity: str = "fast",
                 confining_mpa=(5.0, 10.0, 20.0), tolerance_percent: float = 5.0,
                 max_iterations: int = 8, executor: Executor | None = None,
                 start: dict[str, float] | None = None, platen_velocity_m_s: float = 0.05,
                 log=print, tests: tuple[str, ...] | None = None):
        self.targets = {k: float(v) for k, v in targets.items() if k in TARGET_KEYS}
        self.seeds = tuple(seeds)
        self.fidelity = fidelity
        self.confining_mpa = tuple(confining_mpa)
        self.tolerance_percent = tolerance_percent
        self.max_iterations = max_iterations
        self.executor = executor
        self.start = start
        self.velocity = platen_velocity_m_s
        self.log = log
        self.tests = tests

    def _tests(self) -> tuple[str, ...]:
        if self.tests is not None:
            return self.tests
        t = []
        if any(k in self.targets for k in ("ucs_mpa", "young_gpa", "poisson")):
            t.append("ucs")
        if "tensile_strength_mpa" in self.targets:
            t.append("brazilian")
        if any(k in self.targets for k in ("friction_angle_deg", "cohesion_mpa")):
            t.append("triaxial")
        return tuple(t)

    def evaluate(self, params: dict[str, float]) -> Evaluation:
        t0 = time.perf_counter()
        tests = self._tests()
        args = [(params, s, self.fidelity, self.confining_mpa, tests, self.velocity)
                for s in self.seeds]
        if self.executor is None:
            per_seed = [_evaluate_seed(*a) for a in args]
        else:
            per_seed = list(self.executor.map(_evaluate_seed, *zip(*args)))
        keys = per_seed[0].keys()
        mean = {k: float(np.mean([r[k] for r in per_seed])) for k in keys}
        spread = {k: float(np.std([r[k] for r in per_seed], ddof=1)) if len(per_seed) > 1 else 0.0
                  for k in keys}
        n_tests = len(self.seeds) * sum(len(self.confining_mpa) if t == "triaxial" else 1
                                        for t in tests)
        return Evaluation(dict(params), mean, spread, per_seed, n_tests, time.perf_counter() - t0)

    def run(self) -> CalibrationResult:
        notes = reachability(self.targets)
        for n in notes:
            if not n["reachable"]:
                self.log(f"not reachable: {n['why']}")
        params = dict(self.start or regression_start(self.targets))
        history: list[Evaluation] = []
        n_tests = 0
        best: Evaluation | None = None
        best_worst = math.inf
        converged = False
        # targets the model family cannot reach are still pursued, but do not hold up
        # convergence: the search stops once every reachable target is within tolerance
        # only the joint check is a hard limit: a design's range (Table 5: phi_bar <= 60 deg)
        # is not the model family's, and the search may leave it (the paper's step 6 has 85 deg)
        unreachable = set()
        if any(n["target"] == "ucs_theta_cohesion" and not n["reachable"] for n in notes):
            # UCS and theta are matched on their own; C is the one the envelope cannot follow
            unreachable.add("cohesion_mpa")
        self.unreachable = unreachable
        self._radius = 1.0
        for it in range(self.max_iterations):
            ev = self.evaluate(params)
            n_tests += ev.n_tests
            history.append(ev)
            err = {k: 100 * abs(ev.mean[k] - v) / abs(v) for k, v in self.targets.items()
                   if k in ev.mean}
            required = [e for k, e in err.items() if k not in unreachable] or list(err.values())
            worst = max(required) if required and _plausible(ev) else math.inf
            ev.score = worst
            self.log(f"iteration {it + 1}: " + ", ".join(f"{k} {ev.mean[k]:.4g} ({e:.1f} %)"
                                                          for k, e in err.items())
                     + ("" if _plausible(ev) else " [implausible: not used]"))
            if best is None or worst < best_worst:
                best, best_worst = ev, worst
            elif len(history) > 1:
                # a worse trial: shrink the trust region around the best point
                self._radius *= 0.5
            if worst <= self.tolerance_percent:
                converged = True
                break
            params = self._update(best, history)
        return CalibrationResult(self.targets, best, history, notes, n_tests, converged,
                                 self.fidelity, self.seeds)

    #: dimensionless parameters (name, log-scaled, bounds, probe step, largest step)
    SHAPE_PARAMS = (("kratio", True, (1.0, 8.0), math.log(1.25), 0.35),
                    ("strength_ratio", True, (0.2, 5.0), math.log(1.25), 0.35),
                    ("pb_friction_angle_deg", False, (0.0, 89.0), -8.0, 12.0))
    #: the response each one mainly controls (name, log-scaled)
    SHAPE_RESPONSES = {"kratio": ("poisson", True), "strength_ratio": ("ucs_over_ts", True),
                       "pb_friction_angle_deg": ("friction_angle_deg", False)}

    def _shape_step(self, history: list[Evaluation]) -> dict:
        """Newton step on the dimensionless parameters with a least-squares Jacobian.

        The first evaluations probe one parameter at a time (finite differences); afterwards the
        Jacobian is the least-squares fit of the response changes on the parameter changes over
        the evaluations so far, relative to the best one, which stays the base point.
        """
        t = self.targets_derived()
        active = [(n, lg, b, probe, lim) for n, lg, b, probe, lim in self.SHAPE_PARAMS
                  if self.SHAPE_RESPONSES[n][0] in t
                  and all(math.isfinite(e.mean.get(self.SHAPE_RESPONSES[n][0], math.nan))
                          for e in history)]
        if not active:
            return {}

        def zvec(ev):
            return np.array([math.log(ev.params[n]) if lg else ev.params[n]
                             for n, lg, *_ in active])

        def yvec(ev):
            out = []
            for n, *_ in active:
                r, lg = self.SHAPE_RESPONSES[n]
                v = ev.mean[r]
                out.append(math.log(max(v, 1e-12)) if lg else v)
            return np.array(out)

        target = np.array([math.log(t[self.SHAPE_RESPONSES[n][0]])
                           if self.SHAPE_RESPONSES[n][1] else t[self.SHAPE_RESPONSES[n][0]]
                           for n, *_ in active])
        history = [e for e in history if _plausible(e)]
        base = min(history, key=lambda e: e.score)
        z0, y0 = zvec(base), yvec(base)
        # probes: while some parameter has not been varied yet, vary it alone from the base
        dz_all = np.array([zvec(e) - z0 for e in history])
        for k, (n, lg, bounds, probe, lim) in enumerate(active):
            if not np.any(np.abs(dz_all[:, k]) > 1e-9):
                z = z0.copy()
                lo, hi = (math.log(b) if lg else b for b in bounds)
                z[k] = z[k] + probe if lo <= z[k] + probe <= hi else z[k] - probe
                return self._to_params(active, z)
        dz = np.array([zvec(e) - z0 for e in history if e is not base])
        dy = np.array([yvec(e) - y0 for e in history if e is not base])
        jac_t, *_ = np.linalg.lstsq(dz, dy, rcond=None)  # dy ~ dz @ jac_t
        jac = jac_t.T
        step, *_ = np.linalg.lstsq(jac, target - y0, rcond=None)
        limits = np.array([lim for *_, lim in active]) * getattr(self, "_radius", 1.0)
        scale = np.max(np.abs(step) / limits)
        if scale > 1.0:
            step = step / scale
        return self._to_params(active, z0 + step)

    @staticmethod
    def _to_params(active, z) -> dict:
        out = {}
        for (n, lg, (lo, hi), *_), v in zip(active, z):
            v = math.exp(v) if lg else float(v)
            out[n] = min(max(v, lo), hi)
        return out

    def targets_derived(self) -> dict[str, float]:
        t = dict(self.targets)
        if "ucs_mpa" in t and "tensile_strength_mpa" in t:
            t["ucs_over_ts"] = t["ucs_mpa"] / t["tensile_strength_mpa"]
        return t

    def _update(self, ev: Evaluation, history: list[Evaluation]) -> dict:
        """Next trial, always made from the best evaluation ``ev`` so far (a trust region)."""
        params = ev.params
        p = dict(params)
        for e in history:
            if "ucs_mpa" in e.mean and "tensile_strength_mpa" in e.mean:
                e.mean["ucs_over_ts"] = e.mean["ucs_mpa"] / e.mean["tensile_strength_mpa"]
        t = self.targets
        # exact scalings first: moduli for E, bond strengths for UCS (or TS)
        if "young_gpa" in t and "young_gpa" in ev.mean:
            s = t["young_gpa"] / ev.mean["young_gpa"]
            p["emod_gpa"] *= s
            p["pb_emod_gpa"] *= s
        if "ucs_mpa" in t and "ucs_mpa" in ev.mean:
            p["pb_tensile_mpa"] *= t["ucs_mpa"] / ev.mean["ucs_mpa"]
        elif "tensile_strength_mpa" in t and "tensile_strength_mpa" in ev.mean:
            p["pb_tensile_mpa"] *= t["tensile_strength_mpa"] / ev.mean["tensile_strength_mpa"]
        # the dimensionless targets: Newton step on a fitted Jacobian (class docstring)
        shape = self._shape_step(history)
        p.update(shape)
        if "kratio" in shape:
            p["pb_kratio"] = shape["kratio"]
        return p


def iteration_table(result: CalibrationResult) -> pd.DataFrame:
    """The paper's Table 6: micro-parameters and simulated macro-properties per iteration."""
    rows = []
    for k, ev in enumerate(result.history, start=1):
        row = {"step": k}
        row.update({p: ev.params[p] for p in ("emod_gpa", "pb_emod_gpa", "kratio", "pb_kratio",
                                              "pb_tensile_mpa", "strength_ratio", "friction",
                                              "pb_friction_angle_deg", "pb_radius_multiplier")})
        row.update({t: ev.mean.get(t, math.nan) for t in TARGET_KEYS if t in result.targets})
        rows.append(row)
    return pd.DataFrame(rows)


def comparison_rows(result: CalibrationResult) -> list[dict]:
    """The paper's Table 7 for the final parameters, with the seed-to-seed spread."""
    ev = result.final
    rows = []
    for key, target in result.targets.items():
        sim = ev.mean.get(key, math.nan)
        rows.append({"property": key, "measured": target, "simulated": sim,
                     "seed_std": ev.spread.get(key, math.nan),
                     "error_percent": 100 * abs(sim - target) / abs(target)})
    return rows


def material_spec(params: dict[str, float], name: str, fidelity: str, source: str) -> dict:
    """A run spec (dict) with the calibrated material on the paper's geometry (Table 3)."""
    w, h, d = FIDELITY["paper"]
    return {
        "schema_version": 1,
        "name": name,
        "description": f"calibrated by rocklab calibrate ({fidelity} fidelity) to {source}",
        "specimens": {
            "rect": {"shape": "rectangle", "length_mm": h, "width_mm": w, "r_min_mm": 0.3,
                     "r_ratio": 1.66, "density_kg_m3": 2950.0, "seed": 1},
            "disk": {"shape": "disk", "diameter_mm": d, "r_min_mm": 0.3, "r_ratio": 1.66,
                     "density_kg_m3": 2950.0, "seed": 1},
        },
        "material": {"model": "parallel_bond", **{k: float(v) for k, v in params.items()}},
        "tests": [{"test": "ucs", "specimen": "rect"}, {"test": "brazilian", "specimen": "disk"},
                  {"test": "triaxial", "specimen": "rect", "confining_mpa": [5.0, 10.0, 20.0]}],
        "run": {"damping": 0.7, "seed": 1},
    }
