"""Engine state in 3D: structure-of-arrays for spheres, planar walls and contacts.

SI units (m, kg, s, N, Pa). The sign conventions are the 2D engine's
(:mod:`rocklab.engine.state`): the contact normal points from ``i`` to ``j`` (``i < j``), the
linear normal force is compression-positive, the bond normal force tension-positive, a wall's
normal points into the side where the spheres are and the stress it reports is
compression-positive.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rocklab.contact.law3d import EVENT_COLUMNS_3D
from rocklab.engine.state import KERNEL_SERVO_FIELDS, Contacts, EventColumns, _f64, servo_defaults

#: ``Particles3.fixed`` bits: velocity x, y, z and spin x, y, z prescribed
FIX_X, FIX_Y, FIX_Z, FIX_WX, FIX_WY, FIX_WZ = 1, 2, 4, 8, 16, 32
FIX_ALL = 63


class EngineParams3(NamedTuple):
    """Scalar parameters of the 3D loop that belong to the engine, not to a contact law."""

    wall_emod_pa: float
    """modulus of sphere-wall contacts, ``k_n,w = pi R E_w`` [Pa]"""
    floor_stiffness_n_m2: float
    """stiffness of a sphere without contacts per metre of its radius, for the critical
    timestep [N/m per m]"""
    damping: float
    gravity_x: float
    gravity_y: float
    gravity_z: float
    skin_m: float
    timestep_safety: float
    fixed_timestep_s: float
    velocity_limit_m_s: float


#: the sphere arrays as the 3D loop takes them: (name in the loop, attribute of
#: :class:`Particles3`); the loop's names are short where the attribute is a word
KERNEL_PARTICLE3_FIELDS = tuple(
    (name, {"r": "radius", "q": "orientation"}.get(name, name)) for name in (
        "x", "y", "z", "r", "mass", "inertia", "vx", "vy", "vz", "wx", "wy", "wz", "q",
        "fx", "fy", "fz", "mx", "my", "mz", "fixed"))
KernelParticles3 = NamedTuple("KernelParticles3",
                              [(name, np.ndarray) for name, _ in KERNEL_PARTICLE3_FIELDS])
KernelParticles3.__doc__ = "Sphere arrays as the 3D loop takes them (views of :class:`Particles3`)."


#: the wall arrays as the 3D loop takes them: (name in the loop, attribute of :class:`Walls3`)
KERNEL_WALL3_FIELDS = (
    ("px", "px"), ("py", "py"), ("pz", "pz"), ("nx", "nx"), ("ny", "ny"), ("nz", "nz"),
    ("vx", "vx"), ("vy", "vy"), ("vz", "vz"), ("fx", "fx"), ("fy", "fy"), ("fz", "fz"),
    *KERNEL_SERVO_FIELDS,
)
KernelWalls3 = NamedTuple("KernelWalls3", [(name, np.ndarray) for name, _ in KERNEL_WALL3_FIELDS])
KernelWalls3.__doc__ = "Wall arrays as the 3D loop takes them (views of :class:`Walls3`)."


class KernelContacts3(NamedTuple):
    """Ball-ball contacts as the 3D loop takes them: pairs, the law's state rows and the
    engine's own history, each contact's normal at its last computed step (zeros: fresh)."""

    i: np.ndarray
    j: np.ndarray
    cf: np.ndarray
    cs: np.ndarray
    nrm: np.ndarray


class KernelReference3(NamedTuple):
    """Positions at the last neighbour rebuild (the Verlet-skin test)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    wx: np.ndarray
    wy: np.ndarray
    wz: np.ndarray


