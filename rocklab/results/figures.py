"""The standard figures of a run (matplotlib, Agg backend).

Per test (as in Dang et al. 2021, Figs. 1, 2 and 5):

* ``<k>_<test>_stress_strain``: a UCS test (one stage with a lateral strain): axial stress
  against axial, lateral and volumetric strain (``eps_v = eps_a + eps_l`` in 2D), the secant to
  50 % of the peak and the 40–60 % band where E and nu are read, the peak, and the CI and CD
  thresholds (:mod:`rocklab.results.derived`); other tests: axial stress against axial strain,
  one curve per stage (any curve key ending in ``axial_stress_mpa``; the prefix, e.g. ``c5_``,
  names the stage), lateral strain on a second y axis when recorded;
* ``<k>_brazilian_load_displacement`` (instead of a stress–strain figure): load P [kN/m]
  against diametral displacement [mm], the peak marked with ``sigma_t = 2P/(pi D t)``, the TS
  the test reports;
* ``<k>_<test>_cracks``: cumulative tensile and shear crack counts against axial strain;
* ``<k>_<test>_failure``: the last frame: particles as circles, intact bonds grey, cracks drawn
  across the bond (through the contact point, perpendicular to the line of centres, of the
  bond's width ``2 lambda min(R1, R2)``), tensile red, shear blue (completed from the crack
  log: a frame only lists contacts that still exist);
* ``<k>_<test>_failure_frames``: the same at frames before, at and after the peak;
* ``<k>_<test>_rose``: rose diagram of the crack-plane orientations by mode;
* ``<k>_<test>_envelope``: when the test holds a Mohr–Coulomb fit (summary keys
  ``friction_angle_deg`` and ``cohesion_mpa``), sigma_1 at peak against sigma_3 with the line
  (and the UCS);
* ``<k>_<test>_mohr``: for a test with peak envelope points, the Mohr circles at peak (and the
  UCS's) in the tau–sigma plane with ``tau = C + sigma tan theta``.

Each figure is saved as PNG and SVG. The ``plot_*`` functions draw on a given ``Axes`` (or a new
one), return it and never call ``plt.show()``. Figures are plain ``matplotlib.figure.Figure``
objects rendered by the Agg/SVG canvases, so pyplot's global state and backend are left alone.
Compression is positive throughout.
"""
from __future__ import annotations

import math
import os
import re
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from rocklab.labtests.base import Frame, TestResult
from rocklab.results.store import RunRecord, _as_run, _safe_name

__all__ = ["plot_run", "stages", "plot_stress_strain", "plot_crack_counts",
           "plot_failure_pattern", "plot_envelope", "envelope_points", "save_figure",
           "plot_brazilian_load", "plot_ucs_curves", "plot_failure_frames", "plot_rose",
           "plot_mohr", "calibration_figures", "plot_calibration",
           "plot_calibration_convergence", "plot_calibration_parity",
           "plot_sensitivity_heatmap", "plot_tradeoff_fronts"]

STRESS_SUFFIX = "axial_stress_mpa"
TENSILE_COLOUR = "tab:red"
SHEAR_COLOUR = "tab:blue"
INTACT_COLOUR = "0.6"


def _creator() -> str:
    import rocklab

    return f"rocklab {getattr(rocklab, '__version__', '')}".strip()


def _new_figure(figsize=(6.4, 4.6)):
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _new_axes():
    return _new_figure()[1]


def stages(curves: dict) -> list[str]:
    """Stage prefixes of the stress curves: ``""`` for ``axial_stress_mpa``, ``"c5_"`` for
    ``c5_axial_stress_mpa`` ... (in the order the curves were recorded)."""
    return [k[: -len(STRESS_SUFFIX)] for k in curves if k.endswith(STRESS_SUFFIX)]


def _stage_label(prefix: str, test: str) -> str:
    p = prefix.rstrip("_")
    if not p:
        return test
    m = re.fullmatch(r"c(\d+(?:p\d+)?)", p)
    if m:  # triaxial stage keys: c5_, c2p5_ -> sigma_3 = 5, 2.5 MPa
        return f"σ₃ = {m.group(1).replace('p', '.')} MPa"
    return p


def _stage_sigma3(prefix: str) -> float | None:
    m = re.fullmatch(r"c(\d+(?:p\d+)?)_?", prefix)
    return float(m.group(1).replace("p", ".")) if m else None


def _strain_of(curves: dict, prefix: str, n: int) -> np.ndarray | None:
    for key in (prefix + "axial_strain", "axial_strain"):
        if key in curves and len(curves[key]) == n:
            return np.asarray(curves[key], dtype=float)
    return None


