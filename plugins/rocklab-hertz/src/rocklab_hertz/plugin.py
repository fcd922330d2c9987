"""The ``hertz`` contact-model plugin object: parameters, engine material and Python-side hooks.

The jitted law is :mod:`rocklab_hertz.law` (formulation, 2D adaptation and state layout are
documented there). This module uses rocklab's public plugin API only: ``rocklab.contact.law``
(``ContactMaterial``, ``ParameterError``) and the ``Model`` observables the hooks receive.

Walls
-----
rocklab's walls are the engine's, not the law's: linear and frictionless, ``k_n,w = 2 t E_w``
with the material's ``wall_emod_pa``. A Hertz contact's stiffness depends on the grain size, a
constant wall modulus cannot, so the plugin asks for a reference grain radius ``R_ref``
(``reference_radius_mm``, default 1 mm; set it to about the largest grain radius) and takes

    ``2 t E_w = dF_n/du`` of a disk of radius ``R_ref`` against a plane (``R~ -> 2 R_ref``, the
    formula's own limit) at an overlap of ``0.01 R_ref``, i.e.
    ``E_w = 0.75 (h_n/t_0)|_{R~=2 R_ref} sqrt(0.01 R_ref)``,

the same overlap at which :func:`rocklab_hertz.law.stiffness` floors a contact's stiffness for
the timestep. ``floor_stiffness_n_m`` (a particle without contacts) is the stiffer of that wall
contact and a disk-disk contact ``k_n + k_s`` of two ``R_ref`` disks at ``0.01 R~``, per metre
of thickness as the engine expects.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from pydantic import ConfigDict, Field

from rocklab.contact.law import (ContactMaterial, MaterialParams, ParameterError,
                                  UnbondedContactModel)
from rocklab_hertz import law as hertz_law

_NUM = {"allow_inf_nan": False}


class HertzParams(MaterialParams):
    """Grain properties of PFC's Hertz model (PFC's ``hz_shear``, ``hz_poiss``, ``fric``).

    ``BOUNDS`` are the physical ranges a calibration searches in (the Field limits, with
    Poisson's ratio kept non-negative).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "shear_modulus_gpa": (0.01, 1000.0),
        "poisson": (0.0, 0.5),
        "friction": (0.0, 5.0),
        "reference_radius_mm": (0.001, 1000.0),
    }

    shear_modulus_gpa: float = Field(ge=0.01, le=1000.0, **_NUM,
                                     description="grain shear modulus G (PFC hz_shear) [GPa]")
    poisson: float = Field(gt=-1.0, le=0.5, **_NUM,
                           description="grain Poisson's ratio nu (PFC hz_poiss), -1 < nu <= 0.5 "
                                       "[-]")
    friction: float = Field(ge=0.0, le=5.0, **_NUM,
                            description="Coulomb friction coefficient mu (PFC fric) [-]")
    reference_radius_mm: float = Field(1.0, ge=0.001, le=1000.0, **_NUM,
                                       description="grain radius R_ref at which the linear walls "
                                                   "and the free-particle timestep floor match "
                                                   "the Hertz stiffness at 1 % overlap; about "
                                                   "the largest grain radius [mm]")


def wall_emod_pa(law: hertz_law.HertzLaw, reference_radius_m: float) -> float:
    """Linear wall modulus ``E_w`` [Pa] matching a disk of radius ``R_ref`` against a plane at
    an overlap of ``0.01 R_ref`` (module docstring): ``2 t E_w = 1.5 (t/t_0) h_n(2 R_ref) u^{1/2}``."""
    eps = law.timestep_overlap_ratio
    return 0.75 * law.hn_coef * math.sqrt(2.0 * reference_radius_m * eps * reference_radius_m)


def floor_stiffness_n_m(law: hertz_law.HertzLaw, reference_radius_m: float) -> float:
    """Stiffest single contact a contact-free particle could meet, per metre of thickness [N/m]:
    the wall contact of :func:`wall_emod_pa` or a disk-disk contact ``k_n + k_s`` of two
    ``R_ref`` disks at an overlap of ``0.01 R~``."""
    r = reference_radius_m
    wall = 2.0 * wall_emod_pa(law, r)
    su = math.sqrt(r * law.timestep_overlap_ratio * r)  # sqrt(R~ u), R~ = r, u = eps r
    disk = 1.5 * law.hn_coef * su + law.ks_coef * su
    return max(wall, disk)


def material_si(shear_modulus_pa: float, poisson: float, friction: float,
                reference_radius_m: float = 1e-3, plugin=None, params=None) -> ContactMaterial:
    """The engine material of a Hertz grain material in SI units."""
    law = hertz_law.law_params(shear_modulus_pa, poisson, friction)
    plugin = plugin or MODEL
    return ContactMaterial(
        model=plugin.name, law_module=hertz_law.__name__, law=law,
        float_fields=hertz_law.FLOAT_FIELDS, state_fields=hertz_law.STATE_FIELDS,
        wall_emod_pa=wall_emod_pa(law, reference_radius_m),
        floor_stiffness_n_m=floor_stiffness_n_m(law, reference_radius_m), bonded=False,
        params=params if params is not None else law, plugin=plugin)


