"""One :class:`Effect` per model deficiency: its check, its accepted cause, its extension.

A new effect (for example an envelope-slope or
dilatancy check for grain interlock) is one :func:`register_effect` call; its extension may be one that does not run yet (``fit=None``), and is
then named in the report without a fitted gain. The strength-ratio and envelope-intercept
findings share :data:`FLAT_JOINT`, which is fitted once for both.

Causes: Potyondy & Cundall 2004 (bonded-particle model limitations), Potyondy 2012 (flat joints), Walsh 1965 (crack closure); each Effect cites its own.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from rocklab.analysis.diagnosis.effects import EffectResult
from rocklab.analysis.diagnosis import checks, extension_fits
from rocklab.analysis.diagnosis.extension_fits import ExtensionRun
from rocklab.analysis.diagnosis.measured import MeasuredView
from rocklab.analysis.diagnosis.simulation import SimulatedSet

__all__ = ["Effect", "Extension", "CATALOGUE", "register_effect", "get_effect",
           "effect_names", "FLAT_JOINT"]


@dataclass(frozen=True)
class Extension:
    """A model extension that addresses an effect.

    Attributes
    ----------
    contact_model : str
        The contact-model plugin that carries the mechanism.
    parameters : tuple of str
        Its parameters the fit searches (or would search).
    text : str
        One line for the report.
    fit : callable, optional
        ``fit(run: ExtensionRun, effects_found: list[str]) -> dict`` (the gain record, see
        :func:`.extension_fits.verdict`); ``None`` while the model does
        not exist yet.
    key : str
        Extensions with the same key are fitted once for all the findings that name them.
    """

    contact_model: str
    parameters: tuple[str, ...]
    text: str
    fit: Callable[[ExtensionRun, list[str]], dict] | None = None
    key: str = ""

    @property
    def available(self) -> bool:
        return self.fit is not None

    def as_dict(self) -> dict[str, Any]:
        return {"contact_model": self.contact_model, "parameters": list(self.parameters),
                "text": self.text}


@dataclass(frozen=True)
class Effect:
    """One deficiency: ``check(meas, sim, ctx) -> EffectResult``, its cause and extension."""

    name: str
    check: Callable[[MeasuredView, SimulatedSet, checks.CheckContext], EffectResult]
    cause: str
    extension: Extension | None
    references: tuple[str, ...] = field(default_factory=tuple)
    variant: Callable[[EffectResult], tuple[str, Extension | None] | None] | None = None
    """Optional: a (cause, extension) for a result that the default does not describe (for
    example a strength below the model family's reach, where the fix is not interlock)."""

    def resolve(self, result: EffectResult) -> tuple[str, Extension | None]:
        """The cause and extension that belong to this result."""
        if self.variant is not None:
            v = self.variant(result)
            if v is not None:
                return v
        return self.cause, self.extension


def _fit_closure(run: ExtensionRun, found: list[str]) -> dict:
    return extension_fits.extend_closure(run)


def _fit_scatter(run: ExtensionRun, found: list[str]) -> dict:
    return extension_fits.extend_scatter(run)


def _fit_rolling(run: ExtensionRun, found: list[str]) -> dict:
    return extension_fits.extend_interlock(run, found)


def _fit_flat_joint(run: ExtensionRun, found: list[str]) -> dict:
    # the flat-joint record answers only the interlock findings it was fitted for
    return extension_fits.extend_flat_joint(
        run, [f for f in found if f in ("strength_ratio", "envelope_intercept")])


CLOSURE_SPRINGS = Extension(
    "pb_microcracks", ("crack_fraction", "crack_closure_strain"),
    "open microcracks: contact model pb_microcracks (crack_fraction, crack_closure_strain: "
    "closure springs that carry load after their gap closes)", _fit_closure, "pb_microcracks")
ROLLING_RESISTANCE = Extension(
    "pb_rolling", ("rolling_friction",),
    "grain interlock: contact model pb_rolling (rolling_friction, PFC rrlinear rolling "
    "resistance)", _fit_rolling, "pb_rolling")
WEIBULL_STRENGTHS = Extension(
    "pb_weibull", ("strength_distribution", "strength_cov"),
    "heterogeneity: contact model pb_weibull (Weibull bond strengths with strength_cov)",
    _fit_scatter, "pb_weibull")
FLAT_JOINT = Extension(
    "flat_joint", ("emod_gpa", "kratio", "fj_tensile_mpa", "fj_cohesion_mpa", "friction"),
    "grain interlock: contact model flat_joint (Potyondy 2012, ARMA 12-501): faceted "
    "interfaces of N_r elements that break one at a time and keep compression and friction, "
    "so a damaged contact still resists rotation; fitted to UCS, TS, E and nu, theta and C "
    "predicted", _fit_flat_joint, "flat_joint")
"""The interlock extension of the strength-ratio and envelope-intercept findings: the calibration
of ``flat_joint`` on the UCS and Brazilian properties, theta and C held out
(:func:`~.extension_fits.extend_flat_joint`)."""
NO_FURTHER_INTERLOCK = Extension(
    "none", (), "none in rocklab beyond the flat joint: its measured reach does not cover this "
    "either; report it as a declared discrepancy (clumped or polygonal grains would be next)",
    None, "none_beyond_flat_joint")

CATALOGUE: dict[str, Effect] = {}
"""The effects the diagnosis checks, in report order."""


def register_effect(effect: Effect, *, replace: bool = False) -> Effect:
    """Add an effect to :data:`CATALOGUE` (after the others, so it joins the Holm family)."""
    if effect.name in CATALOGUE and not replace:
        raise ValueError(f"effect {effect.name!r} is already registered")
    CATALOGUE[effect.name] = effect
    return effect


def get_effect(name: str) -> Effect:
    try:
        return CATALOGUE[name]
    except KeyError:
        raise KeyError(f"unknown effect {name!r}; known: {', '.join(CATALOGUE)}") from None


def effect_names() -> tuple[str, ...]:
    return tuple(CATALOGUE)


register_effect(Effect(
    "crack_closure", checks.check_crack_closure,
    "pre-existing open microcracks and grain-boundary gaps close under load (stress-dependent "
    "stiffness); a freshly bonded BPM is linear from the origin", CLOSURE_SPRINGS,
    ("notes §2.3", "notes §3.5")))
CURVATURE_BELOW_CAUSE = (
    "the measured envelope bends down and rises more slowly with confinement than the model's: "
    "strength lost to pressure (pore collapse, grain crushing, the brittle-ductile transition "
    "of a porous or weak rock), which bonded rigid disks do not have; rotation resistance "
    "would steepen the model's envelope further")


def _curvature_variant(result: EffectResult) -> tuple[str, Extension | None] | None:
    """A concave residual whose line falls with sigma3 (the rock gains less strength with
    confinement than the model): not interlock, and nothing in rocklab adds it."""
    coefs = (result.evidence.get("residual") or {}).get("linear_coefs") or []
    if len(coefs) == 2 and coefs[1] < 0:
        return CURVATURE_BELOW_CAUSE, NO_EXTENSION_BELOW
    return None


register_effect(Effect(
    "envelope_curvature", checks.check_envelope_curvature,
    "round particles give a low, constant friction angle (no grain interlock); the measured "
    "envelope bends down (Hoek–Brown), the model's is straight (Mohr–Coulomb)",
    ROLLING_RESISTANCE, ("notes §2.2", "notes §3.6"), _curvature_variant))
register_effect(Effect(
    "envelope_convexity", checks.check_envelope_convexity,
    "round grains roll where interlocked grains cannot: the measured peaks gain strength with "
    "confinement faster and faster than the model's (a convex residual), which resistance to "
    "grain rotation gives (Iwashita & Oda 1998); in rocklab's own engine data hidden rolling "
    "friction shows as exactly this (validation/diagnosis/interlock_fast.md)",
    ROLLING_RESISTANCE, ("Iwashita & Oda 1998", "notes §2.2")))
register_effect(Effect(
    "strength_scatter", checks.check_strength_scatter,
    "rock is heterogeneous (grain size, flaws, mineralogy); a BPM with uniform bond strengths "
    "scatters only by packing", WEIBULL_STRENGTHS, ("notes §2.6",)))
NO_EXTENSION_BELOW = Extension(
    "none", (), "none in rocklab: a bonded round-particle model is already at the low end; "
    "report it as a declared discrepancy (a compaction/cap or grain-crushing model would be "
    "needed)", None, "none_below")


INTERLOCK_CAUSE = (
    "round, parallel-bonded grains without interlock: a broken parallel bond loses all "
    "resistance to rotation (its moment goes with its tension), so once bonds break the grains "
    "roll; the compression/tension ratio and the envelope (its friction angle and its "
    "intercept under the UCS) cannot follow a hard, interlocked rock (Potyondy & Cundall 2004; "
    "Potyondy 2012, ARMA 12-501)")


def _interlock_variant(result: EffectResult) -> tuple[str, Extension | None] | None:
    """A material that already is a flat joint: nothing further in rocklab to propose."""
    if result.evidence.get("model") == "flat_joint":
        return INTERLOCK_CAUSE.replace("round, parallel-bonded grains", "round grains even with "
                                       "flat joints"), NO_FURTHER_INTERLOCK
    return None


def _ratio_variant(result: EffectResult) -> tuple[str, Extension | None] | None:
    dirs = result.evidence.get("outside_directions") or []
    if dirs and all(d == "below" for d in dirs):
        return ("the measured friction angle or UCS/TS is lower than any parallel-bond "
                "calibration of the family reaches: a porous or weakly cemented rock whose "
                "strength is limited by pore collapse, compaction and grain crushing, which bonded "
                "rigid disks do not have", NO_EXTENSION_BELOW)
    return _interlock_variant(result)


register_effect(Effect(
    "strength_ratio", checks.check_strength_ratio, INTERLOCK_CAUSE, FLAT_JOINT,
    ("notes §2.1", "notes §2.2", "Potyondy & Cundall 2004", "Potyondy 2012"), _ratio_variant))
register_effect(Effect(
    "envelope_intercept", checks.check_envelope_intercept, INTERLOCK_CAUSE, FLAT_JOINT,
    ("notes §2.2", "Potyondy 2012"), _interlock_variant))