def _origin_axes(ax, xlabel: str, ylabel: str, title: str, legend_size: str | None = None):
    """Label, title and grid a plot whose axes both start at 0, with a legend of
    ``legend_size`` top left if one is asked for and anything is labelled; returns ``ax``."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    if legend_size is not None and ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize=legend_size)
    return ax


def plot_stress_strain(result: TestResult, ax=None):
    """Axial stress [MPa] against axial strain, per stage; lateral strain on a twin axis."""
    if ax is None:
        ax = _new_axes()
    curves = result.curves
    prefixes = stages(curves)
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    twin = None
    handles = []
    for s, prefix in enumerate(prefixes):
        sig = np.asarray(curves[prefix + STRESS_SUFFIX], dtype=float)
        eps = _strain_of(curves, prefix, len(sig))
        if eps is None:
            continue
        colour = colours[s % len(colours)]
        label = f"{_stage_label(prefix, result.test)}: " if len(prefixes) > 1 else ""
        (h,) = ax.plot(eps * 100.0, sig, color=colour, lw=1.6, label=f"{label}axial stress")
        handles.append(h)
        lat_key = prefix + "lateral_strain"
        if lat_key in curves and len(curves[lat_key]) == len(sig):
            if twin is None:
                twin = ax.twinx()
                twin.set_ylabel("lateral strain [%] (compression +)")
            (h2,) = twin.plot(eps * 100.0, np.asarray(curves[lat_key], dtype=float) * 100.0,
                              color=colour, lw=1.0, ls="--", label=f"{label}lateral strain")
            handles.append(h2)
    _origin_axes(ax, "axial strain [%] (compression +)", "axial stress [MPa] (compression +)",
                 f"{result.test}: stress–strain")
    if handles:  # on the top-most axes, so no curve hides it
        (twin or ax).legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                            ncol=2 if len(handles) > 1 else 1, fontsize="small", frameon=False)
    return ax


def plot_crack_counts(result: TestResult, ax=None):
    """Cumulative tensile (red) and shear (blue) crack counts against axial strain."""
    if ax is None:
        ax = _new_axes()
    curves = result.curves
    prefixes = stages(curves) or [""]
    styles = ["-", "--", "-.", ":"]
    for s, prefix in enumerate(prefixes):
        ls = styles[s % len(styles)]
        label = _stage_label(prefix, result.test)
        multi = len(prefixes) > 1
        for mode, colour in (("tensile", TENSILE_COLOUR), ("shear", SHEAR_COLOUR)):
            key = f"{prefix}n_cracks_{mode}"
            if key not in curves:
                continue
            n = np.asarray(curves[key], dtype=float)
            eps = _strain_of(curves, prefix, len(n))
            if eps is None:
                continue
            ax.plot(eps * 100.0, n, color=colour, ls=ls, lw=1.5,
                    label=f"{label}: {mode}" if multi else mode)
    return _origin_axes(ax, "axial strain [%] (compression +)",
                        "number of cracks (broken bonds) [-]", f"{result.test}: cracks by mode",
                        "small")


def _crack_pairs(frame: Frame, cracks: dict | None) -> dict:
    """Every crack up to the frame's step as a crack-log-like dict (particle_i, particle_j,
    mode): the frame's broken bonds and the crack-log events whose contact the frame lacks."""
    state = np.asarray(frame.bond_state).astype(np.int64)
    broken = np.isin(state, (1, 2))
    i = np.asarray(frame.bond_i, dtype=np.int64)[broken]
    j = np.asarray(frame.bond_j, dtype=np.int64)[broken]
    mode = state[broken]
    extra = _missing_cracks(frame, cracks)
    if extra is not None:
        i, j, mode = (np.concatenate([i, extra[0]]), np.concatenate([j, extra[1]]),
                      np.concatenate([mode, extra[2]]))
    return {"particle_i": i, "particle_j": j, "mode": mode.astype(np.int8)}


def plot_failure_pattern(frame: Frame, ax=None, title: str | None = None,
                         cracks: dict | None = None, lam: float = 1.0, legend: bool = True):
    """Particles (faint circles), intact bonds (grey) and cracks by mode (red/blue).

    Cracks are drawn across the bond as PFC draws them: a segment through the contact point,
    perpendicular to the line of centres, of the bond's width ``2 lam min(R1, R2)``
    (:func:`rocklab.results.derived.crack_geometry`), so an axial split shows as a vertical
    line of cracks. A frame lists the contacts that still exist, so a broken bond whose
    particles have since separated is missing from it; with ``cracks`` (the test's crack log,
    columns ``particle_i``, ``particle_j``, ``mode``, ``step``) those events up to the frame's
    step are drawn too, at the particles' current positions.
    """
    from rocklab.results.derived import crack_geometry

    if ax is None:
        ax = _new_axes()
    mm = 1e3
    x = np.asarray(frame.x, dtype=float) * mm
    y = np.asarray(frame.y, dtype=float) * mm
    r = np.asarray(frame.radius, dtype=float) * mm
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                        offsets=np.column_stack([x, y]),
                                        offset_transform=ax.transData, facecolors="0.93",
                                        edgecolors="0.75", linewidths=0.3, zorder=1,
                                        rasterized=True))  # thousands of disks: a bitmap in SVG
    bi = np.asarray(frame.bond_i, dtype=np.int64)
    bj = np.asarray(frame.bond_j, dtype=np.int64)
    state = np.asarray(frame.bond_state).astype(np.int64)
    intact = state == 3
    counts = {"intact bond": int(intact.sum())}
    if intact.any():
        segs = np.stack([np.column_stack([x[bi[intact]], y[bi[intact]]]),
                         np.column_stack([x[bj[intact]], y[bj[intact]]])], axis=1)
        ax.add_collection(LineCollection(segs, colors=INTACT_COLOUR, linewidths=0.4, zorder=2,
                                         rasterized=True))
    geo = crack_geometry(_crack_pairs(frame, cracks), frame, lam)
    for code, colour, z, name in ((1, TENSILE_COLOUR, 3, "tensile crack"),
                                  (2, SHEAR_COLOUR, 4, "shear crack")):
        sel = geo["mode"] == code
        counts[name] = int(sel.sum())
        if sel.any():
            segs = np.stack([np.column_stack([geo["x0"][sel], geo["y0"][sel]]),
                             np.column_stack([geo["x1"][sel], geo["y1"][sel]])], axis=1) * mm
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=1.8, zorder=z,
                                             capstyle="butt"))
    handles = [Line2D([], [], color=c, lw=lw, label=f"{n} ({counts[n]})")
               for n, c, lw in (("intact bond", INTACT_COLOUR, 1.0),
                                ("tensile crack", TENSILE_COLOUR, 2.0),
                                ("shear crack", SHEAR_COLOUR, 2.0))]
    if len(x):
        pad = 0.5 * float(r.max())
        ax.set_xlim(float((x - r).min()) - pad, float((x + r).max()) + pad)
        ax.set_ylim(float((y - r).min()) - pad, float((y + r).max()) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or f"failure pattern ({frame.label}, axial strain "
                          f"{100 * frame.axial_strain:.3g} %)")
    ax._rocklab_handles = handles  # the counts, for a figure-level legend
    if legend:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3,
                  fontsize="small", frameon=False)
    return ax


