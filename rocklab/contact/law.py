"""The contact-law seam: what a contact-model plugin gives the engine, and what it gets back.

A contact model is two things:

* a **law module**: an importable Python module of pure ``@njit`` functions of one pair's
  kinematics and the pair's own state row (jax-md's pair functions; LIGGGHTS' sub-models). The
  engine generates one time loop per law module (:func:`rocklab.engine.kernel.for_law`, from
  the template :mod:`rocklab.engine.kernel_template`), so the law is inlined into the contact
  loop and costs nothing at run time;
* a **plugin object** (the entry point in ``rocklab.contact_models``) with pydantic ``Params``,
  ``material(params) -> ContactMaterial`` and the Python-side hooks below.

This module describes the 2D seam (disks). A law module for spheres declares ``DIMENSION = 3``
and follows :mod:`rocklab.contact.law3d` (its ``Pair3``, forces and couples as vectors); the
engine then composes the 3D loop with it (:mod:`rocklab.engine.kernel3d`).

Per-contact state
-----------------
Every ball-ball contact owns one row of a float64 array ``cf[capacity, NF]`` and one row of an
int8 array ``cs[capacity, NS]``; the law names the columns (``ContactMaterial.float_fields`` and
``state_fields``). A row of zeros is a fresh, unbonded contact that has just been detected: every
law must treat it as such. The engine keeps rows sorted by pair key, carries them over neighbour
rebuilds and never reads their meaning.

The law module's functions (all ``@njit(inline="always", cache=True)``)
-----------------------------------------------------------------------
``interact(cf, cs, c, pair, prm, log) -> (fn, fs, moment, nev)``
    One step of contact ``c`` between disks ``pair.i < pair.j``. ``pair`` is the engine's
    :class:`Pair` of this step (the pair's kinematics: radii, unit normal from ``i`` to ``j``,
    overlap, lever arms, the step's relative displacement increments, the contact point and the
    disk thickness; units in its docstring), ``prm`` the law's NamedTuple
    (``ContactMaterial.law``), ``log`` the crack log's :class:`EventLog` (buffers, the count so
    far, step and time). Returns the force on ``j``, ``fn n + fs t`` with the tangent
    ``t = (-n_y, n_x)`` and ``fn`` compression-positive [N], the couple on ``j`` about the
    contact point [N m] (``i`` gets the opposite force and couple; the engine adds the lever-arm
    moments), and the new event count: ``log.nev`` plus the breaks the law logged with
    :func:`log_break` (a law that cannot break returns ``log.nev``).
``persistent(cf, cs, c) -> bool``
    Whether the contact must be kept and computed although the disks do not touch (an intact
    bond, an active flat-joint interface). A non-persistent contact whose disks are apart is not
    computed: the engine calls ``release`` instead and drops it at the next rebuild unless it is
    still a neighbour candidate.
``release(cf, cs, c)``
    Clear the history of a non-persistent contact whose disks are apart.
``stiffness(cf, cs, c, ri, rj, prm, t) -> (k_translation, k_rotation_i, k_rotation_j)``
    The contact's share of the particles' translational [N/m] and rotational [N m/rad] stiffness
    sums for the critical timestep (PFC manual, "Mechanical timestep determination"); candidate
    pairs that do not touch yet count with their contact stiffness (they may touch before the
    next rebuild).

The law functions run inside the engine's contact loop, which is compiled without numba's
runtime (``_nrt=False``: no reference counting, which would cost an atomic increment and
decrement per array per contact). So a law must not allocate (no ``np.empty``, no lists): it
reads and writes its state row and returns scalars.

The crack log
-------------
``log.ev`` is the tuple ``(step, time_s, x_m, y_m, particle_i, particle_j, mode,
normal_force_n, shear_force_n, moment_nm)`` of event arrays; ``log_break(log, nev, pair, x, y,
mode, normal_force_n, shear_force_n, moment_nm)`` appends one event of the pair at ``(x, y)``
(mode 1 tensile, 2 shear; the forces as the law carries them, normal force tension-positive)
and returns the new count; a law that breaks several times in one step (the flat joint's
elements) threads the count through, starting from ``log.nev``. The buffers hold the plugin's
``max_breaks`` events; an event beyond them is counted, not written.

The plugin's Python-side hooks
------------------------------
``material(params) -> ContactMaterial``; ``validate(material)`` (raise :class:`ParameterError`
naming the field and value); ``install(model, pairs, rng, packing_emod_pa)``: hand a packed
specimen over to the material, bonding the contacts of ``pairs`` ((B, 2), i < j; their rows are
``model.contact_rows(pairs)``) and, with ``packing_emod_pa``, keeping the genesis' locked-in
forces, then ``model.bonds_changed()``; returns the number bonded; ``bond_summary(cf, cs) ->
(state, normal_force_n)`` per row (state 0 none, 1/2 broken in tension/shear, 3 intact;
tension-positive normal force), for frames, figures and counts; ``max_breaks(cf, cs)``: how many
breaks the rows can still log; ``normal_forces(model)``: compression-positive normal force per
live contact; ``strain_energy_j(model)``. ``rocklab.testing.check_contact_model`` checks all of
them, as it does for a third party's plugin.

An unbonded model (grains: no bonds, nothing breaks) subclasses :class:`UnbondedContactModel`,
which gives ``bonded = False`` and the hooks that say so (``install`` without bonds,
``bond_summary``, ``max_breaks``), and binds its two observables, e.g.
``normal_forces = staticmethod(normal_forces)`` (``rocklab.contact.linear``,
``rocklab_hertz.plugin``).
"""
from __future__ import annotations

