"""Synthetic "measured" data sets with a hidden effect, for testing the diagnosis.

Two families (notes §3.7):

* closed form, seeded noise: pre-peak curves with an exponential closure toe
  (:func:`toe_curve`, :func:`toe_dataset`), Hoek–Brown-curved or straight Mohr–Coulomb peak
  envelopes (:func:`envelope_dataset`), replicate peaks with a given CoV
  (:func:`scatter_dataset`), curves and peaks together (:func:`programme_dataset`); a zero
  effect gives the null data set;
* the engine itself with an extension switched on at a known parameter
  (:func:`engine_dataset`; tiny specimens are enough for tests).

Every generator writes with :func:`rocklab.data.dataset.write_dataset` and returns the loaded
:class:`~rocklab.data.dataset.LabDataset`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field

from rocklab.data.dataset import LabDataset, write_dataset

__all__ = ["toe_curve", "toe_dataset", "hoek_brown_sigma1", "envelope_dataset", "toe_strain",
           "measured_curve", "MeasurementErrors", "envelope_sigma1", "strength_factors",
           "blind_dataset", "BlindProgramme", "surrogate_runs", "scatter_dataset",
           "programme_dataset", "ClosedFormProgramme", "engine_dataset", "EngineLab",
           "simulate_specimens", "simulated_side_seed"]


# --------------------------------------------------------------------------------------------
# closed-form rock behaviour
# --------------------------------------------------------------------------------------------
def toe_curve(eps_c: float = 0.0, sigma_c_mpa: float = 10.0, young_gpa: float = 40.0,
              ucs_mpa: float = 100.0, noise_strain: float = 5e-6, n_points: int = 120,
              seed: int = 0, stress_noise_mpa: float = 0.0) -> pd.DataFrame:
    """A UCS curve up to the peak: closure toe + linear elastic + crack growth near the peak.

    ``eps = sigma/E + eps_c (1 - exp(-sigma/sigma_c)) + eps_p(sigma)`` with a crack-growth term
    ``eps_p = 0.4 (sigma_ci/E) ((sigma - sigma_ci)/(ucs - sigma_ci))^2`` above
    ``sigma_ci = 0.6 ucs`` (outside the 0–50 % part the closure check uses), Gaussian strain
    noise ``noise_strain`` (and optional load-cell noise). Rows whose strain would not increase
    (noise larger than a step) are dropped, so the curve passes the loader's checks.

    Returns
    -------
    pandas.DataFrame
        Columns ``axial_strain``, ``axial_stress_mpa``; the last row is the peak.
    """
    rng = np.random.default_rng(seed)
    E = young_gpa * 1e3
    sig = np.linspace(ucs_mpa / n_points, ucs_mpa, n_points)
    sci = 0.6 * ucs_mpa
    plastic = np.where(sig > sci, 0.4 * sci / E * ((sig - sci) / (ucs_mpa - sci)) ** 2, 0.0)
    eps = sig / E + eps_c * (1 - np.exp(-sig / sigma_c_mpa)) + plastic
    eps = eps + rng.normal(0.0, noise_strain, eps.size)
    out_sig = sig + (rng.normal(0.0, stress_noise_mpa, sig.size) if stress_noise_mpa else 0.0)
    out_sig[-1] = max(out_sig[-1], out_sig.max() + 1e-9)  # the last row stays the peak
    keep = [0]
    for i in range(1, eps.size):
        if eps[i] > eps[keep[-1]] and eps[i] > 0:
            keep.append(i)
    if eps[0] <= 0:
        keep = keep[1:]
    keep = np.asarray(keep)
    return pd.DataFrame({"axial_strain": eps[keep], "axial_stress_mpa": out_sig[keep]})


def _toe_specimens(rng, n: int, draw_ucs, eps_c: float, sigma_c_mpa: float, young_gpa: float,
                   noise_strain: float, n_points: int) -> tuple[list[dict[str, Any]], dict]:
    """``n`` UCS specimens ``U1..Un`` with closure-toe curves (:func:`toe_curve`); each peak
    from ``draw_ucs()`` [MPa], each curve's noise from its own seed drawn from ``rng``."""
    specimens: list[dict[str, Any]] = []
    curves = {}
    for k in range(n):
        u = draw_ucs()
        df = toe_curve(eps_c, sigma_c_mpa, young_gpa, u, noise_strain, n_points,
                       seed=int(rng.integers(1 << 31)))
        sid = f"U{k + 1}"
        specimens.append({"id": sid, "test": "ucs", "curve": f"ucs_{sid}.csv",
                          "peak_stress_mpa": float(df["axial_stress_mpa"].max())})
        curves[sid] = df
    return specimens, curves