def _missing_cracks(frame: Frame, cracks: dict | None):
    """Crack-log events (i, j, mode) up to the frame's step whose pair the frame lacks."""
    if not cracks or not all(k in cracks for k in ("particle_i", "particle_j", "mode")):
        return None
    ci = np.asarray(cracks["particle_i"], dtype=np.int64)
    cj = np.asarray(cracks["particle_j"], dtype=np.int64)
    mode = np.asarray(cracks["mode"], dtype=np.int64)
    keep = np.ones(len(ci), dtype=bool)
    if "step" in cracks:
        keep &= np.asarray(cracks["step"]) <= frame.step
    n = len(frame.x)
    keep &= (ci >= 0) & (ci < n) & (cj >= 0) & (cj < n) & np.isin(mode, (1, 2))
    lo, hi = np.minimum(ci, cj), np.maximum(ci, cj)
    fi = np.asarray(frame.bond_i, dtype=np.int64)
    fj = np.asarray(frame.bond_j, dtype=np.int64)
    have = set(zip(np.minimum(fi, fj).tolist(), np.maximum(fi, fj).tolist()))
    keep &= np.fromiter(((a, b) not in have for a, b in zip(lo.tolist(), hi.tolist())),
                        dtype=bool, count=len(lo))
    if not keep.any():
        return None
    return lo[keep], hi[keep], mode[keep]


def envelope_points(result: TestResult) -> tuple[np.ndarray, np.ndarray]:
    """(sigma_3, sigma_1) peak pairs of a multi-stage test [MPa].

    Taken from the curves ``envelope_sigma3_mpa``/``envelope_sigma1_mpa`` when present, else
    from each stage's peak axial stress with sigma_3 from the stage key (``c5_`` -> 5 MPa) or
    from ``params["confining_mpa"]`` in stage order.
    """
    c = result.curves
    if "envelope_sigma3_mpa" in c and "envelope_sigma1_mpa" in c:
        return (np.asarray(c["envelope_sigma3_mpa"], dtype=float),
                np.asarray(c["envelope_sigma1_mpa"], dtype=float))
    prefixes = [p for p in stages(c) if p and len(c[p + STRESS_SUFFIX])]
    s1 = [float(np.nanmax(c[p + STRESS_SUFFIX])) for p in prefixes]
    s3 = [_stage_sigma3(p) for p in prefixes]
    if any(v is None for v in s3):
        conf = result.params.get("confining_mpa") if isinstance(result.params, dict) else None
        s3 = list(conf) if conf is not None and len(conf) == len(s1) else []
    n = min(len(s3), len(s1))
    return np.asarray(s3[:n], dtype=float), np.asarray(s1[:n], dtype=float)


def _has_mc(summary: dict) -> bool:
    return "friction_angle_deg" in summary and "cohesion_mpa" in summary


def _mc_line(ax, phi: float, coh: float, top: float, style: str, color: str, label: str) -> None:
    """sigma_1 = k sigma_3 + sigma_c of theta ``phi`` [deg] and C ``coh`` [MPa] (eqs. 5-6)."""
    if not (math.isfinite(phi) and math.isfinite(coh)):
        return
    sp = math.sin(math.radians(phi))
    k = (1 + sp) / (1 - sp)
    sc = 2 * coh * math.cos(math.radians(phi)) / (1 - sp)
    xs = np.linspace(0.0, top, 50)
    ax.plot(xs, k * xs + sc, style, color=color, label=f"{label}: θ = {phi:.1f}°, C = {coh:.3g} MPa")


def plot_envelope(result: TestResult, ax=None, summary: dict | None = None,
                  ucs_mpa: float | None = None, measured: dict | None = None):
    """sigma_1 at peak against sigma_3 with the Mohr–Coulomb line of the fitted theta and C.

    The line is ``sigma_1 = k sigma_3 + sigma_c`` with ``k = (1 + sin theta)/(1 - sin theta)``
    and ``sigma_c = 2 C cos theta / (1 - sin theta)`` (Dang et al. 2021 eqs. 5–6). ``ucs_mpa``
    adds the simulated UCS at sigma_3 = 0 (it is part of the rock's envelope fit, see
    :func:`rocklab.mechanics.rock_envelope`); ``measured`` (``ucs_mpa``,
    ``friction_angle_deg``, ``cohesion_mpa``, optional ``peaks``: [(sigma_3, sigma_1)]) draws
    the measured UCS, peaks and line beside the simulated ones.
    """
    if ax is None:
        ax = _new_axes()
    summ = summary if summary is not None else result.summary
    s3, s1 = envelope_points(result)
    if len(s3):
        ax.plot(s3, s1, "o", color="k", label="simulated peak strength")
    if ucs_mpa is not None and math.isfinite(ucs_mpa):
        ax.plot([0.0], [ucs_mpa], "s", color="k", label=f"simulated UCS {ucs_mpa:.4g} MPa")
    top = 1.15 * float(s3.max()) if len(s3) else 30.0
    _mc_line(ax, float(summ.get("friction_angle_deg", math.nan)),
             float(summ.get("cohesion_mpa", math.nan)), top, "-", "tab:green",
             "simulated Mohr–Coulomb")
    if measured:
        peaks = np.asarray(measured.get("peaks") or [], float).reshape(-1, 2)
        if len(peaks):
            ax.plot(peaks[:, 0], peaks[:, 1], "o", mfc="none", color="tab:red",
                    label="measured peak strength")
        mu = measured.get("ucs_mpa")
        if mu is not None and math.isfinite(mu):
            ax.plot([0.0], [mu], "s", mfc="none", color="tab:red",
                    label=f"measured UCS {mu:.4g} MPa")
        _mc_line(ax, float(measured.get("friction_angle_deg", math.nan)),
                 float(measured.get("cohesion_mpa", math.nan)), top, "--", "tab:red",
                 "measured Mohr–Coulomb")
    return _origin_axes(ax, "confining stress σ₃ [MPa]", "peak axial stress σ₁ [MPa]",
                        f"{result.test}: strength envelope", "small")


