"""Engine state: structure-of-arrays for particles, walls and contacts.

All quantities are SI (m, kg, s, N, Pa). Disks are 2D with out-of-plane thickness
``thickness_m`` (1 m, PFC2D's convention), so forces are per that thickness.

Sign conventions (used by every law and observable):

* contact normal ``n`` points from particle ``i`` to particle ``j`` (``i < j``);
  tangent ``t = (-n_y, n_x)``;
* the linear normal force is compression-positive; the bond normal force is tension-positive;
* a wall has an inward unit normal pointing to the side where particles are; the stress a wall
  reports is compression-positive.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

#: engine status codes returned by the jitted loop
STATUS_OK = 0
STATUS_NEED_GROW = 1
STATUS_EVENTS_FULL = 2
STATUS_BLOWUP_NAN = 3
STATUS_BLOWUP_VELOCITY = 4
STATUS_STOPPED = 5


class EngineParams(NamedTuple):
    """Scalar parameters of the jitted loop that belong to the engine, not to a contact law
    (floats, so numba caches one signature); the law's own come as its NamedTuple."""

    thickness_m: float
    wall_emod_pa: float
    floor_stiffness_n_m: float
    damping: float
    gravity_x: float
    gravity_y: float
    skin_m: float
    timestep_safety: float
    fixed_timestep_s: float
    velocity_limit_m_s: float


class KernelParticles(NamedTuple):
    """Particle arrays as the jitted loop takes them (views of :class:`Particles`)."""

    x: np.ndarray
    y: np.ndarray
    r: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    w: np.ndarray
    rot: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    fixed: np.ndarray


#: the arrays every wall has after its geometry, velocity and force, 2D and 3D alike (its
#: contact count, servo and whether it is active), as the loops take them
KERNEL_SERVO_FIELDS = (
    ("nc", "n_contacts"), ("servo", "servo"), ("target", "servo_target_pa"),
    ("area", "servo_area_m2"), ("gain", "servo_gain"), ("vmax", "servo_vmax_m_s"),
    ("active", "active"),
)
#: the wall arrays as the jitted loop takes them, in its order: (name in the loop, attribute of
#: :class:`Walls`); the loop's names are short where the attribute says its unit
KERNEL_WALL_FIELDS = (
    ("x0", "x0"), ("y0", "y0"), ("x1", "x1"), ("y1", "y1"), ("nx", "nx"), ("ny", "ny"),
    ("vx", "vx"), ("vy", "vy"), ("fx", "fx"), ("fy", "fy"), *KERNEL_SERVO_FIELDS,
)
KernelWalls = NamedTuple("KernelWalls", [(name, np.ndarray) for name, _ in KERNEL_WALL_FIELDS])
KernelWalls.__doc__ = """Wall arrays as the jitted loop takes them (views of :class:`Walls`, named
by :data:`KERNEL_WALL_FIELDS`; :meth:`Walls.kernel`)."""


class KernelContacts(NamedTuple):
    """Ball-ball contacts as the jitted loop takes them: pair indices and the law's state rows."""

    i: np.ndarray
    j: np.ndarray
    cf: np.ndarray
    cs: np.ndarray


class KernelWallContacts(NamedTuple):
    p: np.ndarray
    w: np.ndarray


class KernelReference(NamedTuple):
    """Positions at the last neighbour rebuild (the Verlet-skin test)."""

    x: np.ndarray
    y: np.ndarray
    wx: np.ndarray
    wy: np.ndarray


class KernelBook(NamedTuple):
    """What the jitted loop keeps count of between and within its calls.

    Attributes
    ----------
    wall_hist : float64 (steps, W, 4)
        Per step and wall: the force on it, ``x`` and ``y`` [N], and its first end point
        ``x0, y0`` [m]; as many rows as steps recorded (none: not recorded).
    counters : int64 (N_COUNTERS,)
        The shared counters, at the indices ``C_*`` of :mod:`rocklab.engine.kernel` (step,
        contacts, events, rebuild requests...).
    clock : float64 (N_CLOCK,)
        Time, timestep and critical timestep [s], at the indices ``T_*``.
    """

    wall_hist: np.ndarray
    counters: np.ndarray
    clock: np.ndarray


