"""Calibration of a contact model's micro-parameters to measured macro-properties.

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

import json
import math
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Annotated, Any, Callable, Literal, Optional

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from rocklab.data.dataset import PROPERTY_KEYS
from rocklab.mechanics import envelope_intercept_ratio
from rocklab.programme import FIDELITIES, LOCALIZED_INDEX, Fidelity, Programme, run_programme

TARGET_KEYS = PROPERTY_KEYS

#: Table 5 column of each target (Dang et al. 2021)
TABLE5_COLUMNS = {"ucs_mpa": "UCS_MPa", "tensile_strength_mpa": "TS_MPa", "young_gpa": "E_GPa",
                  "poisson": "nu", "friction_angle_deg": "theta_deg", "cohesion_mpa": "C_MPa"}

#: specimen sizes per fidelity: (rectangle width, height, disk diameter) in mm (the ladder is
#: :data:`rocklab.programme.FIDELITIES`; the paper's is 40/80/40)
FIDELITY = {f.name: (f.rect_width_mm, f.rect_length_mm, f.disk_diameter_mm)
            for f in FIDELITIES.values()}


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


# ---------------------------------------------------------------------------------------------
# model families: which parameters the search moves, and how
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ShapeParam:
    """A dimensionless parameter the Newton step moves, and the response it mainly controls.

    ``ratio_to``: the search variable is ``name / ratio_to`` (both stay parameters of the
    plugin), so the exact strength scaling, which multiplies both, leaves it unchanged.
    ``probe``/``max_step``: first finite-difference step and largest step, in the search
    variable (its log when ``log``)."""

    name: str
    log: bool
    probe: float
    max_step: float
    response: str
    response_log: bool
    ratio_to: str | None = None
    #: the range the surrogate search designs over, in the parameter (or ratio) itself
    design_range: tuple[float, float] | None = None


@dataclass(frozen=True)
class Family:
    """How a contact model is calibrated: the moduli scaled together to match E, the strengths
    scaled together to match UCS, TS and C, the shape parameters of the Newton step, parameters
    tied to another (``{"pb_kratio": "kratio"}``), the start, and its physical bounds (the
    plugin's ``Params.BOUNDS`` or its Field limits)."""

    model: str
    moduli: tuple[str, ...]
    strengths: tuple[str, ...]
    shape: tuple[ShapeParam, ...]
    ties: dict = field(default_factory=dict)
    start: Callable[[dict], dict] | None = None
    #: specimen genesis parameters the surrogate search designs over, with their ranges
    genesis: dict = field(default_factory=dict)

    def bounds(self) -> dict[str, tuple[float, float]]:
        from rocklab import plugins

        return parameter_bounds(plugins.contact_models.get(self.model).Params)


def parameter_bounds(Params) -> dict[str, tuple[float, float]]:
    """``{field: (lo, hi)}`` of a plugin's ``Params``: its ``BOUNDS`` if it states them, else the
    numeric limits of its Fields (open limits are treated as closed; unbounded is +-inf)."""
    out: dict[str, tuple[float, float]] = {}
    stated = getattr(Params, "BOUNDS", None) or {}
    for name, info in Params.model_fields.items():
        if name in stated:
            out[name] = tuple(float(v) for v in stated[name])
            continue
        lo, hi = -math.inf, math.inf
        for m in info.metadata:
            for attr in ("ge", "gt"):
                if getattr(m, attr, None) is not None:
                    lo = float(getattr(m, attr))
            for attr in ("le", "lt"):
                if getattr(m, attr, None) is not None:
                    hi = float(getattr(m, attr))
        out[name] = (lo, hi)
    return out


def flat_joint_start(targets: dict[str, float]) -> dict[str, float]:
    """A flat-jointed start for a hard rock, from responses measured on rocklab's FJ material
    at tiny fidelity (E* 20 GPa, kappa* 1.5, sigma_c 30 MPa, c 150 MPa, mu 0.6, phi 30 deg, two
    elements, lambda 1 gave E = 0.77 E*, nu 0.17, TS = 0.48 sigma_c, UCS = 1.08 c, theta 47
    deg; sigma_c 16 MPa with c 148 MPa cracked diffusely in tension before the peak, nu 0.5):
    E* from E, sigma_c from TS with c/sigma_c = 10, mu 0.75 for a steeper envelope, kappa*
    1.8 for a larger nu. The search refines every one of them."""
    ts = targets.get("tensile_strength_mpa", 8.0)
    sigma_c = 2.5 * ts
    return {"emod_gpa": targets.get("young_gpa", 20.0) / 0.77, "kratio": 1.8,
            "fj_tensile_mpa": sigma_c, "fj_cohesion_mpa": 10.0 * sigma_c, "friction": 0.75,
            "fj_friction_angle_deg": 30.0, "fj_radius_multiplier": 1.0, "fj_elements": 2,
            "slit_fraction": 0.0}


FAMILIES: dict[str, Family] = {
    "parallel_bond": Family(
        model="parallel_bond", moduli=("emod_gpa", "pb_emod_gpa"), strengths=("pb_tensile_mpa",),
        shape=(ShapeParam("kratio", True, math.log(1.25), 0.35, "poisson", True,
                          design_range=(1.0, 5.0)),
               ShapeParam("strength_ratio", True, math.log(1.25), 0.35, "ucs_over_ts", True,
                          design_range=(0.5, 3.0)),
               ShapeParam("pb_friction_angle_deg", False, -8.0, 12.0, "friction_angle_deg",
                          False, design_range=(0.0, 85.0))),
        ties={"pb_kratio": "kratio"}, start=lambda t: regression_start(t),
        # bonds at every pair closer than the gap (mean radii): coordination, hence nu and
        # UCS/TS, move with it (validation/calibration/probes)
        genesis={"installation_gap_ratio": (0.001, 0.6)}),
    "flat_joint": Family(
        model="flat_joint", moduli=("emod_gpa",), strengths=("fj_tensile_mpa", "fj_cohesion_mpa"),
        shape=(ShapeParam("kratio", True, math.log(1.3), 0.4, "poisson", True,
                          design_range=(1.0, 4.0)),
               ShapeParam("fj_cohesion_mpa", True, math.log(1.4), 0.5, "ucs_over_ts", True,
                          ratio_to="fj_tensile_mpa", design_range=(2.0, 30.0)),
               ShapeParam("friction", True, math.log(1.4), 0.5, "friction_angle_deg", False,
                          design_range=(0.1, 1.5))),
        start=flat_joint_start,
        genesis={"installation_gap_ratio": (0.001, 0.6)}),
}


def family_design(model: str, envelope_fit: str = "with_ucs") -> pd.DataFrame | None:
    """What ``model`` reaches, measured with rocklab's engine (``rocklab/data/reach``), or None
    when no table has been measured for it; theta and C as ``envelope_fit`` gives them
    (:func:`rocklab.mechanics.refit_with_ucs` for ``with_ucs``)."""
    from importlib import resources

    from rocklab.mechanics import refit_with_ucs

    f = resources.files("rocklab.data") / "reach" / f"{model}.csv"
    if not f.is_file():
        return None
    with resources.as_file(f) as path:
        table = pd.read_csv(path)
    if envelope_fit == "with_ucs":
        # the tables keep the triaxial-only theta and C (their peaks were not kept)
        table["friction_angle_deg"], table["cohesion_mpa"] = refit_with_ucs(
            table["ucs_mpa"], table["friction_angle_deg"], table["cohesion_mpa"])
    return table


def family(model: str) -> Family:
    """The calibration family of ``model``: the plugin's own ``calibration_family`` if it has
    one (third-party models), else a built-in one."""
    from rocklab import plugins

    own = getattr(plugins.contact_models.get(model), "calibration_family", None)
    if own is not None:
        return own
    if model not in FAMILIES:
        raise ValueError(f"--model: no calibration family for contact model {model!r} "
                         f"(known: {', '.join(FAMILIES)})")
    return FAMILIES[model]


# ---------------------------------------------------------------------------------------------
# evaluations
# ---------------------------------------------------------------------------------------------
@dataclass
class Evaluation:
    """Simulated properties of one parameter set, averaged over packing seeds."""

    params: dict[str, float]
    mean: dict[str, float]
    spread: dict[str, float]
    per_seed: list[dict[str, float]]
    n_tests: int
    wall_s: float
    #: worst error [%] over the targets that decide (inf if implausible); set by the search
    score: float = math.inf
    fidelity: str = "fast"
    model: str = "parallel_bond"
    failure: dict = field(default_factory=dict)
    stage: str = "search"
    #: the packing seeds run, in order (per_seed's order)
    seeds: tuple[int, ...] = ()
    #: the specimen sizes of ``fidelity`` [mm] (rect_width_mm, rect_length_mm, disk_diameter_mm)
    geometry_mm: dict = field(default_factory=dict)
    #: the specimen genesis options it ran with (SpecimenSpec fields; {} the default genesis)
    genesis: dict = field(default_factory=dict)
    #: per seed (seeds' order), what it cost: ``{"seed", "wall_s"`` (the seed's programme in
    #: its worker [s], packing and store reads included), ``"process_cpu_s"`` (the CPU time
    #: the worker's process spent on it [s], in this invocation), ``"tests": [{"test", "n_tests",
    #: "wall_s"}]}`` (each lab test's own wall time [s], as it ran, also when read back from
    #: the store on a resume); ``tests`` is empty for a stand-in simulator
    seed_timing: list[dict] = field(default_factory=list)
    #: where in the search it was made: ``design``, ``batch``, ``optimum``, ``verify``,
    #: ``newton`` ("" for an evaluation made outside a search: its ``stage`` says it)
    phase: str = ""

    @property
    def stderr(self) -> dict[str, float]:
        """Standard error of each mean over the seeds (sd / sqrt(n)), in the property's unit."""
        n = max(len(self.per_seed), 1)
        return {k: v / math.sqrt(n) for k, v in self.spread.items()}

    def record(self, targets: dict[str, float]) -> dict:
        """The evaluation as ``calibration.json`` keeps it."""
        return {"stage": self.stage, "model": self.model, "fidelity": self.fidelity,
                "geometry_mm": self.geometry_mm, "seeds": list(self.seeds),
                "genesis": self.genesis,
                "params": self.params, "mean": self.mean, "sd": self.spread,
                "se": self.stderr, "per_seed": self.per_seed, "failure": self.failure,
                "n_tests": self.n_tests, "wall_s": self.wall_s, "score_percent": self.score,
                "errors_percent": errors_percent(self.mean, targets),
                "phase": self.phase or self.stage, "seed_timing": self.seed_timing}


def errors_percent(mean: dict[str, float], targets: dict[str, float]) -> dict[str, float]:
    """Signed error of each simulated property against its target [%]."""
    return {k: 100.0 * (mean[k] - v) / abs(v) for k, v in targets.items()
            if k in mean and math.isfinite(mean[k])}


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
    model: str = "parallel_bond"
    unreachable: tuple[str, ...] = ()
    on_bounds: dict = field(default_factory=dict)
    verified: Evaluation | None = None
    #: the specimen genesis options every evaluation ran with (SpecimenSpec fields)
    genesis: dict = field(default_factory=dict)
    #: where a target is out of reach or ends outside the tolerance: the surrogate's trade-off
    #: front, ``{target: [{"target_error_percent", "others_worst_percent", "point"}]}``
    tradeoff: dict = field(default_factory=dict)
    #: ``--model auto``: every family's design-phase prospect (:func:`choose_family` rows)
    model_choice: list = field(default_factory=list)
    #: what the surrogate learned (:func:`rocklab.analysis.surrogate.sensitivities`, with the
    #: method and the searched parameters); {} for the Newton search
    sensitivities: dict = field(default_factory=dict)
    #: wall time of :meth:`Calibrator.run` [s] and the lab tests the executor ran at once
    wall_s: float = 0.0
    workers: int = 1

    def errors_percent(self, ev: Evaluation | None = None) -> dict[str, float]:
        ev = ev or self.verified or self.final
        return {k: abs(v) for k, v in errors_percent(ev.mean, self.targets).items()}

    @property
    def worst_error_percent(self) -> float:
        e = self.errors_percent()
        return max(e.values()) if e else math.inf


def _evaluate_seed(spec_data: dict, store: str | None = None) -> dict[str, float]:
    """The properties of one packing seed's programme spec (:meth:`Programme.spec_data`, run
    by :func:`rocklab.programme.run_programme`, its lab tests kept in ``store`` when given),
    with the UCS test's failure pattern as ``ucs_<key>``; top level so process pools can
    pickle it."""
    return _seed_properties(run_programme(spec_data, store=store))


_ENGINE_SEED = _evaluate_seed


def _seed_properties(out: dict) -> dict[str, float]:
    """A programme record's properties with the UCS test's failure pattern as ``ucs_<key>``."""
    props = dict(out["properties"])
    for k, v in out.get("ucs_failure", {}).items():
        props[f"ucs_{k}"] = float(v)
    return props


def _timed_seed(spec_data: dict, store: str | None = None) -> tuple[dict[str, float], dict]:
    """(properties, timing) of one packing seed's programme: :func:`_evaluate_seed`'s
    properties and ``{"seed", "wall_s", "process_cpu_s", "tests": [{"test", "n_tests",
    "wall_s"}]}`` (the programme's wall time and the CPU time its worker process spent on it
    [s], and each lab test's own wall time). What the executor runs;
    a stand-in for :func:`_evaluate_seed` (a test's fake simulator) is called as it is, and
    only its wall time is known."""
    t0, c0 = time.perf_counter(), time.process_time()
    seed = int(spec_data.get("run", {}).get("seed", -1))
    if _evaluate_seed is not _ENGINE_SEED:
        props = _evaluate_seed(spec_data, store)
        return props, {"seed": seed, "wall_s": time.perf_counter() - t0,
                       "process_cpu_s": time.process_time() - c0, "tests": []}
    out = run_programme(spec_data, store=store)
    return _seed_properties(out), {"seed": seed, "wall_s": float(out["wall_s"]),
                                   "process_cpu_s": time.process_time() - c0,
                                   "tests": list(out.get("tests_wall_s", []))}


def _point_values(u: np.ndarray, space) -> dict[str, float]:
    """The searched variables of a unit-cube point (ratio parameters as ratios): each
    coordinate mapped onto its range, geometrically for a log variable."""
    out = {}
    for x, (name, _, lo, hi, log) in zip(u, space):
        out[name] = float(math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo))) if log
                          else lo + x * (hi - lo))
    return out