def plot_brazilian_load(result: TestResult, ax=None):
    """Load P per thickness [kN/m] against diametral displacement [mm], the load at which the
    disk split marked with ``sigma_t = 2 P / (pi D t)``, the TS the test reports (revision 2 of
    the Brazilian: the split, not a later maximum of its halves loaded again)
    (:func:`rocklab.results.derived.brazilian_load`); sigma_t = 2P/(pi D t) on the right axis."""
    from rocklab.results.derived import brazilian_load

    if ax is None:
        ax = _new_axes()
    b = brazilian_load(result)
    ax.plot(b["displacement_mm"], b["load_kn_per_m"], color="k", lw=1.6, label="load P")
    ts = b["tensile_strength_mpa"]
    ax.plot([b["peak_displacement_mm"]], [b["peak_load_kn_per_m"]], "*", color="tab:red", ms=12,
            label=f"split: P = {b['peak_load_kn_per_m']:.4g} kN/m, σt = 2P/(πDt) = {ts:.4g} MPa")
    _origin_axes(ax, f"diametral displacement [mm] (D = {b['diameter_mm']:.3g} mm)",
                 "load P per unit thickness [kN/m]", f"{result.test}: load–displacement")
    d_m = b["diameter_mm"] / 1e3
    if d_m > 0 and math.isfinite(d_m):
        # sigma_t [MPa] = 2 P [kN/m] 1e3 / (pi D [m]) / 1e6
        k = 2.0e-3 / (math.pi * d_m)
        sec = ax.secondary_yaxis("right", functions=(lambda p: p * k, lambda s_: s_ / k))
        sec.set_ylabel("σt = 2P/(πDt) [MPa]")
    ax.legend(loc="lower center", fontsize="small")
    return ax


def plot_ucs_curves(result: TestResult, ax=None):
    """Axial stress against axial, lateral and volumetric strain (Martin & Chandler 1994,
    Fig. 2 style), with where E and nu are read (the secant to 50 % of the peak and the 40–60 %
    band of the tangent modulus, :func:`rocklab.labtests.base.moduli_at_half_peak`), the peak,
    and the CI and CD thresholds (:func:`rocklab.results.derived.stress_thresholds`)."""
    from rocklab.results.derived import moduli_window, stress_thresholds, volumetric_strain

    if ax is None:
        ax = _new_axes()
    c = result.curves
    sig = np.asarray(c["axial_stress_mpa"], float)
    eps = np.asarray(c["axial_strain"], float)
    ax.plot(eps * 100, sig, color="k", lw=1.6, label="axial strain εa")
    if "lateral_strain" in c and len(c["lateral_strain"]) == len(sig):
        ax.plot(np.asarray(c["lateral_strain"], float) * 100, sig, color="tab:purple", lw=1.2,
                ls="--", label="lateral strain εl (side gauges)")
    if "circle_lateral_strain" in c and len(c["circle_lateral_strain"]) == len(sig):
        ax.plot(np.asarray(c["circle_lateral_strain"], float) * 100, sig, color="tab:purple",
                lw=1.0, ls=":", label="lateral strain εl (measurement circle)")
    vol = volumetric_strain(result)
    if vol is not None and len(vol[0]) == len(sig):
        ax.plot(vol[0] * 100, sig, color="tab:green", lw=1.4, ls="-.",
                label=f"volumetric strain εv = εa + εl (2D; {vol[1]})")
    w = moduli_window(result)
    ax.axhspan(w["band_lo_mpa"], w["band_hi_mpa"], color="tab:orange", alpha=0.12, lw=0,
               label="40–60 % of peak: tangent E, ν")
    if math.isfinite(w["eps50"]):
        ax.plot([0, w["eps50"] * 100], [0, w["sigma50_mpa"]], color="tab:orange", lw=1.2,
                label=f"E = σ50/ε50 = {w['young_gpa']:.3g} GPa, ν = {w['poisson']:.3g}")
        ax.plot([w["eps50"] * 100], [w["sigma50_mpa"]], "o", color="tab:orange", ms=5)
    ax.plot([w["peak_axial_strain"] * 100], [w["peak_mpa"]], "*", color="tab:red", ms=12,
            label=f"peak: UCS = {w['peak_mpa']:.4g} MPa")
    th = stress_thresholds(result)
    for key, colour, name in (("ci_mpa", "tab:cyan", "CI (crack count)"),
                              ("cd_mpa", "tab:brown", "CD (εv reversal)")):
        v = th[key]
        if math.isfinite(v):
            ax.axhline(v, color=colour, lw=1.0, ls=(0, (4, 2)),
                       label=f"{name} = {v:.3g} MPa ({100 * v / th['peak_mpa']:.0f} % of peak)")
    ax.axvline(0, color="0.5", lw=0.6)
    ax.set_xlabel("strain [%] (compression +: εa right, dilation left)")
    ax.set_ylabel("axial stress [MPa] (compression +)")
    ax.set_title(f"{result.test}: stress–strain, E/ν window, CI and CD")
    ax.grid(True, alpha=0.3)
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize="x-small",
              frameon=False)
    return ax