class KernelThreads(NamedTuple):
    """Work arrays of the threaded force phase (``RunControl.threads > 1``; the kernel gets
    ``None`` instead for the serial contact loop).

    The threaded phase computes each contact's force into per-contact arrays (one ``prange``
    loop over blocks of contiguous contacts), then sums them per particle through per-particle
    contact lists (a second ``prange`` loop over particles): no two threads write the same
    element, so no atomics are needed, and every particle adds its contributions in ascending contact
    order, whatever the thread count, so the result is bit-identical for any count.

    Attributes
    ----------
    i_start : int64 (N + 1,)
        Particle ``p``'s contacts as ``i`` are the rows ``i_start[p]:i_start[p + 1]``: the
        contact list is sorted by ``i N + j`` with ``i < j``, so they are contiguous, and they
        come after all of ``p``'s contacts as ``j`` (keys ``i' N + p`` with ``i' < p``).
    j_start, j_contacts : int64 (N + 1,), int32 (capacity,)
        CSR of each particle's contacts as ``j``, in ascending contact order: particle ``p``'s
        are ``j_contacts[j_start[p]:j_start[p + 1]]``. With ``i_start`` this is every
        particle's contacts in ascending contact order, the order in which the serial loop adds
        their forces. Rebuilt by the kernel at every neighbour rebuild and at the start of
        every call.
    force : float64 (capacity, 4)
        Row ``c``: the force of contact ``c`` on its ``j`` particle this step, ``x`` and ``y``
        [N] (``i`` gets the opposite), then its moments on ``i`` and on ``j``, lever arms
        included [N m]; zeros for a contact whose disks were apart (released). One row per
        contact, not one array per component, because the per-particle sum reads the rows in
        the order of each particle's ``j`` list, that is scattered: one cache line per contact
        instead of four. Adding
        the zeros of a released contact leaves a sum bit for bit as skipping it would (a sum
        of finite values starting from +0.0 or a non-zero value is never -0.0).
    ev : tuple of 10 arrays (blocks, event capacity)
        Per-block crack-log scratch in the columns of :data:`rocklab.contact.law.EVENT_COLUMNS`:
        a block logs its contacts' breaks in contact order, and a serial pass appends the
        blocks in block order, so the log is in ascending contact order, as the serial loop
        writes it. Each block holds the whole call's capacity, since one block may log every
        break of the call.
    block_nev : int64 (blocks,)
        Events each block logged this step.
    """

    i_start: np.ndarray
    j_start: np.ndarray
    j_contacts: np.ndarray
    force: np.ndarray
    ev: tuple
    block_nev: np.ndarray


@dataclass
class RunControl:
    """Numerical controls of a run.

    Attributes
    ----------
    damping : float
        Cundall local non-viscous damping coefficient alpha (PFC default 0.7).
    timestep_safety : float
        Fraction of the critical timestep used (PFC default 0.8).
    fixed_timestep_s : float
        If > 0, use this timestep instead of the automatic one (must be stable).
    skin_m : float
        Verlet skin of the neighbour list [m]; 0 means 0.2 * R_min.
    gravity_m_s2 : tuple
        Body acceleration (gx, gy) [m/s^2].
    velocity_limit_m_s : float
        A particle faster than this is treated as a numerical blow-up [m/s].
    threads : int
        1 (default): the serial contact loop. ``n > 1``: the threaded force phase
        (:class:`KernelThreads`) on ``n`` numba threads (at most ``NUMBA_NUM_THREADS``), for one
        large run; its numbers are the same for any thread count, bit for bit, and may differ
        from the serial loop's in the last bits (the summation is the same, the compiled
        expressions are not; see ``tests/engine/test_threads.py``).
    """

    damping: float = 0.7
    timestep_safety: float = 0.8
    fixed_timestep_s: float = 0.0
    skin_m: float = 0.0
    gravity_m_s2: tuple[float, float] = (0.0, 0.0)
    velocity_limit_m_s: float = 200.0
    threads: int = 1


def _f64(n):
    return np.zeros(n, dtype=np.float64)


