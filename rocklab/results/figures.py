"""The standard figures of a run (matplotlib, Agg backend).

Per test (as in Dang et al. 2021, Figs. 1, 2 and 5):

* ``<k>_<test>_stress_strain``: axial stress against axial strain, one curve per stage (any
  curve key ending in ``axial_stress_mpa``; the prefix, e.g. ``c5_``, names the stage), lateral
  strain on a second y axis when recorded;
* ``<k>_<test>_cracks``: cumulative tensile and shear crack counts against axial strain;
* ``<k>_<test>_failure``: the last frame: particles as circles, intact bonds grey, bonds broken in
  tension red and in shear blue (completed from the crack log: a frame only lists contacts that
  still exist);
* ``<k>_<test>_envelope``: when the test holds a Mohr–Coulomb fit (summary keys
  ``friction_angle_deg`` and ``cohesion_mpa``), sigma_1 at peak against sigma_3 with the line.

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
           "plot_failure_pattern", "plot_envelope", "envelope_points", "save_figure"]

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
    ax.set_xlabel("axial strain [%] (compression +)")
    ax.set_ylabel("axial stress [MPa] (compression +)")
    ax.set_title(f"{result.test}: stress–strain")
    ax.grid(True, alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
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
    ax.set_xlabel("axial strain [%] (compression +)")
    ax.set_ylabel("number of cracks (broken bonds) [-]")
    ax.set_title(f"{result.test}: cracks by mode")
    ax.grid(True, alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize="small")
    return ax


def plot_failure_pattern(frame: Frame, ax=None, title: str | None = None,
                         cracks: dict | None = None):
    """Particles (faint circles), intact bonds (grey) and broken bonds by mode (red/blue).

    A frame lists the contacts that still exist, so a broken bond whose particles have since
    separated is missing from it. With ``cracks`` (the test's crack log, columns
    ``particle_i``, ``particle_j``, ``mode``, ``step``) those events up to the frame's step are
    drawn too, between the particles' current positions.
    """
    if ax is None:
        ax = _new_axes()
    mm = 1e3
    x = np.asarray(frame.x, dtype=float) * mm
    y = np.asarray(frame.y, dtype=float) * mm
    r = np.asarray(frame.radius, dtype=float) * mm
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                        offsets=np.column_stack([x, y]),
                                        offset_transform=ax.transData, facecolors="0.93",
                                        edgecolors="0.75", linewidths=0.3, zorder=1))
    bi = np.asarray(frame.bond_i, dtype=np.int64)
    bj = np.asarray(frame.bond_j, dtype=np.int64)
    state = np.asarray(frame.bond_state).astype(np.int64)
    extra = _missing_cracks(frame, cracks)
    if extra is not None:
        bi = np.concatenate([bi, extra[0]])
        bj = np.concatenate([bj, extra[1]])
        state = np.concatenate([state, extra[2]])
    segs = np.stack([np.column_stack([x[bi], y[bi]]), np.column_stack([x[bj], y[bj]])], axis=1) \
        if len(bi) else np.zeros((0, 2, 2))
    counts = {}
    for code, colour, lw, z, name in ((3, INTACT_COLOUR, 0.4, 2, "intact bond"),
                                      (1, TENSILE_COLOUR, 1.6, 3, "tensile crack"),
                                      (2, SHEAR_COLOUR, 1.6, 4, "shear crack")):
        sel = state == code
        counts[name] = int(sel.sum())
        if sel.any():
            ax.add_collection(LineCollection(segs[sel], colors=colour, linewidths=lw, zorder=z))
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
    ax.set_xlabel("confining stress σ₃ [MPa]")
    ax.set_ylabel("peak axial stress σ₁ [MPa]")
    ax.set_title(f"{result.test}: strength envelope")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize="small")
    return ax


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
             formats=("png", "svg"), measured: dict | None = None) -> list[Path]:
    """Write the standard figures of a run (see the module docstring); returns the paths.
    ``measured`` (as :func:`plot_envelope` takes it) goes onto the envelope figure."""
    run = _as_run(run_path)
    ucs = run.summary.get("ucs_mpa")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for k, test in enumerate(run.tests):
        name = f"{k}_{_safe_name(test.test)}"
        if stages(test.curves):
            fig, ax = _new_figure((6.4, 4.6))
            plot_stress_strain(test, ax)
            written += save_figure(fig, out_dir / f"{name}_stress_strain", formats)
        if any(key.endswith(("n_cracks_tensile", "n_cracks_shear")) for key in test.curves):
            fig, ax = _new_figure((6.4, 4.6))
            plot_crack_counts(test, ax)
            written += save_figure(fig, out_dir / f"{name}_cracks", formats)
        if test.frames:
            frame = test.frames[-1]
            fig, ax = _new_figure((6.0, 6.4))
            plot_failure_pattern(frame, ax, title=f"{test.test}: failure pattern ({frame.label}, "
                                                  f"axial strain {100 * frame.axial_strain:.3g} %)",
                                 cracks=test.cracks)
            written += save_figure(fig, out_dir / f"{name}_failure", formats)
        if _has_mc(test.summary):
            fig, ax = _new_figure((6.0, 4.6))
            # the rock's envelope (the run's theta and C, fitted with the UCS) when there is one
            rock = run.summary if _has_mc(run.summary) else None
            plot_envelope(test, ax, summary=rock, ucs_mpa=ucs if rock else None,
                          measured=measured)
            written += save_figure(fig, out_dir / f"{name}_envelope", formats)
    # a run-level fit (e.g. combined over several tests) without a test carrying it
    if _has_mc(run.summary) and not any(_has_mc(t.summary) for t in run.tests):
        multi = [t for t in run.tests if len(envelope_points(t)[0])]
        if multi:
            fig, ax = _new_figure((6.0, 4.6))
            plot_envelope(multi[0], ax, summary=run.summary, ucs_mpa=ucs, measured=measured)
            written += save_figure(fig, out_dir / "run_envelope", formats)
    return written