def _same_point(params: dict, genesis: dict, ev: "Evaluation", rtol: float = 1e-6) -> bool:
    """Whether ``params`` and ``genesis`` are ``ev``'s to ``rtol`` (a rescaling that lands on the
    evaluated point again, up to rounding)."""
    def close(a: dict, b: dict) -> bool:
        return a.keys() == b.keys() and all(
            math.isclose(float(a[k]), float(b[k]), rel_tol=rtol, abs_tol=1e-12)
            if isinstance(a[k], (int, float)) and isinstance(b[k], (int, float)) else a[k] == b[k]
            for k in a)
    return close(params, ev.params) and close(genesis, ev.genesis)


def _fmt_point(u: np.ndarray, space) -> str:
    """The parameters of a unit-cube point, for the log."""
    return ", ".join(f"{name} {v:.3g}" for name, v in _point_values(u, space).items())


def balanced_targets(targets: dict[str, float], base: dict[str, float]) -> tuple[float, float]:
    """The strength scale and friction angle that minimise the worst error of UCS, TS, C and
    theta, given the base evaluation's strength ratios and envelope intercept (min-max).

    Strengths scale exactly with the bond strengths (all of UCS, TS and C by one factor ``s``);
    the envelope's intercept ratio ``R = 2 C sqrt(q)/UCS`` is structural, so a friction angle
    theta' gives ``C' = R UCS' / (2 sqrt(q(theta')))``. For each theta' on a grid the best ``s``
    is ``2 / (r_max + r_min)`` over the ratios ``r = simulated/target`` (equal and opposite
    extreme errors). Returns ``(s, theta')``; with no triaxial target, theta' is None.
    """
    keys = [k for k in ("ucs_mpa", "tensile_strength_mpa") if k in targets and k in base]
    has_env = all(k in targets and k in base for k in ("friction_angle_deg", "cohesion_mpa",
                                                       "ucs_mpa"))
    if not keys and not has_env:
        return 1.0, None
    if not has_env:
        r = [base[k] / targets[k] for k in keys]
        return 2.0 / (max(r) + min(r)), None
    R = float(envelope_intercept_ratio(base["ucs_mpa"], base["friction_angle_deg"],
                                       base["cohesion_mpa"]))
    th_t = targets["friction_angle_deg"]
    best = (math.inf, 1.0, th_t)
    for th in np.linspace(0.8 * th_t, min(1.2 * th_t, 85.0), 161):
        sq = math.sqrt((1 + math.sin(math.radians(th))) / (1 - math.sin(math.radians(th))))
        c_model = R * base["ucs_mpa"] / (2.0 * sq)
        r = [base[k] / targets[k] for k in keys] + [c_model / targets["cohesion_mpa"]]
        s = 2.0 / (max(r) + min(r))
        worst = max((max(r) - min(r)) / (max(r) + min(r)), abs(th / th_t - 1.0))
        if worst < best[0]:
            best = (worst, s, float(th))
    return best[1], best[2]


#: half-width of the reach's noise margin, in predictive standard deviations (a two-sided 95 %
#: band of a normal predictive distribution)
REACH_Z = 1.96

#: the corrections' trust region (Calibrator.finish): its half-width at the start, as a fraction
#: of each searched parameter's range; it is halved after every verification that does not
#: improve on the best and never grows. On five synthetic twins whose size effect depends on the
#: point (rocklab.analysis.calibration_twin.gap_graded_twin(a, b): nu +a x gap and UCS/TS
#: x(1 + b x gap) at the verification geometry, (a, b) = (0.1, 0.5), (0.2, 1), (0.3, 2),
#: (-0.1, -0.3), (0, 0)), the best of four corrections averaged a worst error of 1.46 % (1.41,
#: 2.61, 0.62, 2.05, 0.59), against 3.24 % with no region and the offset averaged over the
#: verifications (the rule before); with the offset's gradient (the secant of
#: Surrogate.correct: at the verification geometry from its second point on, at a bridge once
#: it has mispredicted) 1.29 % (0.95, 2.26, 0.62, 2.05, 0.59; python -m
#: validation.calibration.corrections_synthetic). On the flat-jointed twin fj_gap04 (three
#: corrections at fast fidelity, before the secant): 5.0 % against 10.2 %. A region that
#: doubled after an improvement went from 5.5 % (after the scalings) to 27.4 % there: the
#: tiny-fidelity surrogate's offsets hold only near where they were measured
TRUST_RADIUS = 0.5
#: the smallest half-width a correction looks within before it stops (1/64 of a range)
TRUST_RADIUS_MIN = 1.0 / 64.0