def plot_failure_frames(result: TestResult, fig=None, lam: float = 1.0, prefix: str = ""):
    """The failure pattern at frames before, at and after the peak, side by side."""
    from rocklab.results.derived import frames_around_peak

    frames = frames_around_peak(result, prefix)
    if fig is None:
        fig = Figure(figsize=(3.6 * max(len(frames), 1), 4.6 if result.test == "brazilian"
                             else 6.2), layout="constrained")
    axes = [fig.add_subplot(1, max(len(frames), 1), k + 1) for k in range(len(frames))]
    cracks = result.cracks if _cracks_match(result, prefix) else None
    for k, (ax, fr) in enumerate(zip(axes, frames)):
        plot_failure_pattern(fr, ax, cracks=cracks, lam=lam, legend=False,
                             title=f"{fr.label}: εa = {100 * fr.axial_strain:.3g} %")
        ax.set_title(ax.get_title() + "\n" + ", ".join(
            f"{n} {h.get_label().split(' (')[1].rstrip(')')}" for n, h in zip(
                ("tensile", "shear"), ax._rocklab_handles[1:])), fontsize="small")
    fig.legend(handles=[Line2D([], [], color=c, lw=lw, label=n) for n, c, lw in (
        ("intact bond", INTACT_COLOUR, 1.0), ("tensile crack", TENSILE_COLOUR, 2.0),
        ("shear crack", SHEAR_COLOUR, 2.0))], loc="outside lower center", ncol=3,
        fontsize="small", frameon=False)
    fig.suptitle(f"{result.test}: cracks across the bonds before, at and after the peak")
    return fig


def _cracks_match(result: TestResult, prefix: str) -> bool:
    """Whether the test's crack log belongs to the frames of ``prefix`` (a triaxial test keeps
    the last stage's log only)."""
    pre = stages(result.curves)
    return not prefix or not pre or prefix == pre[-1]


def plot_rose(result: TestResult, ax=None, lam: float = 1.0, bin_deg: float = 10.0):
    """Rose diagram of the crack-plane orientations (0 deg horizontal, 90 deg axial), tensile
    and shear stacked; orientations from the start frame's geometry (the bonds as installed)."""
    from rocklab.results.derived import crack_geometry

    if ax is None:
        fig = Figure(figsize=(5.2, 5.2), layout="constrained")
        ax = fig.add_subplot(projection="polar")
    frame = result.frames[0] if result.frames else None
    geo = crack_geometry(result.cracks, frame, lam) if frame is not None else None
    edges = np.arange(0.0, 180.0 + bin_deg, bin_deg)
    width = np.radians(bin_deg)
    bottom = np.zeros(len(edges) - 1)
    total = 0
    for code, colour, name in ((1, TENSILE_COLOUR, "tensile"), (2, SHEAR_COLOUR, "shear")):
        if geo is None:
            break
        ang = geo["orientation_deg"][geo["mode"] == code]
        h = np.histogram(ang, bins=edges)[0].astype(float)
        total += int(h.sum())
        for offset in (0.0, 180.0):  # a plane at a is the same as at a + 180
            ax.bar(np.radians(edges[:-1] + offset + 0.5 * bin_deg), h, width=width,
                   bottom=bottom, color=colour, edgecolor="white", lw=0.4,
                   label=f"{name} ({int(h.sum())})" if offset == 0 else None)
        bottom = bottom + h
    ax.set_theta_zero_location("E")
    ax.set_title(f"{result.test}: crack orientations ({total} cracks)", fontsize="medium")
    if total:
        ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.12), fontsize="small")
    return ax


def plot_mohr(result: TestResult, ax=None, summary: dict | None = None,
              ucs_mpa: float | None = None):
    """Mohr circles at peak (one per confinement, and the UCS's at sigma_3 = 0) in the tau–sigma
    plane with the Mohr–Coulomb line ``tau = C + sigma tan theta`` of the fitted theta and C."""
    if ax is None:
        ax = _new_axes()
    summ = summary if summary is not None else result.summary
    s3, s1 = envelope_points(result)
    pts = list(zip(s3.tolist(), s1.tolist()))
    if ucs_mpa is not None and math.isfinite(ucs_mpa):
        pts = [(0.0, float(ucs_mpa))] + pts
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    t = np.linspace(0, math.pi, 120)
    top = 0.0
    for k, (a3, a1) in enumerate(pts):
        cen, rad = 0.5 * (a1 + a3), 0.5 * (a1 - a3)
        ax.plot(cen + rad * np.cos(t), rad * np.sin(t), color=colours[k % len(colours)], lw=1.3,
                label=f"σ₃ = {a3:.3g}, σ₁ = {a1:.4g} MPa" + (" (UCS)" if a3 == 0 else ""))
        top = max(top, a1)
    phi = float(summ.get("friction_angle_deg", math.nan))
    coh = float(summ.get("cohesion_mpa", math.nan))
    if math.isfinite(phi) and math.isfinite(coh):
        xs = np.linspace(0.0, 1.05 * top if top else 50.0, 50)
        ax.plot(xs, coh + xs * math.tan(math.radians(phi)), color="k", lw=1.4,
                label=f"Mohr–Coulomb τ = C + σ tan θ: θ = {phi:.1f}°, C = {coh:.3g} MPa")
    ax.set_aspect("equal", adjustable="box")
    return _origin_axes(ax, "normal stress σ [MPa]", "shear stress τ [MPa]",
                        f"{result.test}: Mohr circles at peak", "x-small")


def save_figure(fig, stem: str | os.PathLike, formats=("png", "svg")) -> list[Path]:
    """Save ``fig`` as ``<stem>.png`` and ``<stem>.svg`` (with creator metadata), then close it."""
    out = []
    creator = _creator()
    for fmt in formats:
        path = Path(f"{os.fspath(stem)}.{fmt}")
        meta = {"Software": creator} if fmt == "png" else {"Creator": creator}
        fig.savefig(path, dpi=150 if fmt == "png" else None, metadata=meta)
        out.append(path)
    return out


