"""Quantities derived from a stored run for figures, VTK and reports (never stored in result.h5).

* :func:`crack_geometry`: each crack drawn across its bond as PFC draws it: a segment through
  the contact point, perpendicular to the line of centres, of the bond's width
  ``2 lambda min(R1, R2)`` (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329,
  §2.2 and Fig. 8; Itasca PFC "crack" fish: a disk of the bond's radius at the contact);
* :func:`volumetric_strain`: ``eps_v = eps_a + eps_l`` in 2D (plane) — the area strain
  ``eps_xx + eps_yy`` of small-strain theory, the 2D counterpart of ``eps_1 + 2 eps_3`` of a
  cylinder (ISRM 1979/2007 suggested method for deformability in uniaxial compression; Martin
  & Chandler 1994, Int. J. Rock Mech. Min. Sci. 31, 643, eq. 1);
* :func:`stress_thresholds`: the crack-damage threshold CD (stress at the reversal of the
  volumetric strain, Martin & Chandler 1994; Bieniawski 1967) and the crack-initiation
  threshold CI, taken by the crack-count method: the stress where the count of broken bonds
  departs from zero (first exceeds 1 % of the bonds broken at the peak, at least one) — the DEM
  counterpart of the acoustic-emission onset (Eberhardt et al. 1998, Int. J. Rock Mech. Min.
  Sci. 35, 222; Diederichs et al. 2004; Potyondy & Cundall 2004 §3.2 read CI from the crack
  count the same way);
* :func:`brazilian_load`: the Brazilian curve as load P [kN/m] against diametral displacement
  [mm], with ``sigma_t = 2 P / (pi D t)`` as ``rocklab.labtests.brazilian`` computes the TS;
* :func:`moduli_window`: where E and nu are read (``moduli_at_half_peak``).

Compression is positive throughout (so dilation is a negative volumetric strain).
"""
from __future__ import annotations

import math

import numpy as np

from rocklab.labtests.base import Frame, TestResult, moduli_at_half_peak

__all__ = ["bond_radius_multiplier", "crack_geometry", "volumetric_strain", "stress_thresholds",
           "brazilian_load", "moduli_window", "peak_index", "frames_around_peak"]


def bond_radius_multiplier(spec_resolved: dict | None) -> float:
    """lambda of the run's bonds (``pb_radius_multiplier`` or ``fj_radius_multiplier``; 1 when
    the spec names neither)."""
    mat = (spec_resolved or {}).get("material") or {}
    for key in ("pb_radius_multiplier", "fj_radius_multiplier"):
        v = mat.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v) and v > 0:
            return float(v)
    return 1.0


def crack_geometry(cracks: dict | None, frame: Frame, lam: float = 1.0,
                   up_to_step: int | None = None) -> dict[str, np.ndarray]:
    """The cracks of a crack log as oriented segments at the particle positions of ``frame``.

    For a crack between particles i and j (centres ``x_i``, ``x_j``, radii ``R_i``, ``R_j``,
    ``d = |x_j - x_i|``, ``n = (x_j - x_i)/d``): the contact point ``c = x_i + n (R_i + (d - R_i -
    R_j)/2)`` (mid-overlap, mid-gap once the bond has opened), the segment ``c +- (w/2) t`` with
    ``t`` perpendicular to ``n`` and ``w = 2 lambda min(R_i, R_j)`` the bond's width. The crack
    plane's orientation is the angle of ``t`` from the x axis in [0, 180) deg (90 = axial).

    Returns arrays ``x0, y0, x1, y1, cx, cy, width_m, orientation_deg, mode, step`` and
    ``index`` (the crack-log rows) of the cracks with ``step <= up_to_step`` when given, and
    whose particles the frame holds.
    """
    keys = ("x0", "y0", "x1", "y1", "cx", "cy", "width_m", "orientation_deg")
    empty = {k: np.zeros(0) for k in keys}
    empty.update(mode=np.zeros(0, np.int8), step=np.zeros(0, np.int64),
                 index=np.zeros(0, np.int64))
    if not cracks or not all(k in cracks for k in ("particle_i", "particle_j")):
        return empty
    ci = np.asarray(cracks["particle_i"], dtype=np.int64)
    cj = np.asarray(cracks["particle_j"], dtype=np.int64)
    mode = np.asarray(cracks.get("mode", np.ones(len(ci))), dtype=np.int8)
    step = np.asarray(cracks.get("step", np.zeros(len(ci))), dtype=np.int64)
    n = len(frame.x)
    keep = (ci >= 0) & (ci < n) & (cj >= 0) & (cj < n) & (ci != cj)
    if up_to_step is not None:
        keep &= step <= int(up_to_step)
    index = np.nonzero(keep)[0]
    ci, cj, mode, step = ci[keep], cj[keep], mode[keep], step[keep]
    if not len(ci):
        return empty
    x = np.asarray(frame.x, float)
    y = np.asarray(frame.y, float)
    r = np.asarray(frame.radius, float)
    dx, dy = x[cj] - x[ci], y[cj] - y[ci]
    d = np.hypot(dx, dy)
    d = np.where(d > 0, d, 1e-300)
    nx, ny = dx / d, dy / d
    ri, rj = r[ci], r[cj]
    s = ri + 0.5 * (d - ri - rj)
    cx, cy = x[ci] + s * nx, y[ci] + s * ny
    w = 2.0 * float(lam) * np.minimum(ri, rj)
    tx, ty = -ny, nx
    ang = np.degrees(np.arctan2(ty, tx)) % 180.0
    return {"x0": cx - 0.5 * w * tx, "y0": cy - 0.5 * w * ty,
            "x1": cx + 0.5 * w * tx, "y1": cy + 0.5 * w * ty, "cx": cx, "cy": cy,
            "width_m": w, "orientation_deg": ang, "mode": mode, "step": step, "index": index}