import importlib

import math
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

#: crack-log modes, as PFC's bond states: broken in tension, broken in shear
BREAK_TENSION = 1
BREAK_SHEAR = 2

EVENT_COLUMNS = ("step", "time_s", "x_m", "y_m", "particle_i", "particle_j", "mode",
                 "normal_force_n", "shear_force_n", "moment_nm")


class ParameterError(ValueError):
    """A non-physical material or engine parameter; the message names the field and value."""


class Pair(NamedTuple):
    """One ball-ball pair's kinematics in one step, as the engine hands it to ``interact``.

    The engine's formulation (:mod:`rocklab.engine.kernel`; PFC manual, contact resolution):
    ``n = (x_j - x_i)/d``, tangent ``t = (-n_y, n_x)``, contact point at the middle of the
    overlap. Built per contact inside the jitted loop; numba keeps its fields in registers, so
    passing it costs nothing (see :mod:`rocklab.engine.kernel_template`).
    """

    i: int
    """first disk (``i < j``)"""
    j: int
    """second disk; the returned force and couple act on it"""
    ri: float
    """radius of ``i`` [m]"""
    rj: float
    """radius of ``j`` [m]"""
    nx: float
    """unit normal from ``i`` to ``j``, x [-]"""
    ny: float
    """unit normal from ``i`` to ``j``, y [-]"""
    overlap: float
    """``ri + rj - d`` [m] (negative: a gap)"""
    li: float
    """lever arm from the centre of ``i`` to the contact point, ``ri - overlap/2`` [m]"""
    lj: float
    """lever arm from the centre of ``j`` to the contact point, ``rj - overlap/2`` [m]"""
    dun: float
    """this step's relative normal displacement increment ``(v_j - v_i).n dt``, opening
    positive [m]"""
    dus: float
    """this step's relative shear displacement increment at the contact point,
    ``[(v_j - v_i).t - (li w_i + lj w_j)] dt`` [m]"""
    dtheta: float
    """this step's relative rotation increment ``(w_j - w_i) dt`` [rad]"""
    px: float
    """contact point, x [m]"""
    py: float
    """contact point, y [m]"""
    thickness_m: float
    """disk thickness ``t`` [m] (2D disks are cylinders of this length)"""


class EventLog(NamedTuple):
    """Where ``interact`` records its breaks (:func:`log_break`)."""

    ev: tuple
    """the event buffers, one array per column of :data:`EVENT_COLUMNS`"""
    nev: int
    """events logged so far (may exceed the buffers' length: those are counted, not written)"""
    step: int
    """the step number, logged with each event"""
    time: float
    """the model time at the start of the step [s]"""