class CalibrationOptions(BaseModel):
    """How a calibration searches: validated once, where a user gives them (the ``calibrate``
    command's options, or a caller's), then trusted by :class:`Calibrator`.

    Field names are the command's options (``--max-iterations`` is ``max_iterations``), so an
    error names the option at fault.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    model: str = Field("parallel_bond", min_length=1,
                       description="contact model (registry name) whose family is searched")
    seeds: tuple[Annotated[int, Field(ge=0, le=2**63 - 1)], ...] = Field(
        (1, 2, 3), min_length=1, description="packing seeds averaged per evaluation")
    fidelity: str = Field("fast", description="specimen size of the search "
                                              "(rocklab.programme.FIDELITIES)")
    verify_fidelity: Optional[str] = Field(
        None, description="geometry the result is verified at: a fidelity's name, or 'dataset' "
                          "(the data set's own specimen sizes, verify_sizes_mm); None: no "
                          "verification")
    verify_sizes_mm: Optional[tuple[Annotated[float, Field(gt=0, le=1e4)], ...]] = Field(
        None, min_length=3, max_length=3,
        description="with verify_fidelity 'dataset': rectangle width, rectangle length and "
                    "disk diameter [mm] (rocklab.data.dataset.LabDataset.geometry_mm)")
    verify_iterations: int = Field(2, ge=0, le=100, description="exact-scaling corrections at "
                                                                "the verification geometry")
    bridge_fidelity: Optional[str] = Field(
        "auto", description="a named rung between the search and the verification geometry "
                            "where the multi-fidelity corrections iterate first (surrogate "
                            "search): 'auto' is fast when the search is at tiny and the "
                            "verification geometry is larger than fast, else none; None: "
                            "none (the corrections run at the verification geometry only)")
    bridge_iterations: int = Field(2, ge=0, le=100, description="corrections at the bridge "
                                                                "rung before the verification, "
                                                                "on the first verification's "
                                                                "seeds (none added)")
    confining_mpa: tuple[Annotated[float, Field(gt=0, le=1000)], ...] = Field(
        (5.0, 10.0, 20.0), description="confinements of the confined tests [MPa]")
    tolerance_percent: float = Field(5.0, gt=0, le=100, description="target error [%]")
    search: Literal["surrogate", "newton"] = Field(
        "surrogate", description="'surrogate': a space-filling design, Gaussian-process "
                                 "surrogates and batches where the worst error is expected "
                                 "lowest (rocklab.analysis.surrogate); 'newton': the trust-"
                                 "region Newton steps from one start")
    max_iterations: Optional[int] = Field(
        None, ge=1, le=1000,
        description="search evaluations at most (default: newton 8; surrogate the design plus "
                    "3 batches)")
    design_points: Optional[int] = Field(
        None, ge=3, le=1000, description="surrogate: points of the space-filling design "
                                         "(default 4 per searched parameter)")
    batch_size: int = Field(4, ge=1, le=256, description="surrogate: points per batch")
    store: Optional[str] = Field(
        None, description="folder that keeps every finished lab test (a killed calibration "
                          "resumes from it; rocklab calibrate --out DIR uses DIR/labtests)")
    search_genesis: bool = Field(
        True, description="surrogate: search the family's genesis parameters (installation "
                          "gap) like the others, unless the options' genesis fixes them")
    max_seeds: int = Field(8, ge=1, le=32,
                           description="packing seeds a verification may grow to, while the "
                                       "standard error of a mean exceeds half the tolerance")
    platen_velocity_m_s: float = Field(0.05, gt=0, le=5.0, description="platen speed [m/s]")
    tests: Optional[tuple[str, ...]] = Field(
        None, description="lab tests run per seed (default: those whose declared properties "
                          "are targets)")
    start: Optional[dict[str, float]] = Field(
        None, description="micro-parameters the search starts from (default: the family's)")
    genesis: dict[str, Any] = Field(
        default_factory=dict, description="specimen genesis options of every specimen "
                                          "(SpecimenSpec fields, e.g. installation_gap_ratio)")

    @field_validator("fidelity")
    @classmethod
    def _known_fidelity(cls, v):
        if v not in FIDELITIES:
            raise ValueError(f"must be one of {', '.join(FIDELITIES)}")
        return v

    @field_validator("verify_fidelity", "bridge_fidelity")
    @classmethod
    def _known_geometry(cls, v, info):
        # each also takes one word of its own (--verify dataset, --bridge auto)
        word, allowed = {"verify_fidelity": ("dataset", "dataset"),
                         "bridge_fidelity": ("auto", "auto, none")}[info.field_name]
        if v is not None and v != word and v not in FIDELITIES:
            raise ValueError(f"must be {allowed} or one of {', '.join(FIDELITIES)}")
        return v

    @model_validator(mode="after")
    def _dataset_sizes(self):
        if self.verify_fidelity == "dataset" and self.verify_sizes_mm is None:
            raise ValueError("verify_fidelity 'dataset' needs verify_sizes_mm (the data set "
                             "states no specimen sizes)")
        return self

    def verify_geometry(self) -> Fidelity | None:
        """Where the result is verified: a named rung, the data set's sizes, or None."""
        if self.verify_fidelity is None:
            return None
        if self.verify_fidelity == "dataset":
            return Fidelity("dataset", *self.verify_sizes_mm)
        return FIDELITIES[self.verify_fidelity]

    def bridge_geometry(self) -> Fidelity | None:
        """The rung the corrections iterate at before the verification geometry, or None.

        Why a bridge: a search at tiny fidelity (8 x 16 mm, about ten disks across) is off
        the target geometry by more than its tolerance, and a seed programme at the paper's
        geometry (40 x 80 mm) costs roughly 15 fast ones (16 x 32 mm): 6.25x the disks, and
        2.5x the steps to the same strain at the same platen speed. Measured
        on the Barun flat joint (validation/calibration/barun_auto/NOTES.md and
        barun_main_job/steps.md, step 1): the offsets to the paper's geometry were C +66 %,
        theta -17 %, E +16 % from tiny, and C +4, theta -7, E +4 points from fast. So the
        corrections first learn the large tiny-to-fast offset where a seed is cheap, and the
        verification geometry then corrects what remains. 'auto' bridges at fast when the
        search is at tiny and the verification's rectangle is wider than fast's."""
        target = self.verify_geometry()
        if target is None or self.bridge_fidelity is None:
            return None
        if self.bridge_fidelity == "auto":
            fast = FIDELITIES["fast"]
            if self.fidelity == "tiny" and target.rect_width_mm > fast.rect_width_mm:
                return fast
            return None
        bridge = FIDELITIES[self.bridge_fidelity]
        if bridge.name in (self.fidelity, target.name) or bridge == target:
            return None  # the search or the verification geometry itself: no rung between
        return bridge

    @field_validator("seeds")
    @classmethod
    def _distinct(cls, v):
        if len(set(v)) != len(v):
            raise ValueError(f"packing seeds repeat: {list(v)}")
        return v


@dataclass
class _SearchState:
    """What the surrogate search carries from :meth:`Calibrator.explore` to
    :meth:`Calibrator.finish`: the searched space, the evaluation budget, the base parameters
    (moduli and strengths before the exact scalings), the evaluations and their unit points,
    the fitted surrogate, the reach notes, the targets that decide and the prospect [%]."""
    space: list
    budget: int
    base: dict
    history: list = field(default_factory=list)
    U: list = field(default_factory=list)
    surrogate: object = None
    notes: list = field(default_factory=list)
    deciding: list = field(default_factory=list)
    prospect: float = math.inf
    #: when the search began (time.perf_counter) and how long the design phase took [s]
    t0: float = 0.0
    explore_wall_s: float = 0.0