def toe_dataset(folder: str | Path, eps_c: float = 0.0, n_specimens: int = 3, seed: int = 0,
                sigma_c_mpa: float = 10.0, young_gpa: float = 40.0, ucs_mpa: float = 100.0,
                ucs_cov: float = 0.0, noise_strain: float = 5e-6, n_points: int = 120,
                name: str = "synthetic-toe", overwrite: bool = True) -> LabDataset:
    """UCS specimens whose curves carry a closure toe ``eps_c`` (0: the null data set)."""
    rng = np.random.default_rng(seed)
    specimens, curves = _toe_specimens(
        rng, n_specimens,
        lambda: ucs_mpa * (1 + ucs_cov * rng.standard_normal()) if ucs_cov else ucs_mpa,
        eps_c, sigma_c_mpa, young_gpa, noise_strain, n_points)
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab.analysis.synthetic.toe_dataset(eps_c={eps_c:g}, seed={seed})",
        "properties": {"ucs_mpa": ucs_mpa, "young_gpa": young_gpa},
        "specimens": specimens})
    return write_dataset(ds, folder, curves, overwrite=overwrite)


def hoek_brown_sigma1(sigma3, sigma_ci_mpa: float, m_i: float) -> np.ndarray:
    """Intact Hoek–Brown: ``sigma1 = sigma3 + sigma_ci sqrt(m_i sigma3/sigma_ci + 1)``."""
    s3 = np.asarray(sigma3, dtype=float)
    return s3 + sigma_ci_mpa * np.sqrt(m_i * s3 / sigma_ci_mpa + 1.0)


def envelope_dataset(folder: str | Path, sigma_ci_mpa: float = 100.0, m_i: float | None = 15.0,
                     confinements: Sequence[float] = (0, 5, 10, 20, 30, 40),
                     replicates: int = 3, cov: float = 0.03, seed: int = 0,
                     friction_angle_deg: float = 40.0, name: str = "synthetic-envelope",
                     overwrite: bool = True) -> LabDataset:
    """Replicate peaks on a Hoek–Brown envelope (``m_i``) or, with ``m_i=None``, on the straight
    Mohr–Coulomb line through ``sigma_ci`` with ``friction_angle_deg`` (the null data set).
    Peaks get a multiplicative Gaussian scatter ``cov``."""
    rng = np.random.default_rng(seed)
    specimens = []
    for s3 in confinements:
        if m_i is None:
            phi = math.radians(friction_angle_deg)
            q = (1 + math.sin(phi)) / (1 - math.sin(phi))
            mean = sigma_ci_mpa + q * s3
        else:
            mean = float(hoek_brown_sigma1(s3, sigma_ci_mpa, m_i))
        for r in range(replicates):
            peak = mean * (1 + cov * rng.standard_normal())
            sid = f"{'U' if s3 == 0 else 'T'}{s3:g}{chr(97 + r)}".replace(".", "p")
            spec: dict[str, Any] = {"id": sid, "test": "ucs" if s3 == 0 else "triaxial",
                                    "peak_stress_mpa": float(peak)}
            if s3:
                spec["confining_mpa"] = float(s3)
            specimens.append(spec)
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab.analysis.synthetic.envelope_dataset(m_i={m_i}, seed={seed})",
        "properties": {"ucs_mpa": sigma_ci_mpa}, "specimens": specimens})
    return write_dataset(ds, folder, overwrite=overwrite)


def scatter_dataset(folder: str | Path, ucs_mpa: float = 100.0, ucs_cov: float = 0.1,
                    tensile_mpa: float | None = 10.0, tensile_cov: float | None = None,
                    n: int = 6, seed: int = 0, name: str = "synthetic-scatter",
                    overwrite: bool = True) -> LabDataset:
    """Replicate UCS (and Brazilian TS) values with a given CoV (log-normal, seeded)."""
    rng = np.random.default_rng(seed)
    tcov = ucs_cov if tensile_cov is None else tensile_cov
    specimens = []
    for k in range(n):
        u = ucs_mpa * math.exp(ucs_cov * rng.standard_normal() - ucs_cov ** 2 / 2)
        specimens.append({"id": f"U{k + 1}", "test": "ucs", "peak_stress_mpa": u})
    if tensile_mpa is not None:
        for k in range(n):
            t = tensile_mpa * math.exp(tcov * rng.standard_normal() - tcov ** 2 / 2)
            specimens.append({"id": f"B{k + 1}", "test": "brazilian", "tensile_strength_mpa": t})
    props = {"ucs_mpa": ucs_mpa}
    if tensile_mpa is not None:
        props["tensile_strength_mpa"] = tensile_mpa
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab.analysis.synthetic.scatter_dataset(cov={ucs_cov:g}, seed={seed})",
        "properties": props, "specimens": specimens})
    return write_dataset(ds, folder, overwrite=overwrite)


