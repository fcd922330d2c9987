"""PFC's ``linear`` contact model for spheres (3D), as a pure law of the 3D seam.

Formulation (Itasca PFC 6 manual, "Linear Model",
https://docs.itascacg.com/pfc600/common/contactmodel/linear/doc/manual/cmlinear.html, its
force-displacement law and deformability method; the 2D law is :mod:`rocklab.contact.linear`):

* normal stiffness ``k_n = A E* / L`` with ``A = pi r^2``, ``r = min(R1, R2)``, ``L = R1 + R2``
  between two spheres (``A = pi R^2``, ``L = R``, so ``k_n = pi R E*``, against a wall);
* shear stiffness ``k_s = k_n / kappa*``;
* normal force ``F_n = k_n (overlap + g_r)`` (compression positive, absolute update, no tension;
  ``g_r`` the reference gap, genesis' locked-in forces as in 2D);
* shear force, a vector in the contact plane, updated incrementally: the previous one carried
  into this step's contact plane (:func:`rocklab.contact.law3d.rotate_history`), then
  ``F_s <- F_s - k_s d(delta_s)``; then the Coulomb limit ``|F_s| <= mu F_n``, reached by
  scaling the vector to the limit (PFC 6 linear model, slip: ``F_s = mu F_n F_s* / |F_s*|``);
* optional rolling resistance (PFC 6 "Rolling Resistance Linear Model", ``rrlinear``, as the 2D
  law's): a moment vector in the contact plane, carried into this step's frame, incremented by
  the relative bend rotation, ``M_r <- M_r - k_r d(theta_b)`` with ``k_r = k_s R_eff^2``,
  ``R_eff = R1 R2 / (R1 + R2)``, and capped at ``|M_r| <= mu_r R_eff F_n`` (scaled to the
  limit); zero out of contact. It does not resist twisting.

The law declares ``DIMENSION = 3``: :func:`rocklab.engine.kernel.for_law` composes the 3D loop
with it.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rocklab.contact.law import (
    ContactMaterial,
    ParameterError,
    UnbondedContactModel,
    compose_material,
    contact_radii,
)
from rocklab.contact.law3d import rotate_history, shear_update
# the locked-in forces at installation are the 2D law's (they read only the contact geometry),
# and so are the parameters (E, 1/kappa, mu, mu_r), their spec form and an unbonded contact's
# persistence
from rocklab.contact.linear import (  # noqa: F401
    LinearLaw,
    LinearModel,
    LinearParams,
    keep_locked_in_forces,
    persistent,
)

#: the seam's dimension (rocklab.contact.law3d)
DIMENSION = 3

#: per-contact floats: the shear force vector [N] (global components, history), PFC's
#: reference gap g_r [m] and the rolling-resistance moment vector [N m]
FLOAT_FIELDS = ("shear_force_x", "shear_force_y", "shear_force_z", "reference_gap_m",
                "rolling_moment_x", "rolling_moment_y", "rolling_moment_z")
STATE_FIELDS: tuple[str, ...] = ()
F_FSX = 0
F_FSY = 1
F_FSZ = 2
F_RGAP = 3
F_MRX = 4


#: the law's parameters, SI (what the jitted functions receive as ``prm``): the 2D law's
Linear3Law = LinearLaw


@njit(inline="always", cache=True)
def sphere_normal_stiffness(radius_i, radius_j, emod_pa):
    """Linear normal stiffness between two spheres, ``k_n = pi min(R1,R2)^2 E / (R1+R2)`` [N/m]
    (PFC 6 linear model, deformability method)."""
    rmin = radius_i if radius_i < radius_j else radius_j
    return math.pi * rmin * rmin * emod_pa / (radius_i + radius_j)


@njit(inline="always", cache=True)
def release(cf, cs, c):
    cf[c, F_FSX] = 0.0
    cf[c, F_FSY] = 0.0
    cf[c, F_FSZ] = 0.0
    cf[c, F_MRX] = 0.0
    cf[c, F_MRX + 1] = 0.0
    cf[c, F_MRX + 2] = 0.0


@njit(inline="always", cache=True)
def rolling_moment3(cf, c, pair, fn, ks, prm):
    """The rolling-resistance moment on ``j`` this step (module docstring; PFC 6 ``rrlinear``),
    stored in the row; ``fn`` the compression-positive normal force, ``ks`` the shear
    stiffness."""
    nx = pair.nx
    ny = pair.ny
    nz = pair.nz
    reff = pair.ri * pair.rj / (pair.ri + pair.rj)
    kr = ks * reff * reff
    mx, my, mz = rotate_history(pair, cf[c, F_MRX], cf[c, F_MRX + 1], cf[c, F_MRX + 2])
    s = mx * nx + my * ny + mz * nz
    dt_n = pair.dthx * nx + pair.dthy * ny + pair.dthz * nz
    mx -= s * nx + kr * (pair.dthx - dt_n * nx)
    my -= s * ny + kr * (pair.dthy - dt_n * ny)
    mz -= s * nz + kr * (pair.dthz - dt_n * nz)
    cap = prm.rolling_friction * reff * fn
    mag = math.sqrt(mx * mx + my * my + mz * mz)
    scale = cap / mag if mag > cap else 1.0
    scale = scale if fn > 0.0 else 0.0
    mx *= scale
    my *= scale
    mz *= scale
    cf[c, F_MRX] = mx
    cf[c, F_MRX + 1] = my
    cf[c, F_MRX + 2] = mz
    return mx, my, mz


@njit(inline="always", cache=True)
def stiffness(cf, cs, c, ri, rj, prm):
    """``k_n + k_s`` and the rotational ``k_s R^2`` of each sphere (PFC manual, "Mechanical
    timestep determination")."""
    kn = sphere_normal_stiffness(ri, rj, prm.emod_pa)
    ks = kn * prm.inv_kratio
    return kn + ks, ks * ri * ri, ks * rj * rj


@njit(inline="always", cache=True)
def interact(cf, cs, c, pair, prm, log):
    """One step of the linear contact with its reference gap and optional rolling resistance;
    returns ``(F_n, F_sx, F_sy, F_sz, M_rx, M_ry, M_rz, nev)`` on ``j`` (contract of
    :mod:`rocklab.contact.law3d`; no breaks)."""
    nx = pair.nx
    ny = pair.ny
    nz = pair.nz
    kn = sphere_normal_stiffness(pair.ri, pair.rj, prm.emod_pa)
    ks = kn * prm.inv_kratio
    ov = pair.overlap + cf[c, F_RGAP]
    fn = kn * ov if ov > 0.0 else 0.0
    fx, fy, fz = shear_update(pair, cf[c, F_FSX], cf[c, F_FSY], cf[c, F_FSZ], ks)
    # Coulomb: scaled to mu F_n when beyond it (out of contact F_n = 0 clears it)
    cap = prm.friction * fn
    mag = math.sqrt(fx * fx + fy * fy + fz * fz)
    scale = cap / mag if mag > cap else 1.0
    fx *= scale
    fy *= scale
    fz *= scale
    cf[c, F_FSX] = fx
    cf[c, F_FSY] = fy
    cf[c, F_FSZ] = fz
    mx = 0.0
    my = 0.0
    mz = 0.0
    if prm.rolling_friction > 0.0:
        mx, my, mz = rolling_moment3(cf, c, pair, fn, ks, prm)
    return fn, fx, fy, fz, mx, my, mz, log.nev


def material_si(emod_pa: float, kratio: float, friction: float, rolling_friction: float = 0.0,
                plugin=None) -> ContactMaterial:
    """The engine material of an unbonded linear sphere material in SI units; rejects
    non-physical values (:class:`~rocklab.contact.law.ParameterError` naming the field)."""
    for name, value in (("emod_pa", emod_pa), ("kratio", kratio)):
        if not (value > 0) or not math.isfinite(value):
            raise ParameterError(f"{name}: must be > 0 (got {value!r})")
    for name, value in (("friction", friction), ("rolling_friction", rolling_friction)):
        if not (value >= 0) or not math.isfinite(value):
            raise ParameterError(f"{name}: must be >= 0 and finite (got {value!r})")
    law = Linear3Law(float(emod_pa), 1.0 / float(kratio), float(friction),
                     float(rolling_friction))
    return compose_material(__name__, law, plugin or MODEL, emod_pa,
                            math.pi * float(emod_pa) * (1.0 + law.inv_kratio))


# -- Python-side helpers shared by the 3D laws built on the linear contact -------------------
def linear_normal_stiffness(model) -> np.ndarray:
    """``k_n = pi min(R1,R2)^2 E / (R1+R2)`` of each live contact [N/m]."""
    ri, rj = contact_radii(model)
    return math.pi * np.minimum(ri, rj) ** 2 * model.material.law.emod_pa / (ri + rj)


def normal_forces(model) -> np.ndarray:
    """Compression-positive linear normal force of each live contact [N]."""
    *_, overlap = model.contact_geometry()
    c = model.contacts
    ov = overlap + c.cf[: c.count, F_RGAP]
    return linear_normal_stiffness(model) * np.maximum(ov, 0.0)


def strain_energy_j(model) -> float:
    """Energy in the linear springs of the live contacts and the wall contacts [J]:
    ``F_n^2 / (2 k_n) + |F_s|^2 / (2 k_s)`` per touching contact, ``k_n,w u^2 / 2`` per wall
    contact."""
    c = model.contacts
    n = c.count
    e = 0.0
    if n:
        *_, overlap = model.contact_geometry()
        kn = linear_normal_stiffness(model)
        ks = kn * model.material.law.inv_kratio
        ov = np.maximum(overlap + c.cf[:n, F_RGAP], 0.0)
        fs2 = np.sum(c.cf[:n, F_FSX:F_FSZ + 1] ** 2, axis=1)
        e += float(np.sum(0.5 * kn * ov**2 + np.where(ov > 0, 0.5 * fs2 / ks, 0.0)))
    wc = model.wall_contacts
    if wc.count:
        pw = wc.particle[: wc.count]
        ww = wc.wall[: wc.count]
        w = model.walls
        p = model.particles
        sd = ((p.x[pw] - w.px[ww]) * w.nx[ww] + (p.y[pw] - w.py[ww]) * w.ny[ww]
              + (p.z[pw] - w.pz[ww]) * w.nz[ww])
        ov = np.maximum(p.radius[pw] - sd, 0.0)
        e += float(np.sum(0.5 * math.pi * p.radius[pw] * model.material.wall_emod_pa * ov**2))
    return e


class Linear3Params(LinearParams):
    """Parameters of the linear sphere contact: the 2D model's
    (:class:`rocklab.contact.linear.LinearParams`), the same names, units and limits."""


class Linear3Model(UnbondedContactModel):
    """The plugin object of ``linear3d`` (unbonded spheres): the 3D form of ``linear`` (its
    ``model3d``), which a spec with 3D specimens runs; not an entry point of its own."""

    name = "linear3d"
    Params = Linear3Params
    description = ("PFC linear contact between spheres: k_n = pi r^2 E*/L, k_s = k_n/kappa, "
                   "no tension, Coulomb friction on the shear-force vector")

    def material(self, params: Linear3Params) -> ContactMaterial:
        return material_si(params.emod_gpa * 1e9, params.kratio, params.friction,
                           params.rolling_friction, plugin=self)

    def validate(self, material: ContactMaterial) -> None:
        law = material.law
        material_si(law.emod_pa, 1.0 / law.inv_kratio, law.friction, law.rolling_friction,
                    plugin=self)

    # no bonds; with packing_emod_pa the locked-in forces are kept (reference gaps): the 2D
    # hook, whose reference-gap update reads only the model's contact geometry
    install = LinearModel.install

    normal_forces = staticmethod(normal_forces)
    strain_energy_j = staticmethod(strain_energy_j)


MODEL = Linear3Model()