# -- Python-side observables (numpy versions of the law's closed forms) -----------------------
def _live(model):
    """Per live contact: effective radius R~, overlap u >= 0 and the shear force."""
    c = model.contacts
    n = c.count
    i, j, *_, overlap = model.contact_geometry()
    r = model.particles.radius
    ri, rj = r[i], r[j]
    return 2.0 * ri * rj / (ri + rj), np.maximum(overlap, 0.0), c.cf[:n, hertz_law.F_FS]


def normal_forces(model) -> np.ndarray:
    """Compression-positive Hertz normal force ``(t/t_0) h_n u^{3/2}`` of each live contact [N]."""
    rt, u, _ = _live(model)
    return model.thickness_m * model.material.law.hn_coef * np.sqrt(rt) * u**1.5


def strain_energy_j(model) -> float:
    """Elastic energy of the live contacts and the wall contacts [J].

    Normal: ``int F_n du = (2/5) (t/t_0) h_n u^{5/2}``; shear: ``F_s^2 / (2 k_s)`` at the current
    ``k_s`` (exact for a shear force built up at constant normal force, as for PFC's linear
    spring energy); walls: ``(1/2) 2 t E_w u_w^2``.
    """
    e = 0.0
    if model.contacts.count:
        law = model.material.law
        t = model.thickness_m
        rt, u, fs = _live(model)
        en = 0.4 * t * law.hn_coef * np.sqrt(rt) * u**2.5
        ks = t * law.ks_coef * np.sqrt(rt * u)
        es = np.divide(fs**2, 2.0 * ks, out=np.zeros_like(ks), where=ks > 0)
        e += float(np.sum(en) + np.sum(es))
    wc = model.wall_contacts
    if wc.count:
        pw = wc.particle[: wc.count]
        ww = wc.wall[: wc.count]
        w = model.walls
        p = model.particles
        sd = (p.x[pw] - w.x0[ww]) * w.nx[ww] + (p.y[pw] - w.y0[ww]) * w.ny[ww]
        ov = np.maximum(p.radius[pw] - sd, 0.0)
        e += float(np.sum(0.5 * 2 * model.thickness_m * model.material.wall_emod_pa * ov**2))
    return e


class HertzModel(UnbondedContactModel):
    """Contact-model plugin object for ``hertz`` (PFC's Hertz model, unbonded grains).

    ``install`` (no bonds, nothing locked in: the Hertz contacts start from their geometric
    overlaps, so a specimen packed with a linear ``packing_emod_pa`` carries Hertz forces, not
    the packing's; let it settle), ``bond_summary`` and ``max_breaks`` are the defaults of
    :class:`rocklab.contact.law.UnbondedContactModel`."""

    name = "hertz"
    Params = HertzParams
    description = ("PFC Hertz contact: F_n = h_n u^1.5, k_s(F_n) Mindlin, Coulomb friction, "
                   "no tension (rocklab-hertz)")
    #: what the conformance kit cannot guess (SMOKE_MATERIAL supplies `friction`): glass beads
    conformance_params: ClassVar[dict] = {"shear_modulus_gpa": 29.0, "poisson": 0.25}

    def material(self, params: HertzParams) -> ContactMaterial:
        """The engine material of validated ``params`` (GPa and mm converted to SI)."""
        return material_si(params.shear_modulus_gpa * 1e9, params.poisson, params.friction,
                           params.reference_radius_mm * 1e-3, plugin=self, params=params)

    # -- Python-side hooks (rocklab.contact.law) ---------------------------------------------
    def validate(self, material: ContactMaterial) -> None:
        """Reject a non-physical SI material (one built by code, not from ``Params``): raises
        :class:`~rocklab.contact.law.ParameterError` naming the field and value."""
        law = material.law
        g = law.shear_modulus_pa
        if not (g > 0) or not math.isfinite(g):
            raise ParameterError(f"shear_modulus_pa: must be > 0 and finite (got {g!r})")
        nu = law.poisson
        if not (-1.0 < nu <= 0.5):
            raise ParameterError(f"poisson: must be in (-1, 0.5] (got {nu!r})")
        if not (law.friction >= 0) or not math.isfinite(law.friction):
            raise ParameterError(f"friction: must be >= 0 and finite (got {law.friction!r})")
        for name in ("wall_emod_pa", "floor_stiffness_n_m"):
            v = getattr(material, name)
            if not (v > 0) or not math.isfinite(v):
                raise ParameterError(f"{name}: must be > 0 and finite (got {v!r}); check "
                                     f"reference_radius_mm")

    #: compression-positive normal force per live contact [N]; elastic energy in the contacts
    #: and walls [J]
    normal_forces = staticmethod(normal_forces)
    strain_energy_j = staticmethod(strain_energy_j)


MODEL = HertzModel()