@dataclass(frozen=True)
class ClosedFormProgramme:
    """The rock and the programme of :func:`programme_dataset`: ``n_curves`` UCS curves with a
    closure toe ``eps_c`` [-] (as :func:`toe_dataset`, stress scale ``sigma_c_mpa``, Gaussian
    strain noise ``noise_strain`` [-] on ``n_points`` rows) and ``replicates`` triaxial peaks per
    confinement of ``confinements`` [MPa] on a Hoek–Brown envelope ``m_i`` [-] through
    ``sigma_ci_mpa`` (``None``: the straight line of :func:`envelope_dataset`), optionally
    ``n_tensile`` Brazilian values around ``tensile_mpa`` [MPa]; Young's modulus
    ``young_gpa`` [GPa]; every peak carries a multiplicative Gaussian scatter ``cov`` [-]."""

    eps_c: float = 3e-4
    m_i: float | None = 15.0
    sigma_ci_mpa: float = 100.0
    young_gpa: float = 40.0
    n_curves: int = 3
    confinements: Sequence[float] = (10.0, 20.0, 35.0, 50.0)
    replicates: int = 3
    cov: float = 0.03
    tensile_mpa: float | None = None
    n_tensile: int = 3
    sigma_c_mpa: float = 10.0
    noise_strain: float = 5e-6
    n_points: int = 120


def programme_dataset(folder: str | Path, programme: ClosedFormProgramme = ClosedFormProgramme(),
                      seed: int = 0, name: str = "synthetic-programme",
                      overwrite: bool = True) -> LabDataset:
    """A whole lab programme in closed form (:class:`ClosedFormProgramme`): UCS curves with a
    closure toe and triaxial peaks on a Hoek–Brown envelope (or a straight one), optionally
    Brazilian values. The UCS peaks lie on the same envelope at sigma3 = 0.

    The default (3 curves + 12 triaxial peaks) is the size of the hidden-effect data sets the
    diagnosis is tested and timed on (``benchmarks/diagnose_fast.py``).
    """
    pg = programme
    eps_c, m_i, sigma_ci_mpa, cov, tensile_mpa = (pg.eps_c, pg.m_i, pg.sigma_ci_mpa, pg.cov,
                                                  pg.tensile_mpa)
    rng = np.random.default_rng(seed)
    specimens, curves = _toe_specimens(
        rng, pg.n_curves, lambda: sigma_ci_mpa * (1 + cov * rng.standard_normal()),
        eps_c, pg.sigma_c_mpa, pg.young_gpa, pg.noise_strain, pg.n_points)
    phi = math.radians(40.0)
    q = (1 + math.sin(phi)) / (1 - math.sin(phi))
    for s3 in pg.confinements:
        mean = sigma_ci_mpa + q * s3 if m_i is None else float(hoek_brown_sigma1(s3, sigma_ci_mpa, m_i))
        for r in range(pg.replicates):
            specimens.append({"id": f"T{s3:g}{chr(97 + r)}".replace(".", "p"), "test": "triaxial",
                              "confining_mpa": float(s3),
                              "peak_stress_mpa": float(mean * (1 + cov * rng.standard_normal()))})
    props: dict[str, float] = {"ucs_mpa": sigma_ci_mpa, "young_gpa": pg.young_gpa}
    if tensile_mpa is not None:
        props["tensile_strength_mpa"] = tensile_mpa
        for k in range(pg.n_tensile):
            specimens.append({"id": f"B{k + 1}", "test": "brazilian",
                              "tensile_strength_mpa": tensile_mpa * (1 + cov * rng.standard_normal())})
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab.analysis.synthetic.programme_dataset(eps_c={eps_c:g}, m_i={m_i}, "
                  f"seed={seed})",
        "properties": props, "specimens": specimens})
    return write_dataset(ds, folder, curves, overwrite=overwrite)


# --------------------------------------------------------------------------------------------
# the engine as the "lab"
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class EngineLab:
    """The engine as the lab of :func:`engine_dataset`: one programme of ``tests`` (triaxial at
    each of ``confining_mpa`` [MPa]) per packing seed of ``seeds``, on specimens of ``fidelity``
    and the ``genesis`` options (:data:`rocklab.genesis.specimen.GENESIS_FIELDS`), with the
    contact model ``model`` (registry name)."""

    seeds: Sequence[int] = (101, 102, 103)
    fidelity: str = "tiny"
    tests: Sequence[str] = ("ucs",)
    confining_mpa: Sequence[float] = ()
    model: str = "parallel_bond"
    genesis: dict | None = None


def simulate_specimens(params: dict[str, float], lab: EngineLab = EngineLab(),
                       executor=None) -> list[dict[str, Any]]:
    """Run the lab programme of ``lab`` once per packing seed (see
    :func:`rocklab.analysis.diagnosis.simulate_seed`) with the parameters ``params`` of its
    contact model, on ``executor`` (``None``: here, one after the other)."""
    from functools import partial

    from rocklab.analysis.diagnosis import simulate_seed

    run = partial(simulate_seed, model=lab.model, genesis=lab.genesis)
    args = [(dict(params), int(s), lab.fidelity, tuple(lab.tests), tuple(lab.confining_mpa))
            for s in lab.seeds]
    if executor is None:
        return [run(*a) for a in args]
    return list(executor.map(run, *zip(*args)))