def servo_defaults(w: int) -> dict[str, np.ndarray]:
    """The :data:`KERNEL_SERVO_FIELDS` arrays of ``w`` new walls, by attribute: no contacts,
    no servo (target 0 Pa, area 1 m^2, gain 0.5, at most 1 m/s), active."""
    return dict(n_contacts=np.zeros(w, dtype=np.int64), servo=np.zeros(w, dtype=np.uint8),
                servo_target_pa=_f64(w), servo_area_m2=np.ones(w), servo_gain=np.full(w, 0.5),
                servo_vmax_m_s=np.full(w, 1.0), active=np.ones(w, dtype=np.uint8))


@dataclass
class Particles:
    """Disk arrays, each of shape (N,)."""

    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    rotation: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    moment: np.ndarray
    fixed: np.ndarray  # uint8 bit mask: 1 x, 2 y, 4 rotation (velocity prescribed)
    pid: np.ndarray  # persistent id

    @classmethod
    def create(cls, x, y, radius, density_kg_m3, thickness_m=1.0) -> "Particles":
        n = len(x)
        radius = np.ascontiguousarray(radius, dtype=np.float64)
        mass = density_kg_m3 * math.pi * radius**2 * thickness_m
        return cls(
            x=np.ascontiguousarray(x, dtype=np.float64).copy(),
            y=np.ascontiguousarray(y, dtype=np.float64).copy(),
            radius=radius.copy(),
            mass=mass,
            inertia=0.5 * mass * radius**2,
            vx=_f64(n), vy=_f64(n), omega=_f64(n), rotation=_f64(n),
            fx=_f64(n), fy=_f64(n), moment=_f64(n),
            fixed=np.zeros(n, dtype=np.uint8),
            pid=np.arange(n, dtype=np.int64),
        )

    def __len__(self) -> int:
        return len(self.x)


@dataclass
class Walls:
    """Straight one-sided wall segments, arrays of shape (W,).

    A wall acts on particles whose centre projects inside the segment and lies on the side of its
    inward normal. A wall either moves at its prescribed velocity or, with ``servo`` set, is
    driven along its normal to a target compressive stress by PFC's servo
    ``v = G (sigma_target - sigma)``, ``G = a A_w / (k_n N_c dt)`` (PFC manual, "servo").
    """

    x0: np.ndarray
    y0: np.ndarray
    x1: np.ndarray
    y1: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    fx: np.ndarray  # force exerted on the wall by the particles [N]
    fy: np.ndarray
    n_contacts: np.ndarray  # int64
    servo: np.ndarray  # uint8
    servo_target_pa: np.ndarray
    servo_area_m2: np.ndarray
    servo_gain: np.ndarray  # the factor a in (0, 1)
    servo_vmax_m_s: np.ndarray
    active: np.ndarray  # uint8

    @classmethod
    def empty(cls) -> "Walls":
        return cls.create(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)))

    @classmethod
    def create(cls, p0, p1, inward_normal) -> "Walls":
        p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
        p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
        nrm = np.asarray(inward_normal, dtype=np.float64).reshape(-1, 2)
        nrm = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        w = len(p0)
        return cls(
            x0=p0[:, 0].copy(), y0=p0[:, 1].copy(), x1=p1[:, 0].copy(), y1=p1[:, 1].copy(),
            nx=nrm[:, 0].copy(), ny=nrm[:, 1].copy(), vx=_f64(w), vy=_f64(w), fx=_f64(w), fy=_f64(w),
            **servo_defaults(w),
        )

    def __len__(self) -> int:
        return len(self.x0)

    def kernel(self) -> KernelWalls:
        """The arrays as the jitted loop takes them (views, not copies)."""
        return KernelWalls(*(getattr(self, attr) for _, attr in KERNEL_WALL_FIELDS))

    def normal_force_n(self, k: int) -> float:
        """Compressive force the particles exert on wall ``k`` along its normal [N]."""
        return -(self.fx[k] * self.nx[k] + self.fy[k] * self.ny[k])