class Calibrator:
    """Iterative calibration on the simulator (see the module docstring).

    Parameters
    ----------
    targets : dict
        Measured properties: the data-set keys, or any property an installed lab test declares
        (:func:`rocklab.runner.property_sources`).
    options : CalibrationOptions
        How to search (validated): the family, the seeds (at least 3 for a real calibration),
        the search and verification geometries, the tolerance and the budget.
    executor : concurrent.futures.Executor, optional
        Where seeds run (a process pool, or a dask ``Client.get_executor()``); serial if None.
    log : callable
        Where progress lines go.
    design, design_columns : optional
        A reach table other than the family's measured one, and its column names.
    workers : int
        How many lab tests the executor runs at once: packing seeds are added a worker-full
        at a time.
    """

    def __init__(self, targets: dict[str, float],
                 options: CalibrationOptions = CalibrationOptions(), *,
                 executor: Executor | None = None, log=print,
                 design: pd.DataFrame | None = None, design_columns: dict | None = None,
                 workers: int = 1):
        from rocklab.runner import property_sources

        # any property an installed lab test declares (a plugin's own, such as the point-load
        # plugin's direct_tensile_strength_mpa, as well as the data-set format's)
        produced = property_sources()
        self.targets = {k: float(v) for k, v in targets.items() if k in produced}
        self.options = options
        self.seeds = tuple(options.seeds)
        self.fidelity = options.fidelity
        self.confining_mpa = tuple(options.confining_mpa)
        self.tolerance_percent = options.tolerance_percent
        self.max_iterations = options.max_iterations or 8
        self.start = dict(options.start) if options.start is not None else None
        self.velocity = options.platen_velocity_m_s
        self.tests = options.tests
        self.model = options.model
        self.family = family(options.model)
        self.verify_fidelity = options.verify_geometry()
        self.verify_iterations = options.verify_iterations
        self.bridge_fidelity = options.bridge_geometry()
        self.bridge_iterations = options.bridge_iterations
        self.genesis = dict(options.genesis)
        self.executor = executor
        self.log = log
        self.design = design
        self.design_columns = design_columns
        self.workers = workers

    def programme(self) -> Programme:
        """The lab programme every evaluation runs: the tests that give the targets, the
        confinements and the platen speed of the options."""
        return Programme(self._tests(), self.confining_mpa, self.velocity)

    def _tests(self) -> tuple[str, ...]:
        """The lab tests that give the targets: each target's first producer among the installed
        tests (their ``produces`` declarations, :func:`rocklab.runner.property_sources`)."""
        if self.tests is not None:
            return self.tests
        from rocklab.runner import property_sources

        sources = property_sources()
        t: list[str] = []
        for key in sources:  # the data-set format's order: ucs, brazilian, triaxial
            if key in self.targets and sources[key][0][0] not in t:
                t.append(sources[key][0][0])
        return tuple(t)

    def evaluate(self, params: dict[str, float], fidelity: str | Fidelity | None = None,
                 stage: str = "search", seeds: tuple[int, ...] | None = None,
                 before: Evaluation | None = None, genesis: dict | None = None) -> Evaluation:
        """The programme's properties for ``params`` at ``fidelity`` (a rung's name or a
        :class:`Fidelity`), averaged over ``seeds`` (default the options'), on specimens made
        with ``genesis`` (default the options'); ``before``: an evaluation of the same
        parameters and geometry whose seeds are kept and extended."""
        return self.evaluate_many([(params, genesis)], fidelity, stage, seeds, before)[0]

    def evaluate_many(self, points: list[tuple[dict[str, float], dict | None]],
                      fidelity: str | Fidelity | None = None, stage: str = "search",
                      seeds: tuple[int, ...] | None = None,
                      before: Evaluation | None = None) -> list[Evaluation]:
        """:meth:`evaluate` of several ``(params, genesis)`` points, every seed of every point
        handed to the executor at once (a batch fills the workers)."""
        t0 = time.perf_counter()
        geometry = FIDELITIES[fidelity or self.fidelity] if not isinstance(fidelity, Fidelity) \
            else fidelity
        seeds = tuple(self.seeds if seeds is None else seeds)
        programme = self.programme()
        geneses = [dict(self.genesis if g is None else g) for _, g in points]
        specs = [programme.spec_data(self.model, params, s, geometry, g or None)
                 for (params, _), g in zip(points, geneses) for s in seeds]
        timed = self._collect(specs, self.options.store, programme.n_tests, geometry.name)
        runs = [props for props, _ in timed]
        wall = (time.perf_counter() - t0) / max(len(points), 1)
        out = []
        for k, ((params, _), g) in enumerate(zip(points, geneses)):
            per_seed = runs[k * len(seeds):(k + 1) * len(seeds)]
            timing = [t for _, t in timed[k * len(seeds):(k + 1) * len(seeds)]]
            these = seeds
            if before is not None:
                per_seed = list(before.per_seed) + per_seed
                timing = list(before.seed_timing) + timing
                these = tuple(before.seeds) + seeds
            ev = self._summarise(params, per_seed, these, geometry, programme, stage, g,
                                 wall + (before.wall_s if before is not None else 0.0))
            ev.seed_timing = timing
            out.append(ev)
        return out

    def _collect(self, specs: list[dict], store: str | None, tests_each: int, geometry: str,
                 every_s: float = 20.0, heartbeat_s: float = 300.0) -> list:
        """:func:`_timed_seed` of every spec (on the executor when there is one), in the specs'
        order, with progress lines while they run: how many seed programmes are done, at most
        every ``every_s`` seconds when one has finished, and every ``heartbeat_s`` seconds
        while none has (a long verification is not silent; a fast batch says nothing). A
        programme that fails cancels those not started and raises, as ``Executor.map`` does."""
        n = len(specs)
        t0 = last = time.perf_counter()

        def line(k: int) -> None:
            self.log(f"  {k} of {n} seed programmes done ({k * tests_each} lab tests at "
                     f"{geometry}, {time.perf_counter() - t0:.0f} s)")

        if self.executor is None:  # in this process: a line between programmes only
            out = []
            for d in specs:
                out.append(_timed_seed(d, store))
                if time.perf_counter() - last >= every_s and len(out) < n:
                    last = time.perf_counter()
                    line(len(out))
            return out
        from concurrent.futures import FIRST_COMPLETED, wait

        futures = [self.executor.submit(_timed_seed, d, store) for d in specs]
        pending, logged = set(futures), 0
        while pending:
            done, pending = wait(pending, timeout=min(every_s, heartbeat_s),
                                 return_when=FIRST_COMPLETED)
            for f in done:
                if f.exception() is not None:
                    for other in pending:
                        other.cancel()
                    f.result()
            k, now = n - len(pending), time.perf_counter()
            if pending and ((k > logged and now - last >= every_s) or now - last >= heartbeat_s):
                line(k)
                last, logged = now, k
        return [f.result() for f in futures]

    def _summarise(self, params, per_seed, seeds, geometry, programme, stage, genesis,
                   wall) -> Evaluation:
        keys = per_seed[0].keys()
        mean = {k: float(np.mean([r[k] for r in per_seed])) for k in keys}
        spread = {k: float(np.std([r[k] for r in per_seed], ddof=1)) if len(per_seed) > 1 else 0.0
                  for k in keys}
        failure = {k[4:]: mean.pop(k) for k in list(mean) if k.startswith("ucs_crack")
                   or k.startswith("ucs_n_cracks")}
        for k in list(spread):
            if k.startswith("ucs_crack") or k.startswith("ucs_n_cracks"):
                spread.pop(k)
        if failure:
            # the macroscopic fracture is what forms after the peak (failure_pattern)
            failure["localized"] = bool(failure.get("crack_localization_post_peak", 0.0)
                                        >= LOCALIZED_INDEX)
        n_tests = len(seeds) * programme.n_tests
        return Evaluation(dict(params), mean, spread, per_seed, n_tests, wall,
                          fidelity=geometry.name, model=self.model, failure=failure,
                          stage=stage, seeds=tuple(seeds),
                          geometry_mm={"rect_width_mm": geometry.rect_width_mm,
                                       "rect_length_mm": geometry.rect_length_mm,
                                       "disk_diameter_mm": geometry.disk_diameter_mm},
                          genesis=dict(genesis))

    # -- scoring -----------------------------------------------------------------------------
    def _score(self, ev: Evaluation) -> float:
        """Worst error [%] over the targets that decide: every target not shown unreachable
        (inf for an implausible result)."""
        if not _plausible(ev):
            return math.inf
        err = {k: abs(v) for k, v in errors_percent(ev.mean, self.targets).items()}
        deciding = [e for k, e in err.items() if k not in self.unreachable] or list(err.values())
        return max(deciding) if deciding else math.inf

    def _log_eval(self, label: str, ev: Evaluation) -> None:
        err = errors_percent(ev.mean, self.targets)
        self.log(f"{label} ({self.model}, {ev.fidelity}): " + ", ".join(
            f"{k} {ev.mean[k]:.4g} ({e:+.1f} %)" for k, e in err.items())
            + ("" if _plausible(ev) else " [implausible: not used]"))

    def run(self) -> CalibrationResult:
        """Calibrate: the options' search (surrogate or Newton) at the search fidelity, then the
        verification at its geometry."""
        if self.options.search == "surrogate":
            return self._run_surrogate()  # finish() times it (it also ends --model auto)
        t0 = time.perf_counter()
        result = self._run_newton()
        result.wall_s, result.workers = time.perf_counter() - t0, int(self.workers)
        return result

    # -- the surrogate search -------------------------------------------------------------------
    def _space(self) -> list[tuple[str, str, float, float, bool]]:
        """The searched variables: ``(name, kind, lo, hi, log)``, kind ``shape`` (a family
        shape parameter, its ratio to ``ratio_to`` for ratio parameters) or ``genesis``."""
        space = []
        for sp in self.family.shape:
            if sp.design_range is None:
                continue
            lo, hi = sp.design_range
            log = sp.log and lo > 0
            space.append((sp.name, "shape", lo, hi, log))
        if self.options.search_genesis:
            for name, (lo, hi) in self.family.genesis.items():
                if name not in self.genesis:
                    space.append((name, "genesis", float(lo), float(hi), False))
        return space

    def _point(self, u: np.ndarray, base: dict[str, float], space) -> tuple[dict, dict]:
        """(params, genesis) of the unit-cube point ``u`` (moduli and strengths as in ``base``)."""
        params, genesis = dict(base), dict(self.genesis)
        ratio_to = {sp.name: sp.ratio_to for sp in self.family.shape}
        values = _point_values(u, space)
        for name, kind, *_ in space:
            v = values[name]
            if kind == "genesis":
                genesis[name] = float(v)
            elif ratio_to.get(name):
                params[name] = float(v) * params[ratio_to[name]]
            else:
                params[name] = float(v)
        for tied, source in self.family.ties.items():
            if source in params:
                params[tied] = params[source]
        return self._clip(params), genesis

    def _responses(self, ev: Evaluation) -> dict[str, float]:
        from rocklab.analysis.surrogate import responses_of

        return responses_of(ev.mean, ev.params, self.family.moduli[0], self.family.strengths[0])

    def _run_surrogate(self) -> CalibrationResult:
        """The unattended search (:mod:`rocklab.analysis.surrogate`): :meth:`explore` (a Sobol'
        design over the family's shape and genesis parameters at the search fidelity, Gaussian
        processes of the dimensionless responses, the reach), then :meth:`finish` (batches where
        the worst error is expected lowest; the best predicted point with the moduli and
        strengths of the exact scalings; at the verification geometry, the measured offset of
        the responses corrects the surrogate and the point is chosen again, until the tolerance
        holds on the confidence interval of the mean or the corrections are spent)."""
        self.explore()
        return self.finish()

    def explore(self, design_points: int | None = None) -> float:
        """The design phase: ``design_points`` (default the options', else 4 per searched
        parameter) Sobol' points at the search fidelity, the surrogate fitted to them and the
        reach measured. Returns the prospect: the surrogate's lowest predicted worst error [%]
        over every target (reachable or not) after the exact scalings, which is what
        ``--model auto`` compares families by (:func:`choose_family`)."""
        from rocklab.analysis.surrogate import unit_design

        space = self._space()
        d = len(space)
        n0 = design_points or self.options.design_points or 4 * d
        budget = self.options.max_iterations or n0 + 3 * self.options.batch_size
        n0 = max(3, min(n0, budget))  # the budget holds the design too
        self._state = st = _SearchState(space=space, budget=budget, base=self._clip(
            dict(self.start or self.family.start(self.targets))), t0=time.perf_counter())
        self.unreachable = set()
        st.deciding = list(self.targets)
        self.log(f"{self.model}: a design of {n0} points over "
                 f"{', '.join(n for n, *_ in space)} at {self.fidelity} fidelity, "
                 f"then batches of {self.options.batch_size} up to {budget} evaluations")
        self._run_points(unit_design(n0, d, seed=self.seeds[0]), "design")
        st.surrogate = self._fit()
        st.notes = self._reach(st.surrogate, st.history, space)
        st.deciding = [k for k in self.targets if k not in self.unreachable] \
            or list(self.targets)
        _, _, everything = self._best_point(st.surrogate, list(self.targets))
        st.prospect = 100.0 * everything
        st.explore_wall_s = time.perf_counter() - st.t0
        return st.prospect

    def design_result(self) -> CalibrationResult:
        """After :meth:`explore` alone (a family ``--model auto`` did not choose): its design as
        a result, the best design point as ``final``, not converged, no verification."""
        st = self._state
        best = min(st.history, key=lambda e: e.score)
        res = CalibrationResult(self.targets, best, list(st.history), st.notes,
                                sum(e.n_tests for e in st.history), False, self.fidelity,
                                self.seeds, self.model, tuple(sorted(self.unreachable)))
        res.wall_s, res.workers = st.explore_wall_s, int(self.workers)
        return res

    def _scaled_score(self, ev: Evaluation) -> float:
        """The worst error [%] the evaluation's point gives after the exact scalings (its moduli
        and strengths rescaled onto the targets: :func:`rocklab.analysis.surrogate.worst_error`
        of its dimensionless responses), over the deciding targets; inf if implausible."""
        from rocklab.analysis.surrogate import worst_error

        if not _plausible(ev):
            return math.inf
        r = self._responses(ev)
        return 100.0 * float(worst_error({k: np.array(v) for k, v in r.items()}, self.targets,
                                         self._state.deciding))

    def _run_points(self, units: np.ndarray, label: str) -> None:
        st = self._state
        evs = self.evaluate_many([self._point(u, st.base, st.space) for u in units])
        for u, ev in zip(units, evs):
            ev.phase = label
            st.U.append(u)
            st.history.append(ev)
            ev.score = self._scaled_score(ev)
            self.log(f"{label} {len(st.history)} ({self.model}, {ev.fidelity}): worst error "
                     f"after scaling {ev.score:.1f} % ({_fmt_point(u, st.space)})")

    def _fit(self):
        from rocklab.analysis.surrogate import RESPONSES, Surrogate

        st = self._state
        z = np.array(st.U)
        rows = [self._responses(e) if _plausible(e) else {} for e in st.history]
        y = {k: np.array([r.get(k, math.nan) for r in rows]) for k in RESPONSES}
        return Surrogate(seed=len(st.history)).fit(z, y)

    def _best_point(self, sur, keys: list[str], center: np.ndarray | None = None,
                    radius: float = 1.0) -> tuple[np.ndarray, dict, float]:
        """The point of the searched box (8192 quasi-random candidates and the evaluated
        points) where the surrogate's predicted worst error over ``keys`` is lowest: the unit
        point, the predicted responses there, and that worst error (a fraction). With
        ``center``, only the trust region: the box of half-width ``radius`` (unit-cube
        coordinates) about it, the centre itself among the candidates."""
        from rocklab.analysis.surrogate import worst_error

        rng = np.random.default_rng(0)
        d = len(self._state.space)
        done = np.array(self._state.U)
        cand = rng.random((8192, d))
        if center is not None:
            lo, hi = np.clip(center - radius, 0.0, 1.0), np.clip(center + radius, 0.0, 1.0)
            cand = np.vstack([center[None, :], lo + (hi - lo) * cand])
            done = done[np.all(np.abs(done - center) <= radius, axis=1)]
        cand = np.vstack([cand, done]) if len(done) else cand
        mean, _ = sur.predict(cand)
        worst = worst_error(mean, self.targets, keys)
        i = int(np.argmin(worst))
        return cand[i], {k: float(v[i]) for k, v in mean.items()}, float(worst[i])

    def finish(self) -> CalibrationResult:
        """After :meth:`explore`: the batches up to the budget, the surrogate's optimum and the
        verification (class docstring of :meth:`_run_surrogate`)."""
        from rocklab.analysis.surrogate import choose_batch, scaled_params

        st = self._state
        space, base, history, U = st.space, st.base, st.history, st.U
        surrogate, notes, deciding, budget = st.surrogate, st.notes, st.deciding, st.budget
        while len(history) < budget:
            batch, expected = choose_batch(surrogate, self.targets, deciding, np.array(U),
                                           min(self.options.batch_size, budget - len(history)),
                                           seed=len(history))
            if len(batch) == 0:
                break
            self._run_points(batch, "batch")
            surrogate = st.surrogate = self._fit()
            best_pred = float(np.min(expected)) * 100.0
            if min(e.score for e in history) <= 0.5 * self.tolerance_percent and \
                    best_pred <= 0.5 * self.tolerance_percent:
                break  # the shape is found to well inside the tolerance: go and verify
        n_tests = sum(e.n_tests for e in history)

        def at(u: np.ndarray, r: dict) -> tuple[dict, dict]:
            params, genesis = self._point(u, base, space)
            params = scaled_params(params, r, self.targets, deciding, self.family.moduli,
                                   self.family.strengths)
            for tied, source in self.family.ties.items():
                if source in params:
                    params[tied] = params[source]
            return self._clip(params), genesis

        u, r, _ = self._best_point(surrogate, deciding)
        params, genesis = at(u, r)
        final = self.evaluate(params, genesis=genesis, stage="search")
        final.score = self._score(final)
        final.phase = "optimum"
        history.append(final)
        n_tests += final.n_tests
        self._log_eval("surrogate optimum", final)
        # the surrogate can be wrong where it predicts best (a sparse design, noisy points):
        # when a point the search measured does better than the optimum's own evaluation (the
        # same seeds and fidelity), that point at its exact scalings is what is verified, and
        # the multi-fidelity offset is taken there
        scores = [e.score for e in history[:len(U)]]
        best = int(np.argmin(scores)) if scores else -1
        if best >= 0 and scores[best] < final.score:
            u = np.asarray(U[best])
            params, genesis = at(u, self._responses(history[best]))
            self.log(f"{history[best].phase or 'point'} {best + 1} measured a worst error of "
                     f"{scores[best]:.1f} % after scaling, the surrogate optimum "
                     f"{final.score:.1f} %: the verification starts at point {best + 1}")
        verified = None
        if self.verify_fidelity is not None:
            # the rungs the corrections iterate at: the bridge (if any), then the verification
            # geometry; each rung's offset is learned afresh from its own evaluations, starting
            # at the point the rung before it corrected to
            rungs = [(self.verify_fidelity, self.verify_iterations, "verify")]
            if self.bridge_fidelity is not None:
                rungs.insert(0, (self.bridge_fidelity, self.bridge_iterations, "bridge"))
            k_verify = 0
            for geometry, iterations, stage in rungs:
                latest = None
                # the trust region the corrections move in (model management of a cheap model
                # by an expensive one, Alexandrov, Dennis, Lewis & Torczon 1998): the offset is
                # the one measured at the rung's best evaluation after the exact scalings (the
                # region's centre), which makes the corrected surrogate exact there and holds
                # only near it, so a correction moves at most ``radius`` of each parameter's
                # range from that centre, half as far after a verification that did not improve
                center, radius, rung_best = u, TRUST_RADIUS, math.inf
                center_ev: Evaluation | None = None
                rung_evs: list[Evaluation] = []
                rung_u: list[np.ndarray] = []  # the unit point each of rung_evs was taken at
                missed = 0  # verifications at this rung that did not improve on its best
                for k in range(iterations + 1):
                    # a later evaluation at a rung starts on the seeds the previous one needed:
                    # the comparison is paired and their spread is already known
                    ev = self.evaluate(params, fidelity=geometry, stage=stage, genesis=genesis,
                                       seeds=latest.seeds if latest is not None
                                       else self._worker_full_seeds())
                    if stage == "verify":
                        # the answer: seeds added while a standard error exceeds half the
                        # tolerance. The bridge is a stepping stone whose offset only steers
                        # the next point, so it keeps its first (worker-full) seeds
                        ev, extra = self._add_seeds(ev)
                    n_tests += ev.n_tests
                    ev.score = self._score(ev)
                    history.append(ev)
                    rung_evs.append(ev)
                    rung_u.append(np.array(u, dtype=float))
                    latest = ev
                    # judged after the exact scalings: the next point's moduli and strengths
                    # are rescaled from the centre's offset anyway, so a point is as good as
                    # its shape (nu, theta, the strength ratios)
                    scaled = self._scaled_score(ev)
                    improved = scaled < rung_best
                    if improved:
                        center, rung_best, center_ev = u, scaled, ev
                    else:
                        radius *= 0.5
                        missed += 1
                    if stage == "bridge":
                        self._log_eval(f"bridge {k + 1} ({geometry.name})", ev)
                        if self._within(ev):
                            self.log(f"bridge: every target's mean is within the tolerance at "
                                     f"{geometry.name}: on to the verification geometry")
                            break
                    else:
                        k_verify += 1
                        self._log_eval(f"verification {k_verify}", ev)
                        if verified is None or ev.score < verified.score:
                            verified = ev
                        holds = self._holds(ev)
                        unresolved = not holds and self._within_unresolvable(ev)
                        if unresolved:
                            self.log(f"verification: every target is within the tolerance on "
                                     f"the mean of {len(ev.seeds)} seeds, but the seed scatter "
                                     "keeps a 95 % interval wider than it at --max-seeds; a "
                                     "correction could not be told from that noise, so none "
                                     "is made")
                        if holds or unresolved or k == iterations:
                            break
                    # the rung's responses less the cheap surrogate's at the same point: the
                    # multi-fidelity offset (module docstring of rocklab.analysis.surrogate),
                    # the centre's. Its gradient is taken from the rung's other measured
                    # points too (the secant, Surrogate.correct), so that the corrected
                    # surrogate is exact where this geometry was measured, not only at the
                    # centre: at the verification geometry, whose evaluations carry seeds
                    # until each standard error is below half the tolerance (a secant divides
                    # the points' noise by the step between them), and at the bridge once its
                    # constant offset has mispredicted (an evaluation that did not improve);
                    # the bridge's points keep their first, worker-full seeds
                    secant = stage == "verify" or missed > 0
                    others = [(uu, self._responses(e)) for uu, e in zip(rung_u, rung_evs)
                              if secant and e is not center_ev and math.isfinite(e.score)
                              and _plausible(e) and np.max(np.abs(uu - center)) > 1e-9]
                    if center_ev is None:
                        surrogate.offset, surrogate.offset_slope = {}, {}
                    else:
                        surrogate.correct(center, self._responses(center_ev), others)
                    if improved and missed and ev.score - scaled > 0.5 * self.tolerance_percent:
                        # once the corrected surrogate has mispredicted at this geometry (a
                        # verification that did not improve), and the exact scalings alone would
                        # bring the new centre from its measured worst error to its scaled one:
                        # take that step first; it needs no surrogate (the corrected one is exact
                        # at the centre, so these are the centre's own responses) and moves no
                        # shape parameter
                        u = center
                        r = {n: float(v[0]) for n, v in surrogate.predict(center[None, :])[0]
                             .items()}
                        params, genesis = at(u, r)
                        if not any(_same_point(params, genesis, e) for e in rung_evs):
                            self.log(f"{stage} correction {k + 1}: the best point on its exact "
                                     f"scalings ({ev.score:.1f} % as measured, {scaled:.1f} % "
                                     "after the scalings)")
                            if stage == "bridge" and k == iterations:
                                break
                            continue
                    u, r, predicted = self._best_point(surrogate, deciding, center, radius)
                    params, genesis = at(u, r)
                    # a proposal this rung has measured would re-run its programme on the same
                    # seeds: look closer about the centre instead (no lab test is run for it)
                    while (seen := any(_same_point(params, genesis, e) for e in rung_evs)) \
                            and radius > TRUST_RADIUS_MIN:
                        radius *= 0.5
                        u, r, predicted = self._best_point(surrogate, deciding, center, radius)
                        params, genesis = at(u, r)
                    if seen:
                        self.log(f"{stage}: the corrected surrogate expects nothing better than "
                                 f"the points measured here (best {rung_best:.1f} % after the "
                                 f"exact scalings) down to {radius:.3g} of each parameter's "
                                 "range: no further correction here")
                        break
                    gradient = (f"; the offset's gradient from {len(others)} measured "
                                f"point{'s' if len(others) > 1 else ''} beside it"
                                if surrogate.offset_slope else "")
                    self.log(f"{stage} correction {k + 1}: within {radius:.3g} of each "
                             f"parameter's range about the rung's best point ({rung_best:.1f} % "
                             f"after the exact scalings){gradient}; the corrected surrogate "
                             f"predicts {100.0 * predicted:.1f} % there")
                    if stage == "bridge" and k == iterations:
                        break  # the last correction the bridge teaches: verify there
        final_ev = verified or final
        converged = self._holds(final_ev)
        err = errors_percent(final_ev.mean, self.targets)
        missed = [k for k in self.targets if k in self.unreachable
                  or abs(err.get(k, math.inf)) > self.tolerance_percent]
        result = CalibrationResult(self.targets, final, history, notes, n_tests, converged,
                                   self.fidelity, self.seeds, self.model,
                                   tuple(sorted(self.unreachable)),
                                   self.on_bounds(final_ev.params), verified,
                                   dict(final_ev.genesis))
        result.tradeoff = {k: self._front(surrogate, k, space) for k in missed
                           if k != "young_gpa"}
        result.wall_s, result.workers = time.perf_counter() - st.t0, int(self.workers)
        result.sensitivities = self._sensitivities(surrogate, space, u)
        return result

    def _sensitivities(self, surrogate, space, u: np.ndarray) -> dict:
        """calibration.json's ``sensitivities``: the method, the searched parameters (name,
        kind, range, log, ratio_to), the optimum they are taken at and, per response,
        :func:`rocklab.analysis.surrogate.sensitivities`."""
        from rocklab.analysis.surrogate import SENSITIVITY_METHOD, sensitivities

        ratio_to = {sp.name: sp.ratio_to for sp in self.family.shape}
        names = [name for name, *_ in space]
        return {"method": SENSITIVITY_METHOD,
                "parameters": [{"name": name, "kind": kind, "range": [lo, hi], "log": bool(log),
                                "ratio_to": ratio_to.get(name)}
                               for name, kind, lo, hi, log in space],
                "optimum": _point_values(u, space),
                "responses": sensitivities(surrogate, names, u)}

    def _front(self, surrogate, target: str, space, n: int = 8192) -> list[dict]:
        """The trade-off of a target that is missed: the surrogate's (corrected) predictions over
        the searched box, the points where no other target's error can fall without this one's
        rising (a Pareto front of this target's error, a strength's with the UCS on its target,
        against the worst of the others after the exact scalings), at most 12, ordered by this
        target's error. For Barun's C against theta it runs along the envelope's intercept
        ratio R."""
        from rocklab.analysis.surrogate import worst_error

        rng = np.random.default_rng(2)
        cand = rng.random((n, len(space)))
        mean, _ = surrogate.predict(cand)
        others = [k for k in self.targets if k not in (target, "young_gpa")]
        t = self.targets
        if target == "tensile_strength_mpa" and "log_ucs_over_ts" in mean:
            own = np.abs(np.exp(-mean["log_ucs_over_ts"]) * t["ucs_mpa"] / t[target] - 1.0)
        elif target == "cohesion_mpa" and "log_c_over_ucs" in mean:
            own = np.abs(np.exp(mean["log_c_over_ucs"]) * t["ucs_mpa"] / t[target] - 1.0)
        elif target in mean:
            own = np.abs(mean[target] / t[target] - 1.0)
        else:
            return []
        rest = worst_error(mean, self.targets, others)
        order = np.lexsort((rest, own))
        front, best_rest = [], math.inf
        for i in order:
            if rest[i] < best_rest - 1e-9:
                best_rest = float(rest[i])
                front.append(i)
        step = max(1, len(front) // 12)
        return [{"target_error_percent": 100.0 * float(own[i]),
                 "others_worst_percent": 100.0 * float(rest[i]),
                 "point": _point_values(cand[i], space)} for i in front[::step][:12]]

    def _holds(self, ev: Evaluation) -> bool:
        """The tolerance holds on the confidence interval of the mean: every deciding target's
        |error| plus 1.96 standard errors (in % of the target) is within the tolerance."""
        if not _plausible(ev):
            return False
        err = errors_percent(ev.mean, self.targets)
        se = ev.stderr
        for k, t in self.targets.items():
            if k in self.unreachable or k not in err:
                continue
            if abs(err[k]) + 1.96 * 100.0 * se.get(k, 0.0) / abs(t) > self.tolerance_percent:
                return False
        return True

    def _within_unresolvable(self, ev: Evaluation) -> bool:
        """Every deciding target's mean is within the tolerance, and the evaluation already has
        ``options.max_seeds`` seeds, so its interval cannot be narrowed further: the point is as
        good as the seed scatter lets a calibration tell (e.g. nu at the paper's geometry, seed
        sd ~8 % of Barun's: at 8 seeds the 95 % half-width is ~5 %, the whole tolerance)."""
        return len(ev.seeds) >= self.options.max_seeds and self._within(ev)

    def _within(self, ev: Evaluation) -> bool:
        """Every deciding target's mean (a point estimate, no interval) is within the
        tolerance."""
        if not _plausible(ev):
            return False
        err = errors_percent(ev.mean, self.targets)
        return all(abs(err[k]) <= self.tolerance_percent for k in self.targets
                   if k not in self.unreachable and k in err)

    def _reach(self, surrogate, history: list[Evaluation], space) -> list[dict]:
        """What the design reached, over every searched parameter: each dimensionless target
        against the range of the surrogate's mean over the searched box and of the measured
        points; a target outside both is unreachable (a measured fact of this family at this
        fidelity, not a table of another code). Sets ``self.unreachable``."""
        measured = [self._responses(e) for e in history if _plausible(e)]
        if len(measured) < 2 * len(space) + 2:
            # a handful of points maps no reach: nothing is called unreachable on it
            self.log(f"{self.model}: {len(measured)} design points are too few to map the "
                     f"reach over {len(space)} parameters (at least {2 * len(space) + 2}): "
                     "every target decides")
            return []
        rng = np.random.default_rng(1)
        cand = rng.random((8192, len(space)))
        mean, sd = surrogate.predict(cand)
        t = self.targets
        want = {}
        if "poisson" in t:
            want["poisson"] = ("poisson", t["poisson"], lambda v: v)
        if "friction_angle_deg" in t:
            want["friction_angle_deg"] = ("friction_angle_deg", t["friction_angle_deg"],
                                          lambda v: v)
        if "ucs_mpa" in t and "tensile_strength_mpa" in t:
            want["tensile_strength_mpa"] = ("log_ucs_over_ts",
                                            t["ucs_mpa"] / t["tensile_strength_mpa"], np.exp)
        if "ucs_mpa" in t and "cohesion_mpa" in t:
            want["cohesion_mpa"] = ("log_c_over_ucs", t["cohesion_mpa"] / t["ucs_mpa"], np.exp)
        notes = []
        tol = self.tolerance_percent / 100.0
        for target, (resp, value, back) in want.items():
            vals = [back(np.asarray(mean[resp]))] if resp in mean else []
            vals += [back(np.asarray([m[resp] for m in measured if resp in m]))]
            vals = np.concatenate([np.ravel(v) for v in vals if np.size(v)])
            if not vals.size:
                continue
            lo, hi = float(vals.min()), float(vals.max())
            # the noise margin: design points of a few packing seeds scatter (tiny specimens:
            # 10-20 % seed sd), so the surrogate's mean alone understates what the family
            # reaches. A target is out of reach only outside the surrogate's 95 % predictive
            # band (its sd includes the fitted white noise of one evaluation) as well.
            band_lo, band_hi = lo, hi
            if resp in mean:
                band_lo = min(lo, float(np.min(back(mean[resp] - REACH_Z * sd[resp]))))
                band_hi = max(hi, float(np.max(back(mean[resp] + REACH_Z * sd[resp]))))
            ok = band_lo * (1 - tol) <= value <= band_hi * (1 + tol)
            name = {"log_ucs_over_ts": "UCS/TS", "log_c_over_ucs": "C/UCS"}.get(resp, resp)
            notes.append({"target": target, "response": name, "value": value,
                          "reach_range": [lo, hi], "reach_band": [band_lo, band_hi],
                          "reachable": bool(ok),
                          "why": f"{name} {value:.4g}: the {self.model} design over "
                                 f"{', '.join(n for n, *_ in space)} at {self.fidelity} "
                                 f"fidelity reached {lo:.4g}-{hi:.4g} (95 % band "
                                 f"{band_lo:.4g}-{band_hi:.4g})" +
                                 ("" if ok else "; out of reach, it does not decide")})
            if not ok:
                self.unreachable.add(target)
                self.log(f"not reachable ({self.model}): {notes[-1]['why']}")
        return notes

    def _run_newton(self) -> CalibrationResult:
        design, columns = self.design, self.design_columns
        notes: list[dict] = []
        if design is None and self.genesis:
            # the reach tables were measured on the default genesis: they are no evidence for
            # specimens made otherwise (another installation gap changes UCS/TS twofold)
            self.log(f"the measured reach table of {self.model} is for the default specimen "
                     f"genesis, not {self.genesis}: every target decides")
        elif design is None:
            # what this family reaches with rocklab's engine, not PFC's Table 5
            design = family_design(self.model)
            columns = {k: k for k in TARGET_KEYS}
            if design is None:
                self.log(f"no measured reach table for {self.model}: every target decides")
        if design is not None:
            notes = reachability(self.targets, design, columns)
        for n in notes:
            if not n["reachable"]:
                self.log(f"not reachable ({self.model}): {n['why']}")
        # a target shown unreachable no longer decides which evaluation wins. Only the two
        # structural limits count (UCS/TS, and the envelope intercept that ties UCS, theta and
        # C); a design's range of one property is not the family's (the search may leave it)
        self.unreachable = self._structural_unreachable(design, columns, [])
        params = self._clip(dict(self.start or self.family.start(self.targets)))
        history: list[Evaluation] = []
        n_tests = 0
        best: Evaluation | None = None
        converged = False
        self._radius = 1.0
        self._probing = False
        for it in range(self.max_iterations):
            ev = self.evaluate(params)
            ev.phase = "newton"
            n_tests += ev.n_tests
            history.append(ev)
            ev.score = self._score(ev)
            self._log_eval(f"iteration {it + 1}", ev)
            if best is None or ev.score < best.score:
                best = ev
            elif len(history) > 1 and not self._probing:
                # a worse Newton trial (not a finite-difference probe): shrink the trust region
                # around the best point
                self._radius *= 0.5
            if ev.score <= self.tolerance_percent:
                converged = True
                break
            params = self._update(best, history)
        # the search's own evaluations are evidence too: a limit one of them crossed is no limit
        self.unreachable = self._structural_unreachable(design, columns, history)
        unreachable = self.unreachable
        for e in history:
            e.score = self._score(e)
        best = min(history, key=lambda e: e.score)
        converged = best.score <= self.tolerance_percent
        verified = None
        if self.verify_fidelity is not None and best is not None:
            verified, extra = self._verify(best, history)
            n_tests += extra
        final = verified or best
        return CalibrationResult(self.targets, best, history, notes, n_tests,
                                 converged if verified is None else self._score(verified)
                                 <= self.tolerance_percent,
                                 self.fidelity, self.seeds, self.model, tuple(sorted(unreachable)),
                                 self.on_bounds(final.params), verified, dict(self.genesis))

    def _structural_unreachable(self, design, columns, history) -> set[str]:
        """Targets that no evidence reaches: TS when UCS/TS lies outside what the design and the
        evaluations gave, C when UCS, theta and C cannot be met together (intercept check).
        Without a measured reach table nothing is shown unreachable: the search's own
        evaluations can widen a family's reach, but one search path does not map it."""
        if design is None:
            return set()
        rows = [{k: e.mean.get(k, math.nan) for k in TARGET_KEYS}
                for e in history if _plausible(e)]
        frames = [pd.DataFrame(rows)] if rows else []
        if design is not None:
            cols = columns or {k: k for k in TARGET_KEYS}
            frames.append(pd.DataFrame({k: design[c] for k, c in cols.items() if c in design}))
        if not frames:
            return set()
        evidence = pd.concat(frames, ignore_index=True)
        notes = reachability(self.targets, evidence, {k: k for k in TARGET_KEYS},
                             margin=self.tolerance_percent / 100.0)
        out = set()
        for n in notes:
            if n["reachable"]:
                continue
            if n["target"] == "ucs_theta_cohesion":
                out.add("cohesion_mpa")
            elif n["target"] == "ucs_over_ts":
                out.add("tensile_strength_mpa")
        return out

    def _verify(self, best: Evaluation, history: list[Evaluation]) -> tuple[Evaluation, int]:
        """Evaluate the best search result at the verification geometry and correct its moduli
        and strengths by their exact scalings (the shape is kept): a smaller specimen has other
        absolute values but nearly the same ratios (the size effect). Each correction scales
        from the latest verification; the best verification is kept."""
        params = dict(best.params)
        n_tests = 0
        out = None
        latest = None
        for k in range(self.verify_iterations + 1):
            if k == 0 and self.verify_fidelity.name == best.fidelity:
                ev = best  # already evaluated at that geometry with these seeds
            else:
                ev = self.evaluate(params, fidelity=self.verify_fidelity, stage="verify")
                n_tests += ev.n_tests
                ev.score = self._score(ev)
                history.append(ev)
                self._log_eval(f"verification {k + 1}", ev)
            latest = ev
            if out is None or ev.score < out.score:
                out = ev
            if ev.score <= self.tolerance_percent or k == self.verify_iterations:
                break
            params = self._scale(latest, dict(latest.params))
        more, extra = self._add_seeds(out)
        if more is not out:
            history.append(more)
            self._log_eval(f"verification with {len(more.seeds)} seeds", more)
        return more, n_tests + extra

    def _worker_full_seeds(self) -> tuple[int, ...]:
        """The first verification's packing seeds: the search's, and more up to a multiple of
        the workers (at most ``max_seeds``), so that no worker waits while the others run the
        costliest programmes of the calibration (3 seeds on 2 workers take two rounds either
        way; the fourth costs no wall time)."""
        seeds = list(self.seeds)
        w = max(1, int(self.workers))
        want = min(self.options.max_seeds, -(-len(seeds) // w) * w)
        nxt = max(seeds) + 1
        while len(seeds) < want:
            seeds.append(nxt)
            nxt += 1
        return tuple(seeds)

    def _add_seeds(self, ev: Evaluation) -> tuple[Evaluation, int]:
        """``ev`` with packing seeds added, one at a time up to ``options.max_seeds``, while the
        standard error of a deciding target's mean exceeds half the tolerance (so that the
        reported error is not the seed noise)."""
        n_tests = 0
        half = 0.5 * self.tolerance_percent

        def noisy(e: Evaluation) -> list[str]:
            if len(e.seeds) < 2:  # one seed has no standard error: it is not known to be small
                return [k for k in self.targets if k not in self.unreachable]
            se = e.stderr
            return [k for k, v in self.targets.items() if k not in self.unreachable
                    and k in se and 100.0 * se[k] / abs(v) > half]

        def needed(e: Evaluation, keys: list[str]) -> int:
            """Seeds to add: the count at which the noisiest target's standard error, at its
            present sd, falls to half the tolerance (se ~ sd / sqrt(n)), at least one and at
            least a worker-full, at most up to max_seeds."""
            n = len(e.seeds)
            room = self.options.max_seeds - n
            if n < 2:
                return min(room, max(1, self.workers))
            se = e.stderr
            ratio = max(100.0 * se[k] / abs(self.targets[k]) / half for k in keys)
            want = math.ceil(n * ratio ** 2) - n
            return min(room, max(1, self.workers, want))

        while (keys := noisy(ev)) and len(ev.seeds) < self.options.max_seeds:
            first = max(ev.seeds) + 1
            add = tuple(range(first, first + needed(ev, keys)))
            self.log(f"adding packing seed{'s' if len(add) > 1 else ''} "
                     f"{', '.join(map(str, add))}: the standard error of "
                     f"{', '.join(keys)} exceeds half the tolerance")
            nxt = self.evaluate(ev.params, fidelity=Fidelity(ev.fidelity, **ev.geometry_mm),
                                stage=ev.stage, seeds=add, before=ev, genesis=ev.genesis)
            n_tests += nxt.n_tests - ev.n_tests
            nxt.score = self._score(nxt)
            ev = nxt
        return ev, n_tests

    # -- steps -----------------------------------------------------------------------------
    def _clip(self, params: dict[str, float]) -> dict[str, float]:
        bounds = self.family.bounds()
        out = dict(params)
        for k, v in params.items():
            if k in bounds and isinstance(v, float):
                lo, hi = bounds[k]
                out[k] = min(max(v, lo), hi)
        return out

    def on_bounds(self, params: dict[str, float], rel: float = 1e-6) -> dict[str, list]:
        """Parameters that ended on a physical bound: ``{name: [value, lo, hi]}``."""
        bounds = self.family.bounds()
        out = {}
        for k, v in params.items():
            if k in bounds and isinstance(v, (int, float)):
                lo, hi = bounds[k]
                tol = rel * max(abs(lo), abs(hi), 1.0) if math.isfinite(lo) and math.isfinite(hi) \
                    else rel * max(abs(v), 1.0)
                if abs(v - lo) <= tol or abs(v - hi) <= tol:
                    out[k] = [float(v), lo, hi]
        return out

    def _scale(self, ev: Evaluation, p: dict[str, float]) -> dict[str, float]:
        """Exact scalings: the moduli for E, the strengths by the balanced factor."""
        t = self.targets
        if "young_gpa" in t and "young_gpa" in ev.mean:
            s = t["young_gpa"] / ev.mean["young_gpa"]
            for k in self.family.moduli:
                p[k] *= s
        s, _ = balanced_targets(t, ev.mean)
        for k in self.family.strengths:
            p[k] *= s
        return self._clip(p)

    def targets_derived(self, base: Evaluation | None = None) -> dict[str, float]:
        t = dict(self.targets)
        if "ucs_mpa" in t and "tensile_strength_mpa" in t:
            t["ucs_over_ts"] = t["ucs_mpa"] / t["tensile_strength_mpa"]
        if base is not None and "friction_angle_deg" in t:
            _, theta = balanced_targets(self.targets, base.mean)
            if theta is not None:
                t["friction_angle_deg"] = theta
        return t

    def _search_value(self, sp: ShapeParam, params: dict[str, float]) -> float:
        v = params[sp.name] / params[sp.ratio_to] if sp.ratio_to else params[sp.name]
        return math.log(v) if sp.log else v

    def _shape_step(self, history: list[Evaluation]) -> dict:
        """Newton step on the dimensionless parameters with a least-squares Jacobian.

        The first evaluations probe one parameter at a time (finite differences); afterwards the
        Jacobian is the least-squares fit of the response changes on the parameter changes over
        the evaluations so far, relative to the best one, which stays the base point. The
        friction-angle target is the balanced one (:func:`balanced_targets`).
        """
        history = [e for e in history if _plausible(e) and e.stage == "search"]
        base = min(history, key=lambda e: e.score)
        t = self.targets_derived(base)
        bounds = self.family.bounds()
        active = [sp for sp in self.family.shape
                  if sp.response in t and sp.name in base.params
                  and all(math.isfinite(e.mean.get(sp.response, math.nan)) for e in history)]
        if not active:
            return {}

        def zvec(ev):
            return np.array([self._search_value(sp, ev.params) for sp in active])

        def yvec(ev):
            return np.array([math.log(max(ev.mean[sp.response], 1e-12)) if sp.response_log
                             else ev.mean[sp.response] for sp in active])

        target = np.array([math.log(t[sp.response]) if sp.response_log else t[sp.response]
                           for sp in active])
        z0, y0 = zvec(base), yvec(base)
        dz_all = np.array([zvec(e) - z0 for e in history])
        self._probing = False
        for k, sp in enumerate(active):
            if not np.any(np.abs(dz_all[:, k]) > 1e-9):
                self._probing = True
                z = z0.copy()
                lo, hi = self._z_bounds(sp, base.params, bounds)
                z[k] = z[k] + sp.probe if lo <= z[k] + sp.probe <= hi else z[k] - sp.probe
                return self._to_params(active, z, base.params, bounds)
        others = [e for e in history if e is not base]
        dz = np.array([zvec(e) - z0 for e in others])
        dy = np.array([yvec(e) - y0 for e in others])
        jac_t, *_ = np.linalg.lstsq(dz, dy, rcond=None)  # dy ~ dz @ jac_t
        step, *_ = np.linalg.lstsq(jac_t.T, target - y0, rcond=None)
        limits = np.array([sp.max_step for sp in active]) * getattr(self, "_radius", 1.0)
        scale = np.max(np.abs(step) / limits)
        if scale > 1.0:
            step = step / scale
        return self._to_params(active, z0 + step, base.params, bounds)

    def _z_bounds(self, sp: ShapeParam, params, bounds) -> tuple[float, float]:
        lo, hi = bounds.get(sp.name, (-math.inf, math.inf))
        if sp.ratio_to:
            den = params[sp.ratio_to]
            lo, hi = lo / den, hi / den
        if sp.log:
            lo = math.log(lo) if lo > 0 else -math.inf
            hi = math.log(hi) if math.isfinite(hi) and hi > 0 else math.inf
        return lo, hi

    def _to_params(self, active, z, params, bounds) -> dict:
        out = {}
        for sp, v in zip(active, z):
            v = math.exp(v) if sp.log else float(v)
            if sp.ratio_to:
                v *= params[sp.ratio_to]
            lo, hi = bounds.get(sp.name, (-math.inf, math.inf))
            out[sp.name] = min(max(v, lo), hi)
        return out

    def _update(self, ev: Evaluation, history: list[Evaluation]) -> dict:
        """Next trial, always made from the best evaluation ``ev`` so far (a trust region)."""
        for e in history:
            if "ucs_mpa" in e.mean and "tensile_strength_mpa" in e.mean:
                e.mean["ucs_over_ts"] = e.mean["ucs_mpa"] / e.mean["tensile_strength_mpa"]
        # exact scalings first (moduli for E, strengths balanced over UCS, TS and C), then the
        # dimensionless targets by a Newton step on a fitted Jacobian (class docstring); a ratio
        # parameter keeps its ratio to the scaled strength
        p = self._scale(ev, dict(ev.params))
        shape = self._shape_step(history)
        for sp in self.family.shape:
            if sp.name in shape and sp.ratio_to:
                shape[sp.name] *= p[sp.ratio_to] / ev.params[sp.ratio_to]
        p.update(shape)
        for tied, source in self.family.ties.items():
            if source in p:
                p[tied] = p[source]
        return self._clip(p)


def choose_family(calibrators: dict[str, Calibrator], log=print) -> tuple[str, list[dict]]:
    """``--model auto`` on one budget: every family's design phase (:meth:`Calibrator.explore`)
    with the same number of points (the largest family's default), then only the family whose
    surrogate predicts the lowest worst error over every target, reachable or not, goes on to
    the batches and the verification (ties: the lower best design score). Returns the chosen
    family and one row per family: ``model``, ``design_points``, ``n_tests``,
    ``predicted_worst_percent``, ``best_design_percent``, ``unreachable``, ``chosen``."""
    n = max(cal.options.design_points or 4 * len(cal._space()) for cal in calibrators.values())
    rows = []
    for name, cal in calibrators.items():
        prospect = cal.explore(n)
        hist = cal._state.history
        rows.append({"model": name, "design_points": len(hist),
                     "n_tests": sum(e.n_tests for e in hist),
                     "predicted_worst_percent": prospect,
                     "best_design_percent": min((e.score for e in hist), default=math.inf),
                     "unreachable": sorted(cal.unreachable)})
    best = min(rows, key=lambda r: (r["predicted_worst_percent"], r["best_design_percent"]))
    for r in rows:
        r["chosen"] = r is best
    log("model auto: " + "; ".join(
        f"{r['model']} predicts a worst error of {r['predicted_worst_percent']:.1f} % after "
        f"{r['design_points']} design points" for r in rows)
        + f": {best['model']} goes on alone")
    return best["model"], rows


def iteration_table(result: CalibrationResult) -> pd.DataFrame:
    """The paper's Table 6: micro-parameters and simulated macro-properties per iteration."""
    rows = []
    for k, ev in enumerate(result.history, start=1):
        row = {"step": k, "stage": ev.stage, "fidelity": ev.fidelity}
        row.update({p: v for p, v in ev.params.items() if isinstance(v, (int, float))})
        row.update({t: ev.mean.get(t, math.nan) for t in TARGET_KEYS if t in result.targets})
        rows.append(row)
    return pd.DataFrame(rows)


def comparison_rows(result: CalibrationResult) -> list[dict]:
    """The paper's Table 7 for the final parameters, with the seed-to-seed spread."""
    ev = result.verified or result.final
    rows = []
    for key, target in result.targets.items():
        sim = ev.mean.get(key, math.nan)
        rows.append({"property": key, "measured": target, "simulated": sim,
                     "seed_std": ev.spread.get(key, math.nan),
                     "error_percent": 100 * abs(sim - target) / abs(target),
                     "decides": key not in result.unreachable})
    return rows


def verification_record(result: CalibrationResult) -> dict | None:
    """``calibration.json``'s ``verification``: where the result was verified (the geometry's
    name and sizes [mm]), on which packing seeds, and the comparison rows (``property``,
    ``measured``, ``simulated`` (the seeds' mean), ``seed_std``, ``seed_se``,
    ``error_percent``) at that geometry; None without a verification."""
    ev = result.verified
    if ev is None:
        return None
    se = ev.stderr
    rows = [{"property": k, "measured": t, "simulated": ev.mean.get(k, math.nan),
             "seed_std": ev.spread.get(k, math.nan), "seed_se": se.get(k, math.nan),
             "error_percent": 100.0 * (ev.mean.get(k, math.nan) - t) / abs(t)}
            for k, t in result.targets.items()]
    return {"geometry": ev.fidelity, "geometry_mm": ev.geometry_mm, "seeds": list(ev.seeds),
            "n_tests": ev.n_tests, "comparison": rows}


def cost_record(result: CalibrationResult) -> dict:
    """What a calibration cost (``calibration.json``'s ``cost``, per family).

    The lab tests run are counted once per distinct seed programme (parameters, genesis,
    geometry and packing seed): an evaluation that grows another's seeds (a verification's
    added seeds) holds that one's programmes too, and a programme run again is read back from
    the store. ``cpu_s`` is the sum of the lab tests' own wall times (each runs on one core;
    a resumed calibration counts a test read back at the time it took when it ran), or of the
    seed programmes' where a stand-in simulator reports no test (a fake in the tests);
    ``programme_wall_s`` the seed programmes' wall times in their workers (packing and store
    reads included); ``process_cpu_s`` the CPU time the workers' processes spent on them in
    this invocation (``time.process_time``: on a host shared with other jobs, less than the
    wall times; a test read back costs next to none). Returns ``{"n_lab_tests", "cpu_s",
    "cpu_hours", "programme_wall_s", "process_cpu_s", "wall_s", "workers", "rows":
    [{"stage", "fidelity", "n_evaluations", "n_lab_tests", "cpu_s"}], "by_stage": {stage:
    n_lab_tests}, "by_fidelity": {fidelity: n_lab_tests}}``,
    ``stage`` the evaluation's phase (``design``, ``batch``, ``optimum``, ``verify``,
    ``newton``), ``wall_s`` the calibration's wall time [s] (:meth:`Calibrator.run`)."""
    seen: set = set()
    rows: dict[tuple[str, str], dict] = {}
    prog_wall = proc_cpu = 0.0
    for ev in result.history:
        stage = ev.phase or ev.stage
        row = rows.setdefault((stage, ev.fidelity), {
            "stage": stage, "fidelity": ev.fidelity, "n_evaluations": 0, "n_lab_tests": 0,
            "cpu_s": 0.0})
        row["n_evaluations"] += 1
        per = ev.n_tests // max(len(ev.seeds), 1)
        timing = list(ev.seed_timing) + [{}] * (len(ev.seeds) - len(ev.seed_timing))
        for seed, t in zip(ev.seeds, timing):
            key = (json.dumps(ev.params, sort_keys=True, default=str),
                   json.dumps(ev.genesis, sort_keys=True, default=str),
                   json.dumps(ev.geometry_mm, sort_keys=True), int(seed))
            if key in seen:
                continue
            seen.add(key)
            row["n_lab_tests"] += per
            tests = t.get("tests") or []
            row["cpu_s"] += float(sum(x["wall_s"] for x in tests) if tests
                                  else t.get("wall_s", 0.0))
            prog_wall += float(t.get("wall_s", 0.0))
            proc_cpu += float(t.get("process_cpu_s", 0.0))
    table = list(rows.values())
    cpu = float(sum(r["cpu_s"] for r in table))
    by_stage: dict[str, int] = {}
    by_fid: dict[str, int] = {}
    for r in table:
        by_stage[r["stage"]] = by_stage.get(r["stage"], 0) + r["n_lab_tests"]
        by_fid[r["fidelity"]] = by_fid.get(r["fidelity"], 0) + r["n_lab_tests"]
    return {"n_lab_tests": int(sum(r["n_lab_tests"] for r in table)), "cpu_s": cpu,
            "cpu_hours": cpu / 3600.0, "programme_wall_s": prog_wall,
            "process_cpu_s": proc_cpu, "wall_s": float(result.wall_s), "workers": int(result.workers), "rows": table,
            "by_stage": by_stage, "by_fidelity": by_fid}


def material_spec(programme: Programme, model: str, params: dict[str, float],
                  seeds: tuple[int, ...], geometry: str | Fidelity,
                  genesis: dict | None = None, name: str = "calibrated",
                  description: str = "", dataset_ref: str | None = None) -> dict:
    """The run spec (dict) of a calibrated material: the lab programme the verification ran
    (:meth:`Programme.spec_data`: its tests, confinements and platen speed, specimens of
    ``geometry`` made with the calibration's ``genesis`` options, the data set's density among
    them), on the packing ``seeds`` (``run.packing_seeds`` when more than one: ``rocklab run``
    gives their mean and spread). ``dataset_ref``: the measured data set, relative to where the
    spec is written (``measured.dataset``: the run prints measured against simulated). The
    numbers a run of it gives on a seed are the ones its verification recorded for that seed."""
    data = programme.spec_data(model, params, int(seeds[0]), geometry, genesis or None)
    for test in data["tests"]:
        test.pop("frames", None)  # the run's default frames: output only, not the numbers
    head = {"schema_version": data.pop("schema_version"), "name": name}
    if description:
        head["description"] = description
    data.pop("name")
    data = {**head, **data}
    if len(seeds) > 1:
        data["run"]["packing_seeds"] = [int(s) for s in seeds]
    if dataset_ref is not None:
        data["measured"] = {"dataset": dataset_ref}
    return data