def engine_dataset(folder: str | Path, params: dict[str, float], lab: EngineLab = EngineLab(),
                   *, noise_strain: float = 0.0, noise_seed: int = 0,
                   name: str = "synthetic-engine", curves: bool = True, overwrite: bool = True,
                   executor=None) -> LabDataset:
    """A data set measured on the engine itself (``lab``): one replicate specimen per packing
    seed.

    ``params`` are the fields of ``lab.model``'s parameters (by default
    :class:`~rocklab.contact.parallel_bond.ParallelBondParams`); switch an extension on there
    (``crack_fraction``/``crack_closure_strain``, ``rolling_friction``,
    ``strength_distribution``/``strength_cov``) to hide an effect, or make the rock of another
    model (``model="flat_joint"``, with its ``genesis`` options) to hide one by a mechanism no
    parallel-bond extension fits. UCS specimens get their
    curves (with optional Gaussian strain noise), triaxial and Brazilian specimens their peak
    values. Summary properties are the means (UCS, TS, E).
    """
    from rocklab.analysis.calibration import FIDELITY

    seeds, fidelity, model, genesis = lab.seeds, lab.fidelity, lab.model, lab.genesis
    w, h, d = FIDELITY[fidelity]
    runs = simulate_specimens(params, lab, executor)
    rng = np.random.default_rng(noise_seed)
    specimens, curve_data = [], {}
    props: dict[str, float] = {}
    ucs_vals, ts_vals, e_vals = [], [], []
    for r in runs:
        s = r["seed"]
        if "ucs" in r:
            sid = f"U{s}"
            eps = np.asarray(r["ucs"]["strain"], float)
            sig = np.asarray(r["ucs"]["stress"], float)
            spec = {"id": sid, "test": "ucs", "length_mm": h, "width_mm": w,
                    "peak_stress_mpa": float(sig.max())}
            if curves:
                if noise_strain:
                    eps = eps + rng.normal(0, noise_strain, eps.size)
                keep = eps > 0
                keep &= np.concatenate([[True], np.diff(np.maximum.accumulate(np.where(keep, eps, -1))) > 0])
                eps, sig = eps[keep], sig[keep]
                spec["curve"] = f"ucs_{sid}.csv"
                spec["peak_stress_mpa"] = float(sig.max())
                curve_data[sid] = pd.DataFrame({"axial_strain": eps, "axial_stress_mpa": sig})
            specimens.append(spec)
            ucs_vals.append(spec["peak_stress_mpa"])
            e_vals.append(r["ucs"]["young_gpa"])
        if "tensile_strength_mpa" in r:
            specimens.append({"id": f"B{s}", "test": "brazilian", "diameter_mm": d,
                              "tensile_strength_mpa": r["tensile_strength_mpa"]})
            ts_vals.append(r["tensile_strength_mpa"])
        for s3, peak in r.get("triaxial", {}).items():
            specimens.append({"id": f"T{s3:g}s{s}".replace(".", "p"), "test": "triaxial",
                              "confining_mpa": float(s3), "length_mm": h, "width_mm": w,
                              "peak_stress_mpa": float(peak)})
    if ucs_vals:
        props["ucs_mpa"] = float(np.mean(ucs_vals))
        props["young_gpa"] = float(np.mean(e_vals))
    if ts_vals:
        props["tensile_strength_mpa"] = float(np.mean(ts_vals))
    ext = {k: v for k, v in params.items()
           if k in ("crack_fraction", "crack_closure_strain", "rolling_friction",
                    "strength_distribution", "strength_cov")}
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab engine, {fidelity} fidelity, seeds {list(seeds)}, "
                  + ("" if model == "parallel_bond" else f"model {model}, genesis {genesis or {}}, ")
                  + f"extensions {ext}",
        "properties": props, "specimens": specimens})
    return write_dataset(ds, folder, curve_data, overwrite=overwrite)


# --------------------------------------------------------------------------------------------
# blind hidden effects: mechanisms other than the ones the detectors and extensions fit
# --------------------------------------------------------------------------------------------
TOE_LAWS = ("exponential", "walsh", "power", "hyperbolic")
"""Closure-toe laws of :func:`toe_strain` (the detector fits only the exponential one)."""