@dataclass
class Particles3:
    """Sphere arrays, each of shape (N,) (``orientation``: (N, 4) unit quaternions
    ``(q0, q1, q2, q3)``, scalar first, identity at creation)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    wx: np.ndarray
    wy: np.ndarray
    wz: np.ndarray
    orientation: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fz: np.ndarray
    mx: np.ndarray
    my: np.ndarray
    mz: np.ndarray
    fixed: np.ndarray  # uint8 bit mask FIX_* (velocity prescribed)
    pid: np.ndarray

    @classmethod
    def create(cls, x, y, z, radius, density_kg_m3) -> "Particles3":
        """Spheres at rest: ``m = 4/3 pi R^3 rho``, ``I = 2/5 m R^2`` (a solid sphere)."""
        n = len(x)
        radius = np.ascontiguousarray(radius, dtype=np.float64).copy()
        mass = density_kg_m3 * (4.0 / 3.0) * math.pi * radius**3
        q = np.zeros((n, 4))
        q[:, 0] = 1.0
        return cls(
            x=np.array(x, dtype=np.float64), y=np.array(y, dtype=np.float64),
            z=np.array(z, dtype=np.float64), radius=radius, mass=mass,
            inertia=0.4 * mass * radius**2,
            vx=_f64(n), vy=_f64(n), vz=_f64(n), wx=_f64(n), wy=_f64(n), wz=_f64(n),
            orientation=q, fx=_f64(n), fy=_f64(n), fz=_f64(n), mx=_f64(n), my=_f64(n),
            mz=_f64(n), fixed=np.zeros(n, dtype=np.uint8), pid=np.arange(n, dtype=np.int64))

    def __len__(self) -> int:
        return len(self.x)

    def kernel(self) -> KernelParticles3:
        return KernelParticles3(*(getattr(self, attr) for _, attr in KERNEL_PARTICLE3_FIELDS))


@dataclass
class Walls3:
    """Infinite planar walls, arrays of shape (W,): a point ``p`` on the plane and the inward
    unit normal ``n``; a wall acts on the spheres whose centres lie on the side of ``n``. It
    moves at its prescribed velocity or, with ``servo`` set, along its normal to a target
    compressive stress by PFC's servo ``v = G (sigma_target - sigma)``,
    ``G = a A_w / (sum k_n,w dt)`` over its contacts (PFC manual, "servo")."""

    px: np.ndarray
    py: np.ndarray
    pz: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    nz: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    fx: np.ndarray  # force exerted on the wall by the spheres [N]
    fy: np.ndarray
    fz: np.ndarray
    n_contacts: np.ndarray
    servo: np.ndarray
    servo_target_pa: np.ndarray
    servo_area_m2: np.ndarray
    servo_gain: np.ndarray
    servo_vmax_m_s: np.ndarray
    active: np.ndarray

    @classmethod
    def empty(cls) -> "Walls3":
        return cls.create(np.zeros((0, 3)), np.zeros((0, 3)))

    @classmethod
    def create(cls, point, inward_normal) -> "Walls3":
        pt = np.asarray(point, dtype=np.float64).reshape(-1, 3)
        nrm = np.asarray(inward_normal, dtype=np.float64).reshape(-1, 3)
        nrm = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        w = len(pt)
        return cls(
            px=pt[:, 0].copy(), py=pt[:, 1].copy(), pz=pt[:, 2].copy(), nx=nrm[:, 0].copy(),
            ny=nrm[:, 1].copy(), nz=nrm[:, 2].copy(), vx=_f64(w), vy=_f64(w), vz=_f64(w),
            fx=_f64(w), fy=_f64(w), fz=_f64(w), **servo_defaults(w))

    def __len__(self) -> int:
        return len(self.px)

    def kernel(self) -> KernelWalls3:
        return KernelWalls3(*(getattr(self, attr) for _, attr in KERNEL_WALL3_FIELDS))

    def normal_force_n(self, k: int) -> float:
        """Compressive force the spheres exert on wall ``k`` along its normal [N]."""
        return -(self.fx[k] * self.nx[k] + self.fy[k] * self.ny[k] + self.fz[k] * self.nz[k])


class Contacts3(Contacts):
    """Ball-ball contacts of the 3D engine: the 2D engine's :class:`Contacts` (pairs sorted by
    key, the law's state rows, columns readable by name) plus ``nrm`` (capacity, 3), each
    contact's unit normal at its last computed step, the engine's history for the rotation of
    the contact frame (zeros: a fresh contact)."""

    def __init__(self, i, j, cf, cs, float_fields, state_fields, count=0, nrm=None):
        super().__init__(i, j, cf, cs, float_fields, state_fields, count)
        self.nrm = np.zeros((len(i), 3)) if nrm is None else nrm

    @classmethod
    def allocate(cls, capacity: int, float_fields, state_fields) -> "Contacts3":
        c = Contacts.allocate(capacity, float_fields, state_fields)
        return cls(c.i, c.j, c.cf, c.cs, float_fields, state_fields, 0)

    def grown(self, capacity: int) -> "Contacts3":
        """The 2D rows grown, and each contact's last normal with them."""
        new = super().grown(capacity)
        new.nrm[:self.count] = self.nrm[:self.count]
        return new

    def kernel(self) -> KernelContacts3:
        return KernelContacts3(self.i, self.j, self.cf, self.cs, self.nrm)


@dataclass
class CrackLog3(EventColumns):
    """Bond-break events of a 3D run, in the columns of
    :data:`rocklab.contact.law3d.EVENT_COLUMNS_3D`."""

    step: list = field(default_factory=list)
    time_s: list = field(default_factory=list)
    x_m: list = field(default_factory=list)
    y_m: list = field(default_factory=list)
    z_m: list = field(default_factory=list)
    particle_i: list = field(default_factory=list)
    particle_j: list = field(default_factory=list)
    mode: list = field(default_factory=list)  # 1 tensile, 2 shear
    normal_force_n: list = field(default_factory=list)
    shear_force_n: list = field(default_factory=list)
    twist_moment_nm: list = field(default_factory=list)
    bend_moment_nm: list = field(default_factory=list)

    COLUMNS = EVENT_COLUMNS_3D
