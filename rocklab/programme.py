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
The UCS test reports its failure pattern (:func:`rocklab.labtests.base.failure_pattern`): crack
counts by mode and the localization index and band angle of all its cracks and of those formed
after the peak; :data:`LOCALIZED_INDEX` says when a failure counts as localized.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from rocklab.labtests.base import FAILURE_KEYS, LOCALIZED_INDEX  # noqa: F401 (re-exported)

#: the UCS test's other readings of E and nu, kept by :func:`run_seed` (``ucs_measures``; the
#: reported ``young_gpa`` is the paper's secant from the origin at 50 % of the peak): the tangent
#: E between 40 and 60 % of the peak, the secant E to the peak [GPa], and nu from the measurement
#: circle, the side gauges and the tangent (:func:`rocklab.labtests.base.moduli_at_half_peak`)
UCS_MEASURES = ("tangent_young_gpa", "secant_young_gpa", "poisson_circle", "poisson_gauges",
                "tangent_poisson")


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
        counts by mode, localization index and band angle of the UCS test; ``ucs_measures``:
        the UCS test's :data:`UCS_MEASURES`; ``triaxial``:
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
        out["ucs_failure"] = {k: float(s[k]) for k in FAILURE_KEYS}
        # the other readings of E and nu, for studies of how the way a property is measured
        # changes the offsets to another code
        out["ucs_measures"] = {k: float(s[k]) for k in UCS_MEASURES}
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