def plot_run(run_path: str | os.PathLike | RunRecord, out_dir: str | os.PathLike,
             formats=("png", "svg"), measured: dict | None = None,
             exclude: tuple[str, ...] = ()) -> list[Path]:
    """Write the standard figures of a run (see the module docstring); returns the paths.
    ``measured`` (as :func:`plot_envelope` takes it) goes onto the envelope figure;
    ``exclude`` names figure kinds (``"failure"``, ``"rose"`` ...) not to draw."""
    from rocklab.results.derived import bond_radius_multiplier

    run = _as_run(run_path)
    ucs = run.summary.get("ucs_mpa")
    lam = bond_radius_multiplier(run.spec_resolved)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for k, test in enumerate(run.tests):
        name = f"{k}_{_safe_name(test.test)}"
        c = test.curves
        if test.test == "brazilian" and "axial_stress_mpa" in c and len(c["axial_stress_mpa"]):
            fig, ax = _new_figure((6.4, 4.6))
            plot_brazilian_load(test, ax)
            written += save_figure(fig, out_dir / f"{name}_load_displacement", formats)
        elif stages(c) == [""] and len(c["axial_stress_mpa"]) and "lateral_strain" in c:
            fig, ax = _new_figure((6.8, 5.6))
            plot_ucs_curves(test, ax)
            written += save_figure(fig, out_dir / f"{name}_stress_strain", formats)
        elif stages(c):
            fig, ax = _new_figure((6.4, 4.6))
            plot_stress_strain(test, ax)
            written += save_figure(fig, out_dir / f"{name}_stress_strain", formats)
        if any(key.endswith(("n_cracks_tensile", "n_cracks_shear")) for key in c):
            fig, ax = _new_figure((6.4, 4.6))
            plot_crack_counts(test, ax)
            written += save_figure(fig, out_dir / f"{name}_cracks", formats)
        if test.frames:
            frame = test.frames[-1]
            last = stages(c)[-1] if stages(c) else ""
        if test.frames and "failure" not in exclude:
            fig, ax = _new_figure((6.0, 6.4))
            plot_failure_pattern(frame, ax, title=f"{test.test}: failure pattern ({frame.label}, "
                                                  f"axial strain {100 * frame.axial_strain:.3g} %)",
                                 cracks=test.cracks if _cracks_match(test, last) else None,
                                 lam=lam)
            written += save_figure(fig, out_dir / f"{name}_failure", formats)
        if test.frames and "failure_frames" not in exclude:
            fig = plot_failure_frames(test, lam=lam,
                                      prefix=last if last and any(
                                          f.label.startswith(last) for f in test.frames) else "")
            written += save_figure(fig, out_dir / f"{name}_failure_frames", formats)
        if test.frames and "rose" not in exclude:
            if len(test.cracks.get("particle_i", ())):
                fig = Figure(figsize=(5.2, 5.2), layout="constrained")
                plot_rose(test, fig.add_subplot(projection="polar"), lam=lam)
                written += save_figure(fig, out_dir / f"{name}_rose", formats)
        if _has_mc(test.summary) or len(envelope_points(test)[0]):
            # the rock's envelope (the run's theta and C, fitted with the UCS) when there is one
            rock = run.summary if _has_mc(run.summary) else None
            if _has_mc(test.summary):
                fig, ax = _new_figure((6.0, 4.6))
                plot_envelope(test, ax, summary=rock, ucs_mpa=ucs if rock else None,
                              measured=measured)
                written += save_figure(fig, out_dir / f"{name}_envelope", formats)
            fig, ax = _new_figure((6.4, 4.8))
            plot_mohr(test, ax, summary=rock or test.summary, ucs_mpa=ucs if rock else None)
            written += save_figure(fig, out_dir / f"{name}_mohr", formats)
    # a run-level fit (e.g. combined over several tests) without a test carrying it
    if _has_mc(run.summary) and not any(_has_mc(t.summary) for t in run.tests):
        multi = [t for t in run.tests if len(envelope_points(t)[0])]
        if multi:
            fig, ax = _new_figure((6.0, 4.6))
            plot_envelope(multi[0], ax, summary=run.summary, ucs_mpa=ucs, measured=measured)
            written += save_figure(fig, out_dir / "run_envelope", formats)
    return written


# ---------------------------------------------------------------------------------------------
# calibration figures (a calibration.json document: rocklab calibrate --out DIR)

#: colours of the evaluations' phases (calibration.json's evaluations[].phase, else .stage)
PHASE_COLOURS = {"design": "tab:blue", "batch": "tab:orange", "search": "tab:blue",
                 "newton": "tab:blue", "optimum": "tab:green", "bridge": "tab:purple",
                 "verify": "tab:red"}

#: the surrogate's dimensionless responses as a reader writes them
RESPONSE_LABELS = {"poisson": "ν", "friction_angle_deg": "θ [°]",
                   "log_ucs_over_ts": "ln(UCS/TS)", "log_c_over_ucs": "ln(C/UCS)",
                   "log_e_per_modulus": "ln(E/E_ref)",
                   "log_ucs_per_strength": "ln(UCS/S_ref)"}