#: a field's unit suffix -> (SI unit, factor to SI): what a plugin's ``material(params)``
#: multiplies by (``emod_gpa * 1e9`` Pa), longest first
SI_FACTORS: tuple[tuple[str, str, float], ...] = (
    ("_gpa", "Pa", 1e9), ("_mpa", "Pa", 1e6), ("_kpa", "Pa", 1e3), ("_kn", "N", 1e3),
    ("_mm", "m", 1e-3), ("_um", "m", 1e-6), ("_deg", "rad", math.pi / 180),
)


def si_problem(name: str, value: Any) -> str | None:
    """Why a parameter named in a unit (``emod_gpa``) is not usable in SI units, or None.

    A number that is finite as given but not once converted (``emod_gpa: 1e300`` is
    ``inf`` Pa) would reach the engine as infinity; the spec refuses it here, naming the field.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    v = float(value)
    if not math.isfinite(v):
        return "must be a finite number"
    for suffix, unit, factor in SI_FACTORS:
        if name.endswith(suffix):
            if not math.isfinite(v * factor):
                return (f"is not a finite number in SI units ({v:g} x {factor:g} {unit} "
                        "overflows); give a physical value")
            return None
    return None


def si_problems(params: Any) -> list[tuple[str, str]]:
    """``(field, problem)`` of every field of a ``Params`` instance :func:`si_problem` refuses
    (for a plugin whose ``Params`` does not derive from :class:`MaterialParams`)."""
    fields = getattr(type(params), "model_fields", {})
    out = []
    for name in fields:
        problem = si_problem(name, getattr(params, name, None))
        if problem:
            out.append((name, problem))
    return out


class MaterialParams(BaseModel):
    """The shared base of contact models' ``Params`` (frozen, ``extra="forbid"``, no inf/NaN).

    Every field named in a unit (``_gpa``, ``_mpa``, ``_kpa``, ``_kn``, ``_mm``, ``_deg``: see
    :data:`SI_FACTORS`) must stay finite when converted to SI units, so ``emod_gpa: 1e300``
    (``inf`` Pa) is a spec error naming the field, not a failed run. A plugin's own
    ``Params`` may derive from it (``plugins/rocklab-hertz`` does); the run spec checks any
    material's fields the same way (:func:`si_problems`).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _finite_in_si(cls, value: Any, info: ValidationInfo) -> Any:
        problem = si_problem(info.field_name or "", value)
        if problem:
            raise ValueError(problem)
        return value


@njit(inline="always", cache=True)
def log_break(log, nev, pair, x, y, mode, normal_force_n, shear_force_n, moment_nm):
    """Append one break of ``pair`` at ``(x, y)`` [m] to the crack log as event ``nev``; returns
    the new event count ``nev + 1`` (an event beyond the buffers is counted, not written)."""
    ev = log.ev
    if nev < len(ev[0]):
        ev[0][nev] = log.step
        ev[1][nev] = log.time
        ev[2][nev] = x
        ev[3][nev] = y
        ev[4][nev] = pair.i
        ev[5][nev] = pair.j
        ev[6][nev] = mode
        ev[7][nev] = normal_force_n
        ev[8][nev] = shear_force_n
        ev[9][nev] = moment_nm
    return nev + 1


