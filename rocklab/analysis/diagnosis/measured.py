"""The measured side of a diagnosis: what the checks need from a data set."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MeasuredView"]


@dataclass
class MeasuredView:
    """What the checks need from a :class:`~rocklab.data.dataset.LabDataset`."""

    ucs_curves: list[tuple[str, np.ndarray, np.ndarray]]
    sigma3: np.ndarray
    sigma1: np.ndarray
    groups: dict[tuple[str, float], list[float]]
    ucs: np.ndarray
    ts: np.ndarray
    young_gpa: float | None
    friction_angle_deg: float | None
    friction_source: str
    properties: dict[str, float]
    ucs_estimate_mpa: float | None = None
    """Unconfined strength when the data set has no UCS test: the peaks at the lowest
    confinement if it is below 1 % of their strength (nearly unconfined), else the Mohr–Coulomb
    intercept of the peaks (an extrapolation); None when a UCS is measured or no peaks exist."""
    ucs_estimate_source: str = ""

    @classmethod
    def from_dataset(cls, ds) -> "MeasuredView":
        from rocklab.mechanics import mohr_coulomb_fit
        from rocklab.labtests.base import moduli_at_half_peak

        curves = []
        moduli = []
        for s in ds.specimens:
            if s.test == "ucs" and s.curve is not None:
                c = ds.curve(s)
                curves.append((s.id, np.asarray(c.axial_strain), np.asarray(c.axial_stress_mpa)))
                moduli.append(moduli_at_half_peak(c.axial_strain, c.axial_stress_mpa)["young_gpa"])
        peaks = ds.peaks_by_confinement()
        groups: dict[tuple[str, float], list[float]] = {}
        for (test, s3), members in ds.replicate_groups().items():
            get = ds.tensile_strength_mpa if test == "brazilian" else ds.peak_stress_mpa
            vals = [v for v in (get(m) for m in members) if v is not None]
            if vals:
                groups[(test, float(s3))] = [float(v) for v in vals]
        props = ds.property_values()
        ucs = np.asarray(groups.get(("ucs", 0.0), []), float)
        if not ucs.size and "ucs_mpa" in props:
            ucs = np.asarray([props["ucs_mpa"]])
        ts = np.asarray(groups.get(("brazilian", 0.0), []), float)
        if not ts.size and "tensile_strength_mpa" in props:
            ts = np.asarray([props["tensile_strength_mpa"]])
        young = float(np.mean(moduli)) if moduli else props.get("young_gpa")
        s3 = peaks["sigma3_mpa"].to_numpy(float)
        s1 = peaks["sigma1_mpa"].to_numpy(float)
        theta, src = props.get("friction_angle_deg"), "summary value"
        if np.unique(s3).size >= 2:
            theta = mohr_coulomb_fit(s3, s1)["friction_angle_deg"]
            src = "Mohr–Coulomb fit of the measured peaks"
        est, est_src = None, ""
        if not ucs.size and np.unique(s3).size >= 2:
            low = float(s3.min())
            at_low = float(s1[s3 == low].mean())
            if low <= 0.01 * at_low:
                est, est_src = at_low, f"peaks at sigma3 = {low:g} MPa (nearly unconfined)"
            else:
                est = float(mohr_coulomb_fit(s3, s1)["intercept_mpa"])
                est_src = "Mohr–Coulomb intercept of the peaks (extrapolated: no test below " \
                          f"sigma3 = {low:g} MPa)"
        return cls(curves, s3, s1, groups, ucs, ts, young, theta, src, props, est, est_src)

    def ucs_for_scaling(self) -> float | None:
        """The measured UCS (mean), else :attr:`ucs_estimate_mpa`."""
        return float(self.ucs.mean()) if self.ucs.size else self.ucs_estimate_mpa

    def intercept_ratio(self) -> tuple[float | None, str]:
        """Envelope intercept ratio ``R = 2 C sqrt(q) / UCS`` [-] and its source: from the
        summary UCS, theta and C if the data set gives all three, else the Mohr–Coulomb line
        through the confined peaks (>= 2 confinements) at sigma3 = 0 over the measured UCS;
        (None, why) otherwise."""
        from rocklab.mechanics import envelope_intercept_ratio, mohr_coulomb_fit

        p = self.properties
        if all(k in p for k in ("ucs_mpa", "friction_angle_deg", "cohesion_mpa")):
            return (float(envelope_intercept_ratio(p["ucs_mpa"], p["friction_angle_deg"],
                                                   p["cohesion_mpa"])),
                    "summary UCS, friction angle and cohesion")
        conf = self.sigma3 > 0
        if not self.ucs.size or np.unique(self.sigma3[conf]).size < 2:
            return None, "no UCS with peaks at two or more confinements"
        line = mohr_coulomb_fit(self.sigma3[conf], self.sigma1[conf])
        return (float(line["intercept_mpa"] / self.ucs.mean()),
                "Mohr–Coulomb line through the measured confined peaks over the mean UCS")

    def intercept_log_se(self) -> tuple[float, float] | None:
        """Standard error of ``log R`` and its degrees of freedom when R comes from individual
        peaks (delta method: the OLS intercept's relative standard error and the UCS mean's,
        in quadrature; dof of the line, n - 2); None for summary values or too few points."""
        conf = self.sigma3 > 0
        x, y = self.sigma3[conf], self.sigma1[conf]
        if "cohesion_mpa" in self.properties or self.ucs.size < 2 or x.size < 4:
            return None
        X = np.column_stack([np.ones_like(x), x])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        s2 = float(np.sum((y - X @ coef) ** 2)) / (x.size - 2)
        se_b = float(np.sqrt(s2 * np.linalg.inv(X.T @ X)[0, 0]))
        se_u = float(self.ucs.std(ddof=1) / np.sqrt(self.ucs.size))
        rel = np.hypot(se_b / coef[0], se_u / self.ucs.mean())
        return float(rel), float(x.size - 2)

    def targets(self) -> dict[str, float]:
        """Calibration targets: the summary values, else what the specimens give."""
        t = dict(self.properties)
        if "ucs_mpa" not in t and self.ucs_for_scaling() is not None:
            t["ucs_mpa"] = float(self.ucs_for_scaling())
        if "tensile_strength_mpa" not in t and self.ts.size:
            t["tensile_strength_mpa"] = float(self.ts.mean())
        if "young_gpa" not in t and self.young_gpa:
            t["young_gpa"] = float(self.young_gpa)
        return t

    def tests_and_confinements(self) -> tuple[tuple[str, ...], tuple[float, ...]]:
        tests = []
        if self.ucs.size or self.ucs_curves or "young_gpa" in self.properties:
            tests.append("ucs")
        if self.ts.size:
            tests.append("brazilian")
        conf = tuple(sorted({float(s) for s in self.sigma3 if s > 0}))
        if conf:
            tests.append("triaxial")
        elif self.friction_angle_deg is not None:
            tests.append("triaxial")
            conf = (5.0, 10.0, 20.0)  # the paper's programme, for the simulated friction angle
        if "ucs" not in tests and "triaxial" in tests:
            tests.insert(0, "ucs")
        return tuple(tests), conf