def _plain():
    """Tick labels as plain numbers (10, 0.5), not powers of ten."""
    from matplotlib.ticker import FuncFormatter

    return FuncFormatter(lambda v, _: f"{v:g}")


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def plot_calibration_convergence(families: dict, tolerance_percent: float, ax=None):
    """Worst error [%] of every evaluation in the order made, coloured by phase (design,
    batch, optimum, verify), with the best so far and the tolerance line; log scale. An
    implausible evaluation (no finite error) is an ``x`` at the top. ``families``:
    ``{name: [evaluation records]}`` (calibration.json's ``families.<name>.evaluations``);
    more than one family: one marker shape each.

    The error of a design or batch point is the worst error *after the exact scalings* (E by
    the moduli, the strengths balanced; what the surrogate aims at), of the optimum and the
    verifications the worst error as run (:mod:`rocklab.analysis.surrogate`)."""
    ax = ax or _new_axes()
    markers = "os^Dv<>"
    finite = [e["score_percent"] for evs in families.values() for e in evs
              if _finite(e.get("score_percent"))]
    top = max(finite + [tolerance_percent]) * 1.6 if finite else 10 * tolerance_percent
    seen_phase = set()
    for f, (name, evs) in enumerate(families.items()):
        xs = np.arange(1, len(evs) + 1)
        best, running = math.inf, []
        for k, e in enumerate(evs):
            s = e.get("score_percent")
            phase = e.get("phase") or e.get("stage") or "search"
            colour = PHASE_COLOURS.get(phase, "0.4")
            label = phase if phase not in seen_phase else None
            seen_phase.add(phase)
            if _finite(s):
                best = min(best, s)
                ax.plot(xs[k], max(s, 1e-3), marker=markers[f % len(markers)], ls="none",
                        color=colour, label=label, ms=6, zorder=3)
            else:
                ax.plot(xs[k], top, marker="x", ls="none", color=colour, label=label, zorder=3)
            running.append(best if math.isfinite(best) else np.nan)
        ax.plot(xs, running, color="0.3", lw=1.0, drawstyle="steps-post",
                label="best so far" + (f" ({name})" if len(families) > 1 else ""))
    ax.axhline(tolerance_percent, color="k", ls="--", lw=1.0,
               label=f"tolerance {tolerance_percent:g} %")
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(_plain())
    ax.set_xlabel("evaluation (in the order made)")
    ax.set_ylabel("worst error over the deciding targets [%]")
    ax.set_title("convergence")
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_calibration_parity(rows: list[dict], tolerance_percent: float,
                            search_rows: list[dict] | None = None, geometry: str = "",
                            search_geometry: str = ""):
    """Simulated against measured per property (a Figure of two panels).

    Left: simulated against measured, each in its own unit, on log axes with the identity
    line and the tolerance band ``measured (1 +- tol)``; right: the error of the mean,
    ``100 (simulated / measured - 1)`` [%], per property with its 95 % interval (``1.96
    seed_se / measured``, the standard error of the seeds' mean; none where one seed gives
    none) and the tolerance band, on a symmetric-log axis (linear within twice the tolerance)
    so that a far miss and the band are both seen. ``rows``: the
    verification's comparison (``property``, ``measured``, ``simulated``, ``seed_se`` or
    ``seed_std`` with ``n_seeds``, ``decides``); ``search_rows``: the search optimum's at the
    search geometry, drawn hollow beside (the multi-fidelity offset is their difference).
    A property that does not decide (out of reach) is grey."""
    from rocklab.labels import symbol

    fig = Figure(figsize=(9.6, 4.2), layout="constrained")
    ax_p, ax_r = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.3]})
    tol = tolerance_percent / 100.0
    rows = [r for r in rows if _finite(r.get("measured")) and _finite(r.get("simulated"))
            and r["measured"] != 0]
    lo = min([min(r["measured"], r["simulated"]) for r in rows if r["measured"] > 0
              and r["simulated"] > 0] or [0.1])
    hi = max([max(r["measured"], r["simulated"]) for r in rows] or [1.0])
    grid = np.geomspace(lo / 2, hi * 2, 50)
    ax_p.fill_between(grid, grid * (1 - tol), grid * (1 + tol), color="tab:green", alpha=0.15,
                      lw=0, label=f"±{tolerance_percent:g} %")
    ax_p.plot(grid, grid, color="k", lw=0.8)

    def half95(r):
        se = r.get("seed_se")
        if not _finite(se) and _finite(r.get("seed_std")) and r.get("n_seeds", 0) > 1:
            se = r["seed_std"] / math.sqrt(r["n_seeds"])
        return 1.96 * se if _finite(se) else 0.0

    names = [symbol(str(r["property"])) for r in rows]
    x = np.arange(len(rows))
    sets = [(rows, 0.0, "o", f"verification{f' ({geometry})' if geometry else ''}", True)]
    if search_rows:
        by = {r["property"]: r for r in search_rows}
        srows = [by.get(r["property"]) for r in rows]
        sets.append((srows, 0.22, "s", f"search optimum"
                     f"{f' ({search_geometry})' if search_geometry else ''}", False))
    ax_r.axhspan(-tolerance_percent, tolerance_percent, color="tab:green", alpha=0.15, lw=0,
                 label=f"±{tolerance_percent:g} %")
    ax_r.axhline(0.0, color="k", lw=0.8)
    for these, dx, marker, label, filled in sets:
        first = True
        for k, r in enumerate(these):
            if r is None or not (_finite(r.get("measured")) and _finite(r.get("simulated"))):
                continue
            colour = "tab:blue" if r.get("decides", True) else "0.6"
            face = colour if filled else "white"
            m, s, h = float(r["measured"]), float(r["simulated"]), half95(r)
            if filled and m > 0 and s > 0:
                ax_p.errorbar(m, s, yerr=h if h else None, fmt=marker, color=colour, mfc=face,
                              capsize=3)
                ax_p.annotate(names[k], (m, s), textcoords="offset points", xytext=(5, 4),
                              fontsize="small")
            ax_r.errorbar(x[k] + dx, 100.0 * (s / m - 1.0),
                          yerr=100.0 * h / abs(m) if h else None, fmt=marker, color=colour,
                          mfc=face, capsize=3, label=label if first else None)
            first = False
    ax_p.set_xscale("log")
    ax_p.set_yscale("log")
    ax_p.set_xlim(lo / 1.5, hi * 1.5)
    ax_p.set_ylim(lo / 1.5, hi * 1.5)
    ax_p.set_xlabel("measured (each property in its unit)")
    ax_p.set_ylabel("simulated (seeds' mean, 95 % interval)")
    ax_p.set_title("parity")
    ax_p.legend(fontsize="small", loc="upper left")
    ax_r.set_yscale("symlog", linthresh=2.0 * tolerance_percent)
    ax_r.yaxis.set_major_formatter(_plain())
    ax_r.set_xticks(x, names)
    ax_r.set_ylabel("simulated / measured - 1 [%]")
    ax_r.set_title("normalised: error of the mean, 95 % interval")
    ax_r.legend(fontsize="small")
    return fig