class Contacts:
    """Ball-ball candidate pairs (capacity-allocated), sorted by key ``i*N + j``, with one state
    row per contact in the layout of the contact law (:mod:`rocklab.contact.law`).

    Attributes
    ----------
    i, j : int64 arrays
        The pair (``i < j``).
    cf : float64 array (capacity, len(float_fields))
        The law's per-contact floats (forces, history, per-bond strengths...).
    cs : int8 array (capacity, len(state_fields))
        The law's per-contact states (bond states...).
    count : int
        Number of live entries.

    A column is also readable by its name, ``contacts.bond_state`` (a strided view of all
    ``capacity`` rows), for the laws' Python-side hooks and tests.
    """

    def __init__(self, i, j, cf, cs, float_fields, state_fields, count=0):
        self.i = i
        self.j = j
        self.cf = cf
        self.cs = cs
        self.float_fields = tuple(float_fields)
        self.state_fields = tuple(state_fields)
        self.count = count

    @classmethod
    def allocate(cls, capacity: int, float_fields, state_fields) -> "Contacts":
        capacity = max(int(capacity), 16)
        return cls(np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64),
                   np.zeros((capacity, len(float_fields))),
                   np.zeros((capacity, len(state_fields)), dtype=np.int8),
                   float_fields, state_fields, 0)

    def __getattr__(self, name: str) -> np.ndarray:
        # only reached for names that are not attributes: the law's column names
        fields = self.__dict__.get("float_fields", ())
        if name in fields:
            return self.cf[:, fields.index(name)]
        states = self.__dict__.get("state_fields", ())
        if name in states:
            return self.cs[:, states.index(name)]
        raise AttributeError(f"contacts have no field {name!r} (the law's fields: "
                             f"{', '.join(fields + states)})")

    @property
    def capacity(self) -> int:
        return len(self.i)

    def grown(self, capacity: int) -> "Contacts":
        new = type(self).allocate(capacity, self.float_fields, self.state_fields)
        n = self.count
        new.i[:n] = self.i[:n]
        new.j[:n] = self.j[:n]
        new.cf[:n] = self.cf[:n]
        new.cs[:n] = self.cs[:n]
        new.count = n
        return new

    def live(self, name: str) -> np.ndarray:
        return getattr(self, name)[: self.count]

    def kernel(self) -> "KernelContacts":
        return KernelContacts(self.i, self.j, self.cf, self.cs)


@dataclass
class WallContacts:
    """Particle–wall candidate pairs (capacity-allocated)."""

    particle: np.ndarray
    wall: np.ndarray
    count: int = 0

    @classmethod
    def allocate(cls, capacity: int) -> "WallContacts":
        capacity = max(int(capacity), 16)
        return cls(np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64), 0)

    def kernel(self) -> KernelWallContacts:
        """The arrays as the jitted loops take them (views, not copies)."""
        return KernelWallContacts(self.particle, self.wall)


class EventColumns:
    """What a crack log does with its columns (lists named by its ``COLUMNS``), 2D and 3D."""

    COLUMNS: tuple[str, ...] = ()

    def extend(self, buffers: dict, n: int) -> None:
        """Append the first ``n`` events of the loop's buffers (arrays by column name)."""
        for name in self.COLUMNS:
            getattr(self, name).extend(buffers[name][:n].tolist())

    def __len__(self) -> int:
        return len(self.step)

    def as_arrays(self) -> dict[str, np.ndarray]:
        dtypes = {"step": np.int64, "particle_i": np.int64, "particle_j": np.int64, "mode": np.int8}
        return {c: np.asarray(getattr(self, c), dtype=dtypes.get(c, np.float64)) for c in self.COLUMNS}

    def count_by_mode(self) -> dict[str, int]:
        modes = np.asarray(self.mode, dtype=np.int64)
        return {"tensile": int((modes == 1).sum()), "shear": int((modes == 2).sum())}


@dataclass
class CrackLog(EventColumns):
    """Bond-break events (the crack log), appended as the run goes."""

    step: list = field(default_factory=list)
    time_s: list = field(default_factory=list)
    x_m: list = field(default_factory=list)
    y_m: list = field(default_factory=list)
    particle_i: list = field(default_factory=list)
    particle_j: list = field(default_factory=list)
    mode: list = field(default_factory=list)  # 1 tensile, 2 shear
    normal_force_n: list = field(default_factory=list)
    shear_force_n: list = field(default_factory=list)
    moment_nm: list = field(default_factory=list)

    COLUMNS = ("step", "time_s", "x_m", "y_m", "particle_i", "particle_j", "mode",
               "normal_force_n", "shear_force_n", "moment_nm")