def toe_strain(sigma_mpa, law: str, eps_c: float, sigma_c_mpa: float) -> np.ndarray:
    """Closure strain of a toe law at axial stress ``sigma_mpa``; ``eps_c`` is the total closure
    strain and ``sigma_c_mpa`` the law's stress scale.

    * ``exponential``: ``eps_c (1 - exp(-sigma/sigma_c))`` (the detector's own law, notes §3.5);
    * ``walsh``: Walsh's crack-closure compliance (Walsh 1965, J. Geophys. Res. 70:381–389) with
      closing pressures spread uniformly over ``0..sigma_c``: the extra compliance falls
      linearly to zero, ``C(s) = (2 eps_c/sigma_c)(1 - s/sigma_c)``, so the strain is
      ``eps_c (2x - x^2)`` for ``x = sigma/sigma_c < 1`` and ``eps_c`` beyond: a toe that ends;
    * ``power``: ``eps_c min(sigma/sigma_c, 1)^0.5`` (infinite initial compliance, then ends);
    * ``hyperbolic``: Bandis et al. (1983, IJRMMS 20:249–268) joint-closure hyperbola
      ``eps_c sigma / (sigma + sigma_c)``: closes only asymptotically, half at ``sigma_c``.
    """
    s = np.asarray(sigma_mpa, dtype=float)
    if law == "exponential":
        return eps_c * (1.0 - np.exp(-s / sigma_c_mpa))
    x = np.clip(s / sigma_c_mpa, 0.0, None)
    if law == "walsh":
        return eps_c * np.where(x < 1.0, 2 * x - x ** 2, 1.0)
    if law == "power":
        return eps_c * np.minimum(x, 1.0) ** 0.5
    if law == "hyperbolic":
        return eps_c * s / (s + sigma_c_mpa)
    raise ValueError(f"toe law must be one of {', '.join(TOE_LAWS)} (got {law!r})")


@dataclass(frozen=True)
class MeasurementErrors:
    """The errors of a measured UCS curve (:func:`measured_curve`):

    * load cell: Gaussian noise with sd ``load_cell_sd_fs`` [-] of its full scale
      (``load_cell_fs_mpa`` [MPa], ``None``: 1.5 x the UCS; 0.05 % FS is a class-0.5 cell) and
      one gain error per specimen with sd ``load_cell_gain_sd`` [-];
    * strain gauge: Gaussian noise ``gauge_sd`` [-] and quantisation to ``gauge_resolution`` [-];
    * digitisation (``digitise_rel`` > 0: a curve read off a figure): both axes rounded to
      ``digitise_rel`` [-] of their range, points at irregular stresses.
    """

    load_cell_fs_mpa: float | None = None
    load_cell_sd_fs: float = 5e-4
    load_cell_gain_sd: float = 2e-3
    gauge_sd: float = 5e-6
    gauge_resolution: float = 1e-6
    digitise_rel: float = 0.0


def measured_curve(law: str = "walsh", eps_c: float = 0.0, sigma_c_mpa: float = 20.0,
                   young_gpa: float = 40.0, ucs_mpa: float = 100.0, *, n_points: int = 150,
                   errors: MeasurementErrors = MeasurementErrors(), seed: int = 0) -> pd.DataFrame:
    """A UCS curve to the peak with a toe of ``law`` and realistic measurement ``errors``.

    The true curve is ``sigma/E + toe_strain(sigma) + crack growth`` (as :func:`toe_curve`);
    the errors (:class:`MeasurementErrors`) are each drawn from the generator seeded by
    ``seed``. Rows whose strain would not increase are dropped (the loader's rule).
    """
    e = errors
    load_cell_fs_mpa, load_cell_sd_fs, load_cell_gain_sd = (e.load_cell_fs_mpa, e.load_cell_sd_fs,
                                                            e.load_cell_gain_sd)
    gauge_sd, gauge_resolution, digitise_rel = e.gauge_sd, e.gauge_resolution, e.digitise_rel
    rng = np.random.default_rng(seed)
    E = young_gpa * 1e3
    if digitise_rel > 0:
        sig = np.sort(rng.uniform(0.0, ucs_mpa, n_points - 1))
        sig = np.append(sig[sig > 0], ucs_mpa)
    else:
        sig = np.linspace(ucs_mpa / n_points, ucs_mpa, n_points)
    sci = 0.6 * ucs_mpa
    plastic = np.where(sig > sci, 0.4 * sci / E * ((sig - sci) / (ucs_mpa - sci)) ** 2, 0.0)
    eps = sig / E + toe_strain(sig, law, eps_c, sigma_c_mpa) + plastic
    fs = load_cell_fs_mpa or 1.5 * ucs_mpa
    out_sig = sig * (1.0 + load_cell_gain_sd * rng.standard_normal()) + rng.normal(0.0, load_cell_sd_fs * fs, sig.size)
    eps = eps + rng.normal(0.0, gauge_sd, eps.size)
    if gauge_resolution > 0:
        eps = np.round(eps / gauge_resolution) * gauge_resolution
    if digitise_rel > 0:
        de, ds = digitise_rel * float(np.ptp(eps)), digitise_rel * float(np.ptp(out_sig))
        eps = np.round(eps / de) * de
        out_sig = np.round(out_sig / ds) * ds
    k = int(np.argmax(out_sig))
    eps, out_sig = eps[: k + 1], out_sig[: k + 1]
    keep = [i for i in range(eps.size) if eps[i] > 0 and out_sig[i] > 0]
    mono = []
    for i in keep:
        if not mono or eps[i] > eps[mono[-1]]:
            mono.append(i)
    mono = np.asarray(mono)
    return pd.DataFrame({"axial_strain": eps[mono], "axial_stress_mpa": out_sig[mono]})


