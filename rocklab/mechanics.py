"""Rock-mechanics formulas below the lab tests: strength envelopes from peak stresses,
Mohr–Coulomb (Dang et al. 2021 eqs. 5–6) and Hoek–Brown.

The lab tests (triaxial) fit envelopes with these; the analyses use the same functions, so the
layers run one way: mechanics -> lab tests -> analysis.

Mohr–Coulomb in principal stresses: ``sigma_1 = k sigma_3 + sigma_c``; the friction angle is
``theta = arcsin((k - 1)/(k + 1))`` (eq. 5) and the cohesion ``C = sigma_c (1 - sin theta) /
(2 cos theta)`` (eq. 6). Hoek–Brown for intact rock (Hoek & Brown 1980; s = 1, a = 0.5):
``sigma_1 = sigma_3 + sigma_ci sqrt(m_i sigma_3 / sigma_ci + 1)``. Stresses in MPa,
compression positive.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares


def mohr_coulomb_fit(sigma3_mpa, sigma1_mpa) -> dict[str, float | list[float]]:
    """Least-squares line through (sigma_3, sigma_1) peaks and the derived theta and C."""
    s3 = np.asarray(sigma3_mpa, dtype=float)
    s1 = np.asarray(sigma1_mpa, dtype=float)
    if len(s3) < 2 or np.ptp(s3) == 0:
        raise ValueError("a Mohr–Coulomb fit needs peaks at two or more confinements")
    k, sigma_c = np.polyfit(s3, s1, 1)
    resid = s1 - (k * s3 + sigma_c)
    out: dict[str, float | list[float]] = {
        "slope_k": float(k), "intercept_mpa": float(sigma_c),
        "residuals_mpa": resid.tolist(),
        "rms_residual_mpa": float(np.sqrt(np.mean(resid**2))),
    }
    if k > 1:
        theta = math.asin((k - 1) / (k + 1))
        out["friction_angle_deg"] = math.degrees(theta)
        out["cohesion_mpa"] = float(sigma_c * (1 - math.sin(theta)) / (2 * math.cos(theta)))
    else:
        out["friction_angle_deg"] = math.nan
        out["cohesion_mpa"] = math.nan
    n = len(s3)
    out["aic"] = _aic(resid, 2) if n > 2 else math.nan
    return out


def hoek_brown_fit(sigma3_mpa, sigma1_mpa) -> dict[str, float | list[float]]:
    """Fit sigma_ci and m_i of the intact Hoek–Brown criterion (s = 1, a = 1/2)."""
    s3 = np.asarray(sigma3_mpa, dtype=float)
    s1 = np.asarray(sigma1_mpa, dtype=float)
    if len(s3) < 2:
        raise ValueError("a Hoek–Brown fit needs two or more peaks")

    def model(p, x):
        sci, m = p
        return x + sci * np.sqrt(np.maximum(m * x / sci + 1.0, 0.0))

    sci0 = max(float(np.min(s1[s3 == s3.min()])) - float(s3.min()), 1.0)
    res = least_squares(lambda p: model(p, s3) - s1, x0=[sci0, 10.0],
                        bounds=([1e-6, 1e-6], [1e5, 1e3]))
    resid = s1 - model(res.x, s3)
    return {"sigma_ci_mpa": float(res.x[0]), "m_i": float(res.x[1]),
            "residuals_mpa": resid.tolist(),
            "rms_residual_mpa": float(np.sqrt(np.mean(resid**2))),
            "aic": _aic(resid, 2) if len(s3) > 2 else math.nan}


def _aic(resid: np.ndarray, n_params: int) -> float:
    n = len(resid)
    rss = float(np.sum(resid**2))
    if rss <= 0:
        return -math.inf
    return n * math.log(rss / n) + 2 * n_params


#: how the rock's theta and C are fitted: ``with_ucs`` takes the UCS as the peak at sigma_3 = 0
#: beside the triaxial peaks (Dang et al. 2021 §2.1.4 fit "the ultimate principal stress
#: relationship curve"; rocklab's L32 runs refitted so give the intercept ratio
#: 2 C sqrt(q) / UCS = 1.023-1.086, median 1.053, against the paper's PFC2D 1.008-1.080, median
#: 1.038, where the triaxial peaks alone give 1.057-1.215); ``triaxial_only`` fits the confined
#: peaks alone
ENVELOPE_FITS = ("with_ucs", "triaxial_only")


def rock_envelope(ucs_mpa: float | None, sigma3_mpa, sigma1_mpa,
                  fit: str = "with_ucs") -> dict[str, float | list[float]]:
    """theta and C of the rock (:func:`mohr_coulomb_fit`) from the triaxial peaks and, with
    ``fit = "with_ucs"`` and a finite ``ucs_mpa``, the UCS as the point at sigma_3 = 0."""
    if fit not in ENVELOPE_FITS:
        raise ValueError(f"envelope fit must be one of {', '.join(ENVELOPE_FITS)} (got {fit!r})")
    s3 = [float(v) for v in sigma3_mpa]
    s1 = [float(v) for v in sigma1_mpa]
    if fit == "with_ucs" and ucs_mpa is not None and math.isfinite(ucs_mpa):
        s3, s1 = [0.0, *s3], [float(ucs_mpa), *s1]
    return mohr_coulomb_fit(s3, s1)


def refit_with_ucs(ucs_mpa, friction_angle_deg, cohesion_mpa,
                   confining_mpa=(5.0, 10.0, 20.0)) -> tuple[np.ndarray, np.ndarray]:
    """theta [deg] and C [MPa] of the ``with_ucs`` fit, from a ``triaxial_only`` fit's theta and
    C and the UCS, taking the triaxial peaks on their fitted line at ``confining_mpa`` (exact
    when the peaks are collinear; otherwise it drops their residuals, a few MPa in rocklab's
    runs). For tables that kept theta and C but not the peaks."""
    u = np.asarray(ucs_mpa, float)
    s = np.sin(np.radians(np.asarray(friction_angle_deg, float)))
    q = (1 + s) / (1 - s)
    a = 2 * np.asarray(cohesion_mpa, float) * np.sqrt(q)
    s3 = np.array([0.0, *confining_mpa])
    # least squares of (0, UCS) and (s3_k, a + q s3_k): closed form of np.polyfit's line
    dev = s3 - s3.mean()
    slope = (dev[0] * u + np.sum(dev[1:]) * a + q * np.sum(dev[1:] * s3[1:])) / np.sum(dev**2)
    mean_s1 = (u + len(confining_mpa) * a + q * np.sum(s3[1:])) / len(s3)
    intercept = mean_s1 - slope * s3.mean()
    theta = np.arcsin((slope - 1) / (slope + 1))
    return np.degrees(theta), intercept * (1 - np.sin(theta)) / (2 * np.cos(theta))


def envelope_intercept_ratio(ucs_mpa, friction_angle_deg, cohesion_mpa):
    """``2 C sqrt(q) / UCS`` with ``q = (1 + sin theta) / (1 - sin theta)`` [-].

    The Mohr–Coulomb line ``sigma_1 = 2 C sqrt(q) + q sigma_3`` fitted to the triaxial peaks,
    evaluated at ``sigma_3 = 0`` and divided by the measured UCS: 1 for a straight envelope
    through the UCS, above 1 for a concave one (the line through the confined peaks passes over
    the UCS), below 1 when the confined peaks lie low.
    """
    s = np.sin(np.radians(friction_angle_deg))
    return 2.0 * np.asarray(cohesion_mpa) * np.sqrt((1 + s) / (1 - s)) / np.asarray(ucs_mpa)