def plot_sensitivity_heatmap(sensitivities: dict, ax=None, index: str = "first_order"):
    """The surrogate's Sobol' indices (``index``: ``first_order`` or ``total``) as a heatmap,
    responses by searched parameter, each cell annotated; ``sensitivities``: calibration.json's
    ``sensitivities`` (:func:`rocklab.analysis.surrogate.sensitivities`)."""
    from rocklab.labels import symbol

    ax = ax or _new_axes()
    params = [p["name"] for p in sensitivities.get("parameters", [])]
    responses = list(sensitivities.get("responses", {}))
    data = np.array([[sensitivities["responses"][r][index].get(p, np.nan) for p in params]
                     for r in responses], dtype=float).reshape(len(responses), len(params))
    im = ax.imshow(np.clip(data, 0.0, 1.0), vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
    for i in range(data.shape[0]):
        for j in range(data.shape[1]):
            v = data[i, j]
            ax.text(j, i, "–" if not math.isfinite(v) else f"{max(v, 0.0):.2f}", ha="center",
                    va="center", color="white" if not math.isfinite(v) or v < 0.6 else "black",
                    fontsize="small")
    ax.set_xticks(range(len(params)), [symbol(p) for p in params], rotation=20)
    ax.set_yticks(range(len(responses)), [RESPONSE_LABELS.get(r, r) for r in responses])
    ax.figure.colorbar(im, ax=ax, label="Sobol' " + index.replace("_", "-") + " index [-]")
    ax.set_title("what the surrogate learned: the share of each response's variance")
    return ax


def plot_tradeoff_fronts(tradeoff: dict, tolerance_percent: float, ax=None):
    """Each missed target's trade-off front (calibration.json's ``tradeoff``): its own error
    against the worst of the others after the exact scalings [%], with the tolerance."""
    from rocklab.labels import symbol

    ax = ax or _new_axes()
    for target, front in tradeoff.items():
        pts = [(p["target_error_percent"], p["others_worst_percent"]) for p in front
               if _finite(p.get("target_error_percent"))
               and _finite(p.get("others_worst_percent"))]
        if pts:
            a = np.array(pts)
            ax.plot(a[:, 0], a[:, 1], marker="o", label=symbol(target))
    ax.axvline(tolerance_percent, color="k", ls="--", lw=0.8)
    ax.axhline(tolerance_percent, color="k", ls="--", lw=0.8,
               label=f"tolerance {tolerance_percent:g} %")
    ax.set_xlabel("the missed target's error [%]")
    ax.set_ylabel("worst error of the other targets [%]")
    ax.set_title("trade-off fronts (surrogate's prediction)")
    ax.legend(fontsize="small")
    return ax


def calibration_figures(doc: dict) -> list[tuple[str, Figure]]:
    """The figures of a calibration (``calibration.json`` as a dict): ``convergence``,
    ``parity``, ``sensitivity`` and ``tradeoff``, each where the document holds what it
    draws."""
    tol = float(doc.get("tolerance_percent") or 5.0)
    out: list[tuple[str, Figure]] = []
    fams = {n: f.get("evaluations") or [] for n, f in (doc.get("families") or {}).items()}
    fams = {n: e for n, e in fams.items() if e}
    if fams:
        fig, ax = _new_figure((7.2, 4.4))
        plot_calibration_convergence(fams, tol, ax)
        out.append(("convergence", fig))
    ver = doc.get("verification") or {}
    decides = {r.get("property"): r.get("decides", True) for r in doc.get("comparison") or []}
    rows = [dict(r, decides=decides.get(r.get("property"), True))
            for r in ver.get("comparison") or []]
    geometry = ver.get("geometry", "")
    search_rows, search_geometry = None, ""
    if not rows:  # no verification: the final evaluation's comparison
        n = len(doc.get("seeds") or [])
        rows = [dict(r, n_seeds=n) for r in doc.get("comparison") or []]
        geometry = doc.get("fidelity", "")
    else:
        evs = (doc.get("families") or {}).get(doc.get("model"), {}).get("evaluations") or []
        opt = [e for e in evs if e.get("phase") == "optimum"]
        if opt:
            e = opt[-1]
            search_geometry = e.get("fidelity", "")
            search_rows = [{"property": k, "measured": t, "simulated": e["mean"].get(k),
                            "seed_se": (e.get("se") or {}).get(k) if len(e.get("seeds", [])) > 1
                            else None, "decides": decides.get(k, True)}
                           for k, t in (doc.get("targets") or {}).items() if k in e["mean"]]
    if rows:
        out.append(("parity", plot_calibration_parity(rows, tol, search_rows, geometry,
                                                      search_geometry)))
    sens = doc.get("sensitivities") or {}
    if sens.get("responses") and sens.get("parameters"):
        fig, ax = _new_figure((7.2, 0.9 + 0.55 * len(sens["responses"]) + 1.2))
        plot_sensitivity_heatmap(sens, ax)
        out.append(("sensitivity", fig))
    fronts = {k: v for k, v in (doc.get("tradeoff") or {}).items() if v}
    if fronts:
        fig, ax = _new_figure((6.4, 4.4))
        plot_tradeoff_fronts(fronts, tol, ax)
        out.append(("tradeoff", fig))
    return out


def plot_calibration(doc: dict | str | os.PathLike, out_dir: str | os.PathLike,
                     formats=("png", "svg")) -> list[Path]:
    """Write :func:`calibration_figures` of ``doc`` (a dict, or the path of a calibration.json
    or its folder) into ``out_dir`` as ``calibration_<name>.<fmt>``; returns the paths."""
    import json

    if not isinstance(doc, dict):
        p = Path(doc)
        doc = json.loads((p / "calibration.json" if p.is_dir() else p).read_text("utf-8"))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for name, fig in calibration_figures(doc):
        written += save_figure(fig, out / f"calibration_{name}", formats)
    return written