@dataclass(frozen=True)
class ContactMaterial:
    """What the engine needs of a contact model: its law, parameters and state layout.

    Built by a plugin's ``material(params)`` from its validated ``Params``; the constructor
    stores only. SI units throughout.

    Attributes
    ----------
    model : str
        The plugin's registry name (recorded in results).
    law_module : str
        Importable module defining ``interact``, ``persistent``, ``release``, ``stiffness``.
    law : NamedTuple
        The law's parameters, floats only (passed to the jitted functions as ``prm``).
    float_fields, state_fields : tuple of str
        Column names of the per-contact float64 and int8 state arrays.
    wall_emod_pa : float
        Modulus of disk-wall contacts, ``k_n,w = 2 t E`` [Pa] (walls are frictionless).
    floor_stiffness_n_m : float
        Stiffness assumed for a particle without any contact, per metre of thickness, for the
        critical timestep [N/m] (the stiffest single contact it could meet).
    bonded : bool
        Whether the model installs bonds at genesis.
    params : pydantic model
        The validated plugin parameters (provenance; genesis reads installation parameters).
    plugin : object
        The plugin object, for the Python-side hooks (``install``, ``intact``, ...).
    """

    model: str
    law_module: str
    law: NamedTuple
    float_fields: tuple[str, ...]
    state_fields: tuple[str, ...]
    wall_emod_pa: float
    floor_stiffness_n_m: float
    bonded: bool
    params: Any
    plugin: Any

    def column(self, name: str) -> int:
        """Index of a float or state column by name (raises KeyError naming the law)."""
        if name in self.float_fields:
            return self.float_fields.index(name)
        if name in self.state_fields:
            return self.state_fields.index(name)
        raise KeyError(f"contact model {self.model!r} has no per-contact field {name!r}")


def compose_material(law_module: str, law: NamedTuple, plugin: Any, wall_emod_pa: float,
                     floor_stiffness_n_m: float, bonded: bool = False,
                     params: Any = None) -> ContactMaterial:
    """The :class:`ContactMaterial` of the law in the module ``law_module`` (its row layout
    from the module's ``FLOAT_FIELDS`` and ``STATE_FIELDS``) with the parameters ``law``, for
    ``plugin`` (whose name the model takes); ``params``: the validated parameters (default
    ``law``). ``wall_emod_pa`` [Pa] and ``floor_stiffness_n_m`` [N/m] as the attributes say."""
    module = importlib.import_module(law_module)
    return ContactMaterial(
        model=plugin.name, law_module=law_module, law=law, float_fields=module.FLOAT_FIELDS,
        state_fields=module.STATE_FIELDS, wall_emod_pa=float(wall_emod_pa),
        floor_stiffness_n_m=floor_stiffness_n_m, bonded=bonded,
        params=law if params is None else params, plugin=plugin)


def contact_radii(model) -> tuple[np.ndarray, np.ndarray]:
    """``(R_i, R_j)`` [m] of each live contact of ``model`` (2D or 3D)."""
    c = model.contacts
    r = model.particles.radius
    return r[c.i[: c.count]], r[c.j[: c.count]]


class ContactArrays(NamedTuple):
    """Live views of a model's per-contact state (what the Python-side hooks receive)."""

    i: np.ndarray
    j: np.ndarray
    cf: np.ndarray
    cs: np.ndarray


Hook = Callable[..., Any]


def model3d_of(plugin):
    """The 3D form of a contact-model plugin: the object its ``model3d`` names
    (``"module:attribute"``, as an entry point does), or None where it has none (a plugin
    without the attribute is 2D only). A spec with 3D specimens runs the 3D form on the same
    parameters (issue 31 item 3)."""
    import importlib

    ref = getattr(plugin, "model3d", None)
    if not ref:
        return None
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


class UnbondedContactModel:
    """The Python-side hooks of a contact model without bonds, as defaults for its plugin.

    A subclass gives ``name``, ``Params``, ``description``, ``material(params)``,
    ``validate(material)`` and the two observables of its law, ``normal_forces(model)`` and
    ``strain_energy_j(model)`` (the only hooks that depend on the law's force); it overrides
    ``install`` only to keep something at installation (the linear law's locked-in forces).
    """

    bonded = False

    def install(self, model, pairs, rng, packing_emod_pa: float | None = None) -> int:
        """Hand a packed specimen over: no bonds, nothing kept. Returns 0 (bonded)."""
        model.prepare()
        return 0

    def bond_summary(self, cf: np.ndarray, cs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """No bonds: state 0 and zero bond force for every row."""
        n = len(cf)
        return np.zeros(n, dtype=np.int8), np.zeros(n)

    def max_breaks(self, cf: np.ndarray, cs: np.ndarray) -> int:
        """Nothing can break."""
        return 0
