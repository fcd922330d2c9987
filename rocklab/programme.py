"""The lab programme: the fidelity ladder and one packing seed's run of UCS, Brazilian and
triaxial tests, through the registries.

Calibration, the discrepancy analysis and studies all simulate "the lab programme of a data
set" many times, at a chosen specimen size (the fidelity) and packing seed. This module is the
one place that does it: the contact model comes from ``rocklab.contact_models`` by name, the
tests from ``rocklab.labtests``, so a third-party model or test runs here as a built-in does.

Fidelity
--------
A :class:`Fidelity` names the specimen sizes (rectangle width x height, disk diameter, in mm);
the particle size stays the paper's (R_min 0.3 mm, R_max/R_min 1.66, Table 3), so a lower
fidelity is a smaller specimen with fewer particles, not a coarser one. ``paper`` is Dang et al.
2021's geometry (40 x 80 mm rectangles, a 40 mm disk).

Failure pattern
---------------
:func:`crack_localization` measures how concentrated the UCS test's cracks are: the specimen is
cut into square cells about four mean particle diameters wide, and ``A_80`` is the smallest
fraction of cells that holds 80 % of the cracks. Damage spread evenly gives ``A_80 = 0.8``; a
single band or axial split gives a small ``A_80``. The index ``1 - A_80 / 0.8`` is 0 for uniform
damage and tends to 1 for a single narrow band. The band's orientation is the principal axis of
the cracks in the densest cells (0 deg horizontal, 90 deg axial).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

#: the localization index above which a UCS failure counts as localized (a band or a split
#: holding 80 % of the cracks in at most 40 % of the specimen area)
LOCALIZED_INDEX = 0.5


@dataclass(frozen=True)
class Fidelity:
    """Specimen sizes of one rung of the ladder [mm]."""

    name: str
    rect_width_mm: float
    rect_length_mm: float
    disk_diameter_mm: float


FIDELITIES = {f.name: f for f in (
    Fidelity("tiny", 8.0, 16.0, 10.0),
    Fidelity("fast", 16.0, 32.0, 20.0),
    Fidelity("standard", 24.0, 48.0, 30.0),
    Fidelity("paper", 40.0, 80.0, 40.0),
)}


def fidelity(name: str | Fidelity) -> Fidelity:
    """The fidelity called ``name`` (a ValueError names the allowed ones)."""
    if isinstance(name, Fidelity):
        return name
    if name not in FIDELITIES:
        raise ValueError(f"fidelity: must be one of {', '.join(FIDELITIES)} (got {name!r})")
    return FIDELITIES[name]


@dataclass(frozen=True)
class Programme:
    """Which tests a seed runs: ``tests`` among ucs, brazilian, triaxial; the triaxial
    confinements [MPa]; the platen speed [m/s]; how theta and C are fitted
    (:data:`rocklab.mechanics.ENVELOPE_FITS`)."""

    tests: tuple[str, ...] = ("ucs", "brazilian", "triaxial")
    confining_mpa: tuple[float, ...] = (5.0, 10.0, 20.0)
    platen_velocity_m_s: float = 0.05
    envelope_fit: str = "with_ucs"

    @property
    def n_tests(self) -> int:
        """Lab tests per seed (a triaxial test counts once per confinement)."""
        return sum(len(self.confining_mpa) if t == "triaxial" else 1 for t in self.tests)


def specimens(fid: str | Fidelity, seed: int, genesis: dict[str, Any] | None = None) -> dict:
    """The rectangle and disk :class:`~rocklab.genesis.specimen.SpecimenSpec` of a fidelity;
    ``genesis`` holds SpecimenSpec fields other than the geometry and seed (e.g.
    ``installation_gap_ratio``, ``genesis``) applied to both."""
    from rocklab.genesis.specimen import SpecimenSpec

    f = fidelity(fid)
    extra = dict(genesis or {})
    return {"rect": SpecimenSpec(shape="rectangle", width_mm=f.rect_width_mm,
                                 length_mm=f.rect_length_mm, seed=seed, **extra),
            "disk": SpecimenSpec(shape="disk", diameter_mm=f.disk_diameter_mm, seed=seed,
                                 **extra)}


def material(model: str, params: dict[str, float]):
    """The engine material of contact model ``model`` (by registry name) with ``params``."""
    from rocklab import plugins

    plugin = plugins.contact_models.get(model)
    return plugin.material(plugin.Params(**params))


def crack_localization(x_m, y_m, width_m: float, height_m: float, x0_m: float, y0_m: float,
                       cell_m: float) -> dict[str, float]:
    """Localization index and band angle of a crack cloud (module docstring)."""
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    if len(x) < 10:
        return {"crack_localization": math.nan, "crack_band_angle_deg": math.nan}
    nx = max(int(round(width_m / cell_m)), 1)
    ny = max(int(round(height_m / cell_m)), 1)
    ix = np.clip(((x - x0_m) / width_m * nx).astype(int), 0, nx - 1)
    iy = np.clip(((y - y0_m) / height_m * ny).astype(int), 0, ny - 1)
    counts = np.bincount(iy * nx + ix, minlength=nx * ny)
    order = np.argsort(counts)[::-1]
    cum = np.cumsum(counts[order])
    k80 = int(np.searchsorted(cum, 0.8 * len(x))) + 1
    a80 = k80 / (nx * ny)
    dense = np.isin(iy * nx + ix, order[:k80])
    xs, ys = x[dense] - x[dense].mean(), y[dense] - y[dense].mean()
    cov = np.cov(np.vstack([xs, ys]))
    w, v = np.linalg.eigh(cov)
    major = v[:, int(np.argmax(w))]
    angle = math.degrees(math.atan2(abs(major[1]), abs(major[0])))
    return {"crack_localization": float(1.0 - a80 / 0.8), "crack_band_angle_deg": float(angle)}


def run_seed(model: str, params: dict[str, float], seed: int, fid: str | Fidelity,
             programme: Programme = Programme(), curves: bool = False,
             genesis: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run the lab programme on one packing seed; top level so process pools can pickle it.
    ``genesis``: specimen fields applied to every specimen (:func:`specimens`).

    Returns
    -------
    dict
        ``seed``, ``fidelity``, ``model``; ``properties``: ``ucs_mpa``, ``young_gpa``,
        ``poisson``, ``tensile_strength_mpa``, ``friction_angle_deg``, ``cohesion_mpa``,
        ``sigma1_at_<s3>_mpa`` (those the programme's tests give); ``ucs_failure``: crack
        counts by mode, localization index and band angle of the UCS test; ``triaxial``:
        {sigma3: sigma1 peak} [MPa]; with ``curves`` the UCS curve (``ucs_curve``: axial
        strain, axial stress [MPa], lateral strain); ``n_tests``; ``wall_s``.
    """
    from rocklab import plugins
    from rocklab.labtests.base import TestContext
    from rocklab.mechanics import rock_envelope

    t0 = time.perf_counter()
    f = fidelity(fid)
    ctx = TestContext(specimens(f, seed, genesis), material(model, params), seed=seed)
    common = dict(platen_velocity_m_s=programme.platen_velocity_m_s, frames=0)
    props: dict[str, float] = {}
    out: dict[str, Any] = {"seed": int(seed), "fidelity": f.name, "model": model}
    if "ucs" in programme.tests:
        test = plugins.labtests.get("ucs")
        r = test().run(ctx, test.Params(specimen="rect", **common))
        s = r.summary
        props.update(ucs_mpa=float(s["ucs_mpa"]), young_gpa=float(s["young_gpa"]),
                     poisson=float(s["poisson"]))
        spec = ctx.specimens["rect"]
        sp = ctx.specimen("rect")  # cached: the packing the test ran on
        x0, x1 = float(np.min(sp.x - sp.radius)), float(np.max(sp.x + sp.radius))
        y0, y1 = float(np.min(sp.y - sp.radius)), float(np.max(sp.y + sp.radius))
        cell = 4.0 * spec.r_min_mm * (1 + spec.r_ratio) * 1e-3  # ~4 mean diameters
        cr = r.cracks
        loc = crack_localization(cr.get("x_m", []), cr.get("y_m", []), x1 - x0, y1 - y0,
                                 x0, y0, cell)
        modes = np.asarray(cr.get("mode", []), dtype=int)
        out["ucs_failure"] = {"n_cracks_tensile": int((modes == 1).sum()),
                              "n_cracks_shear": int((modes == 2).sum()), **loc}
        if curves:
            out["ucs_curve"] = {k: np.asarray(r.curves[k]).tolist()
                                for k in ("axial_strain", "axial_stress_mpa", "lateral_strain")
                                if k in r.curves}
    if "brazilian" in programme.tests:
        test = plugins.labtests.get("brazilian")
        b = test().run(ctx, test.Params(specimen="disk", **common)).summary
        props["tensile_strength_mpa"] = float(b["tensile_strength_mpa"])
    if "triaxial" in programme.tests and programme.confining_mpa:
        test = plugins.labtests.get("triaxial")
        t = test().run(ctx, test.Params(specimen="rect", confining_mpa=list(programme.confining_mpa),
                                        **common)).summary
        out["triaxial"] = {}
        for s3 in programme.confining_mpa:
            peak = float(t[f"c{s3:g}_".replace(".", "p") + "sigma1_peak_mpa"])
            props[f"sigma1_at_{s3:g}_mpa"] = peak
            out["triaxial"][float(s3)] = peak
        env = rock_envelope(props.get("ucs_mpa"), list(out["triaxial"]),
                            list(out["triaxial"].values()), programme.envelope_fit)
        props.update(friction_angle_deg=float(env["friction_angle_deg"]),
                     cohesion_mpa=float(env["cohesion_mpa"]))
    out["properties"] = props
    out["n_tests"] = programme.n_tests
    out["wall_s"] = time.perf_counter() - t0
    return out