def peak_index(stress) -> int:
    return int(np.nanargmax(np.asarray(stress, float))) if len(stress) else 0


def _poisson_pair(test: TestResult, prefix: str = ""):
    """(axial, lateral) strains that give the reported nu: the measurement circle's when the
    UCS reads nu there (its default), else the platens' and the side gauges'."""
    c = test.curves
    src = (test.params or {}).get("poisson_from", "circle") if isinstance(test.params, dict) \
        else "circle"
    if src == "circle" and prefix + "circle_lateral_strain" in c \
            and prefix + "circle_axial_strain" in c:
        return (np.asarray(c[prefix + "circle_axial_strain"], float),
                np.asarray(c[prefix + "circle_lateral_strain"], float), "measurement circle")
    if prefix + "lateral_strain" in c:
        return (np.asarray(c[prefix + "axial_strain"], float),
                np.asarray(c[prefix + "lateral_strain"], float), "side gauges")
    return None


def volumetric_strain(test: TestResult, prefix: str = "") -> tuple[np.ndarray, str] | None:
    """``eps_v = eps_a + eps_l`` (2D plane strain: the area strain; compression +), from the
    strains that give the reported nu (see :func:`_poisson_pair`); ``None`` without a lateral
    strain. Returns (``eps_v``, where the strains come from)."""
    pair = _poisson_pair(test, prefix)
    if pair is None:
        return None
    ax, lat, src = pair
    return ax + lat, src


def stress_thresholds(test: TestResult, prefix: str = "") -> dict[str, float]:
    """CI and CD of a compression curve [MPa] and the strains where they are read.

    ``cd_mpa``: the axial stress at the maximum of ``eps_v`` (its reversal from compaction to
    dilation) before the peak; NaN when ``eps_v`` still grows at the peak (no reversal).
    ``ci_mpa``: the axial stress at the first measurement whose crack count (since the first
    measurement) exceeds 1 % of the count at the peak (at least one crack); NaN without cracks
    before the peak. Also ``ci_axial_strain``, ``cd_axial_strain``, ``peak_mpa``,
    ``ci_over_peak``, ``cd_over_peak``.
    """
    c = test.curves
    out = {k: math.nan for k in ("ci_mpa", "cd_mpa", "ci_axial_strain", "cd_axial_strain",
                                 "ci_over_peak", "cd_over_peak", "peak_mpa")}
    key = prefix + "axial_stress_mpa"
    if key not in c or not len(c[key]):
        return out
    sig = np.asarray(c[key], float)
    eps = np.asarray(c.get(prefix + "axial_strain", np.arange(len(sig))), float)
    k = peak_index(sig)
    out["peak_mpa"] = float(sig[k])
    nt = np.asarray(c.get(prefix + "n_cracks_tensile", np.zeros(len(sig))), float)
    ns = np.asarray(c.get(prefix + "n_cracks_shear", np.zeros(len(sig))), float)
    if len(nt) == len(sig) and len(ns) == len(sig):
        n = nt + ns
        n = n - n[0] if len(n) else n
        level = max(1.0, 0.01 * float(n[k]))
        hit = np.nonzero(n[: k + 1] >= level)[0]
        if len(hit):
            out["ci_mpa"] = float(sig[hit[0]])
            out["ci_axial_strain"] = float(eps[hit[0]])
    vol = volumetric_strain(test, prefix)
    if vol is not None and len(vol[0]) == len(sig):
        ev = vol[0][: k + 1]
        j = int(np.argmax(ev))
        if j < k:  # a reversal before the peak
            out["cd_mpa"] = float(sig[j])
            out["cd_axial_strain"] = float(eps[j])
    if out["peak_mpa"] > 0:
        out["ci_over_peak"] = out["ci_mpa"] / out["peak_mpa"]
        out["cd_over_peak"] = out["cd_mpa"] / out["peak_mpa"]
    return out