ENVELOPE_LAWS = ("mohr_coulomb", "hoek_brown", "power", "convex_power")
CONVEX_BASE_PHI_DEG = 40.0
"""Friction angle [deg] of the straight part of the ``convex_power`` envelope."""


def envelope_sigma1(sigma3, law: str, sigma_c_mpa: float, shape: float) -> np.ndarray:
    """Peak sigma1 at ``sigma3`` [MPa] on an envelope of ``law``:

    * ``mohr_coulomb``: ``sigma_c + q sigma3`` with ``q = (1 + sin phi)/(1 - sin phi)``,
      ``shape`` = phi [deg] (straight: the null);
    * ``hoek_brown``: :func:`hoek_brown_sigma1` with ``m_i = shape`` (Hoek & Brown 1980);
    * ``power``: Bieniawski's (1974, IJRMMS 11:101–109) ``sigma_c (1 + A (sigma3/sigma_c)^k)``
      with ``k = 0.75`` and ``A = shape``;
    * ``convex_power``: a straight Mohr–Coulomb envelope (phi = :data:`CONVEX_BASE_PHI_DEG`) plus
      ``B sigma_c (x^1.5 - x / sqrt(2))``, ``x = sigma3/sigma_c``, ``B = shape``: strength gained
      faster and faster with confinement, as rotation resistance of interlocked grains gives.
      The term is zero at ``sigma3 = 0`` and ``sigma_c / 2`` (the top of the usual programme),
      so the envelope's shape changes and not its overall slope; the exponent 1.5 is not the
      parabola the convexity check fits.
    """
    s3 = np.asarray(sigma3, dtype=float)
    if law == "mohr_coulomb":
        phi = math.radians(shape)
        return sigma_c_mpa + (1 + math.sin(phi)) / (1 - math.sin(phi)) * s3
    if law == "hoek_brown":
        return hoek_brown_sigma1(s3, sigma_c_mpa, shape)
    if law == "power":
        return sigma_c_mpa * (1.0 + shape * (s3 / sigma_c_mpa) ** 0.75)
    if law == "convex_power":
        phi = math.radians(CONVEX_BASE_PHI_DEG)
        return (sigma_c_mpa + (1 + math.sin(phi)) / (1 - math.sin(phi)) * s3
                + shape * sigma_c_mpa * ((np.maximum(s3, 0.0) / sigma_c_mpa) ** 1.5
                                         - s3 / sigma_c_mpa / math.sqrt(2.0)))
    raise ValueError(f"envelope law must be one of {', '.join(ENVELOPE_LAWS)} (got {law!r})")


def strength_factors(dist: str, cov: float, n: int, rng) -> np.ndarray:
    """``n`` strength factors of mean 1 and coefficient of variation ``cov``.

    ``lognormal`` (log sd from ``cov``: ``s^2 = ln(1 + cov^2)``) or ``weibull`` (shape ``m``
    solved from ``cov^2 = Gamma(1 + 2/m)/Gamma(1 + 1/m)^2 - 1``; Weibull 1951), or ``normal``.
    """
    if cov <= 0:
        return np.ones(n)
    if dist == "lognormal":
        s = math.sqrt(math.log1p(cov ** 2))
        return np.exp(s * rng.standard_normal(n) - s ** 2 / 2)
    if dist == "weibull":
        from scipy.optimize import brentq
        from scipy.special import gamma

        m = brentq(lambda m: gamma(1 + 2 / m) / gamma(1 + 1 / m) ** 2 - 1 - cov ** 2, 0.3, 500.0)
        return rng.weibull(m, n) / gamma(1 + 1 / m)
    if dist == "normal":
        return 1.0 + cov * rng.standard_normal(n)
    raise ValueError(f"dist must be lognormal, weibull or normal (got {dist!r})")