def moduli_window(test: TestResult) -> dict[str, float]:
    """Where the UCS test reads E and nu (:func:`rocklab.labtests.base.moduli_at_half_peak`):
    ``sigma_50`` and ``eps_50`` (secant E = sigma_50 / eps_50 from the origin), the 40–60 %
    band of the tangent modulus (``band_lo_mpa``, ``band_hi_mpa``), and E and nu."""
    c = test.curves
    sig = np.asarray(c["axial_stress_mpa"], float)
    eps = np.asarray(c["axial_strain"], float)
    mod = moduli_at_half_peak(eps, sig, c.get("lateral_strain"))
    e = mod["young_gpa"]
    s50 = 0.5 * mod["peak_stress_mpa"]
    return {"sigma50_mpa": s50, "eps50": s50 / (e * 1e3) if e and math.isfinite(e) else math.nan,
            "band_lo_mpa": 0.4 * mod["peak_stress_mpa"], "band_hi_mpa": 0.6 * mod["peak_stress_mpa"],
            "young_gpa": e, "tangent_young_gpa": mod["tangent_young_gpa"],
            "poisson": float(test.summary.get("poisson", mod.get("poisson", math.nan))),
            "peak_mpa": mod["peak_stress_mpa"], "peak_axial_strain": mod["peak_axial_strain"]}


def specimen_diameter_m(test: TestResult) -> float:
    """A disk's diameter: the vessel diameter of its genesis, else the first frame's extent."""
    info = test.specimen_info or {}
    for key in ("diameter_m", "vessel_diameter_m"):
        v = info.get(key)
        if isinstance(v, (int, float)) and v > 0:
            return float(v)
    if test.frames:
        f = test.frames[0]
        return float(np.max(f.y + f.radius) - np.min(f.y - f.radius))
    return math.nan


def brazilian_load(test: TestResult) -> dict:
    """Load P per thickness [kN/m] against diametral displacement [mm] of a Brazilian test.

    The test's "axial stress" curve is ``P / (D t)`` (``brazilian.py``: stress area ``D t``), so
    ``P/t [kN/m] = sigma [MPa] D [m] 1e3`` and ``sigma_t = 2 P / (pi D t) = (2/pi) sigma``, the TS
    the test reports (Dang et al. 2021 eq. 4). The diametral displacement is the platen
    closure, ``axial_strain x D``. Returns ``load_kn_per_m``, ``displacement_mm`` (arrays),
    ``diameter_mm``, ``peak_load_kn_per_m``, ``peak_displacement_mm``, ``tensile_strength_mpa``:
    the "peak" is the load at which the disk split (its halves, pressed on, can carry more;
    :func:`rocklab.labtests.brazilian.split_index`).
    """
    from rocklab.labtests.brazilian import split_index

    c = test.curves
    sig = np.asarray(c["axial_stress_mpa"], float)
    eps = np.asarray(c["axial_strain"], float)
    k = split_index(sig)[1]
    p_rep = test.summary.get("peak_load_kn_per_m")
    if isinstance(p_rep, (int, float)) and math.isfinite(p_rep) and sig[k] > 0:
        d = float(p_rep) / (float(sig[k]) * 1e3)  # the D the test used (its specimen width)
    else:
        d = specimen_diameter_m(test)
    load = sig * d * 1e3
    ts = float(test.summary.get("tensile_strength_mpa", 2.0 * sig[k] / math.pi))
    return {"load_kn_per_m": load, "displacement_mm": eps * d * 1e3, "diameter_mm": d * 1e3,
            "peak_load_kn_per_m": float(load[k]), "peak_displacement_mm": float(eps[k] * d * 1e3),
            "tensile_strength_mpa": ts, "tensile_strength_from_curve_mpa": 2.0 * float(sig[k]) / math.pi}


def frames_around_peak(test: TestResult, prefix: str = "") -> list[Frame]:
    """Up to three frames: the last before the peak, the one at the peak (label ``peak`` or the
    nearest in strain) and the last one (after the peak), without repeats, in strain order."""
    frames = [f for f in test.frames if f.label.startswith(prefix)] if prefix else list(test.frames)
    if not frames:
        return []
    key = prefix + "axial_stress_mpa"
    if key in test.curves and len(test.curves[key]):
        k = peak_index(test.curves[key])
        eps_peak = float(np.asarray(test.curves[prefix + "axial_strain"], float)[k])
    else:
        eps_peak = frames[len(frames) // 2].axial_strain
    at = next((f for f in frames if f.label == prefix + "peak"), None)
    if at is None:
        at = min(frames, key=lambda f: abs(f.axial_strain - eps_peak))
    before = [f for f in frames if f.axial_strain < at.axial_strain and f.axial_strain > 0]
    before = before[-1] if before else None
    after = frames[-1] if frames[-1] is not at else None
    return [f for f in (before, at, after) if f is not None]


def cracks_for_frame(test: TestResult, frame: Frame) -> dict | None:
    """The crack log that belongs to ``frame``: a multi-stage test (triaxial) keeps the log of
    its last stage only, so frames of the other stages get none."""
    prefixes = [k[: -len("axial_stress_mpa")] for k in test.curves if k.endswith("axial_stress_mpa")]
    prefixes = [p for p in prefixes if p]
    if prefixes and not frame.label.startswith(prefixes[-1]):
        return None
    return test.cracks