class BlindProgramme(BaseModel):
    """The rock and the lab programme of :func:`blind_dataset` (a null twin: ``eps_c=0``,
    ``envelope_law="mohr_coulomb"`` and the simulation's CoV)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    toe_law: str = Field("walsh", description="the closure-toe law (TOE_LAWS, toe_strain)")
    eps_c: float = Field(0.0, ge=0, description="the toe's total closure strain [-]")
    sigma_c_mpa: float = Field(20.0, gt=0, description="the toe law's stress scale [MPa]")
    envelope_law: str = Field("mohr_coulomb", description="the law of the peak envelope "
                                                          "(ENVELOPE_LAWS, envelope_sigma1)")
    envelope_shape: float = Field(40.0, description="the envelope law's shape parameter "
                                                    "(phi [deg], m_i, A or B [-])")
    envelope_bend_per_mpa: float = Field(
        0.0, description="the bend of the envelope, orthogonal to a line over the programme's "
                         "levels [1/MPa] (blind_dataset)")
    scatter_dist: str = Field("lognormal", description="the distribution of the strength "
                                                       "factors (strength_factors)")
    scatter_cov: float = Field(0.04, ge=0, description="their coefficient of variation [-]")
    ucs_mpa: float = Field(100.0, gt=0, description="the unconfined strength, the envelope at "
                                                    "sigma3 = 0 [MPa]")
    young_gpa: float = Field(40.0, gt=0, description="Young's modulus of the curves [GPa]")
    n_curves: int = Field(3, ge=0, description="UCS curves (measured_curve)")
    confinements: tuple[float, ...] = Field((10, 20, 30, 40, 50),
                                            description="confinements of the triaxial peaks [MPa]")
    replicates: int = Field(2, ge=0, description="triaxial peaks per confinement")
    n_ucs_peaks: Optional[int] = Field(None, ge=0, description="UCS peaks in all, curves "
                                                               "included (None: one per curve)")
    n_tensile: int = Field(0, ge=0, description="Brazilian values")
    tensile_mpa: float = Field(10.0, gt=0, description="the tensile strength [MPa]")
    digitise_rel: float = Field(0.0, ge=0, description="> 0: the curves are read off a figure, "
                                                       "rounded to this fraction of their "
                                                       "range [-]")


def blind_dataset(folder: str | Path, programme: BlindProgramme = BlindProgramme(), *,
                  seed: int = 0, name: str = "synthetic-blind",
                  overwrite: bool = True) -> LabDataset:
    """A lab programme (:class:`BlindProgramme`) with effects hidden by other mechanisms than
    the detectors fit.

    ``n_curves`` UCS curves (:func:`measured_curve`, toe ``toe_law``/``eps_c``), peaks at each
    confinement on ``envelope_law``, every strength (UCS, triaxial, Brazilian) times a factor of
    ``scatter_dist`` with CoV ``scatter_cov`` (:func:`strength_factors`). A null twin is the
    same call with ``eps_c=0``, ``envelope_law="mohr_coulomb"`` and the simulation's CoV.
    ``envelope_bend_per_mpa`` [1/MPa] bends the envelope by ``c (sigma3^2 - a - b sigma3)``,
    ``a + b sigma3`` the least-squares line of ``sigma3^2`` over the programme's levels (0 and
    ``confinements``): the null twin of a model whose own envelope bends (an engine baseline's
    fitted quadratic term ``c``). The bend is orthogonal to a line over those levels, so the
    rock's Mohr–Coulomb fit keeps the friction angle and intercept of ``envelope_law``: rock and
    model differ in their linear parameters only.
    Summary properties are not written: the diagnosis gets the specimens only.
    """
    pg = programme
    toe_law, eps_c, envelope_law, envelope_shape = (pg.toe_law, pg.eps_c, pg.envelope_law,
                                                    pg.envelope_shape)
    envelope_bend_per_mpa, scatter_dist, scatter_cov = (pg.envelope_bend_per_mpa,
                                                        pg.scatter_dist, pg.scatter_cov)
    ucs_mpa, n_curves, n_ucs_peaks, confinements = (pg.ucs_mpa, pg.n_curves, pg.n_ucs_peaks,
                                                    pg.confinements)
    rng = np.random.default_rng(seed)
    specimens: list[dict[str, Any]] = []
    curves = {}
    nu = n_curves if n_ucs_peaks is None else n_ucs_peaks
    fu = strength_factors(scatter_dist, scatter_cov, max(nu, n_curves), rng)
    levels = np.array([0.0, *confinements], float)
    line = np.polyfit(levels, levels ** 2, 1) if levels.size >= 2 else np.zeros(2)

    def bend(s3: float) -> float:  # [MPa]; exactly 0.0 for envelope_bend_per_mpa = 0
        return envelope_bend_per_mpa * (s3 ** 2 - float(np.polyval(line, s3)))

    for k in range(max(nu, n_curves)):
        sid = f"U{k + 1}"
        u = (ucs_mpa + bend(0.0)) * fu[k]
        spec: dict[str, Any] = {"id": sid, "test": "ucs"}
        if k < n_curves:
            df = measured_curve(toe_law, eps_c, pg.sigma_c_mpa, pg.young_gpa, u,
                                errors=MeasurementErrors(digitise_rel=pg.digitise_rel),
                                seed=int(rng.integers(1 << 31)))
            spec["curve"] = f"ucs_{sid}.csv"
            spec["peak_stress_mpa"] = float(df["axial_stress_mpa"].max())
            curves[sid] = df
        else:
            spec["peak_stress_mpa"] = float(u)
        specimens.append(spec)
    for s3 in confinements:
        mean = float(envelope_sigma1(s3, envelope_law, ucs_mpa, envelope_shape) + bend(s3))
        for r, f in enumerate(strength_factors(scatter_dist, scatter_cov, pg.replicates, rng)):
            specimens.append({"id": f"T{s3:g}{chr(97 + r)}".replace(".", "p"), "test": "triaxial",
                              "confining_mpa": float(s3), "peak_stress_mpa": float(mean * f)})
    for k, f in enumerate(strength_factors(scatter_dist, scatter_cov, pg.n_tensile, rng)):
        specimens.append({"id": f"B{k + 1}", "test": "brazilian",
                          "tensile_strength_mpa": float(pg.tensile_mpa * f)})
    ds = LabDataset.model_validate({
        "name": name, "rock": "synthetic",
        "source": f"rocklab.analysis.synthetic.blind_dataset(toe={toe_law}:{eps_c:g}, "
                  f"envelope={envelope_law}:{envelope_shape:g}"
                  + (f", bend {envelope_bend_per_mpa:g}/MPa" if envelope_bend_per_mpa else "")
                  + f", scatter={scatter_dist}:"
                  f"{scatter_cov:g}, seed={seed})",
        "properties": {}, "specimens": specimens})
    return write_dataset(ds, folder, curves, overwrite=overwrite)


def simulated_side_seed(seed: int) -> int:
    """A seed for the simulated side (:func:`surrogate_runs`) of the twin whose measured side is
    ``blind_dataset(seed=seed)``, drawn from a stream independent of the measured one.

    Both functions seed ``numpy.random.default_rng`` with the integer they are given, so the same
    integer makes them draw the same normals: measured and simulated strengths become correlated
    and the residual ``measured - simulated`` no longer has the variance the envelope tests
    assume. That correlation made the whole diagnosis raise a false alarm on 16 of 200 null data
    sets (2 replicates, family-wise alpha 0.05) in ``validation/diagnosis/power.md`` before this
    seed was used there. The seed returned is the first word of
    ``numpy.random.SeedSequence([seed, 1])``, a stream NumPy keeps independent of
    ``default_rng(seed)``'s (NumPy, *Parallel random number generation*).
    """
    return int(np.random.SeedSequence([int(seed), 1]).generate_state(1)[0])


def surrogate_runs(*, ucs_mpa: float, young_gpa: float, friction_angle_deg: float,
                   confinements: Sequence[float], seeds: int = 6, seed_cov: float = 0.04,
                   tensile_mpa: float | None = None, seed: int = 0) -> list[dict[str, Any]]:
    """The simulated side in closed form: what a plain bonded-particle model gives.

    Per packing seed: a UCS curve linear from the origin (no toe) with crack growth near the
    peak, a straight Mohr–Coulomb envelope, and one strength factor per test (log-normal, CoV
    ``seed_cov``: the seed-to-seed spread; 3–5 % at 10^3–10^4 particles, notes §2.6). The
    records have the layout of :func:`rocklab.analysis.diagnosis.simulation.simulate_seed`, so
    :class:`~rocklab.analysis.diagnosis.simulation.SimulatedSet` takes them as they are.
    Beside a ``blind_dataset(seed=s)`` pass ``seed=simulated_side_seed(s)``, never ``s`` itself.
    """
    rng = np.random.default_rng(seed)
    runs = []
    for s in range(seeds):
        k = float(strength_factors("lognormal", seed_cov, 1, rng)[0])
        df = toe_curve(0.0, 10.0, young_gpa, ucs_mpa * k, 0.0, 200, seed=0)
        r: dict[str, Any] = {
            "seed": s + 1,
            "ucs": {"strain": df.axial_strain.tolist(), "stress": df.axial_stress_mpa.tolist(),
                    "ucs_mpa": float(ucs_mpa * k), "young_gpa": float(young_gpa), "poisson": 0.2}}
        if tensile_mpa is not None:
            r["tensile_strength_mpa"] = float(tensile_mpa * strength_factors("lognormal", seed_cov, 1, rng)[0])
        if confinements:
            f = strength_factors("lognormal", seed_cov, len(confinements), rng)
            r["triaxial"] = {float(c): float(envelope_sigma1(c, "mohr_coulomb", ucs_mpa, friction_angle_deg) * fi)
                             for c, fi in zip(confinements, f)}
        runs.append(r)
    return runs
