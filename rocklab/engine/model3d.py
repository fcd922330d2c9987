"""The 3D engine's Python face: a :class:`Model3D` holds the sphere, wall and contact arrays and
advances them with the loop composed for its 3D law (:mod:`rocklab.engine.kernel3d`).

It is the 2D :class:`rocklab.engine.model.Model` (the chunked ``advance``, array growth, bond
installation, the crack log) with the 3D state: :class:`~rocklab.engine.state3d.Particles3`,
:class:`~rocklab.engine.state3d.Walls3` (planes) and
:class:`~rocklab.engine.state3d.Contacts3`, and a material whose law module declares
``DIMENSION = 3``. The loop is serial (``RunControl.threads`` must be 1).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from rocklab.contact.law import ParameterError
from rocklab.contact.law3d import EVENT_COLUMNS_3D
from rocklab.engine import kernel as K
from rocklab.engine.model import Model
from rocklab.engine.state import KernelBook, RunControl
from rocklab.engine.state3d import Contacts3, CrackLog3, EngineParams3, KernelReference3

__all__ = ["Model3D", "bonded_assembly", "neighbour_pairs", "read_spheres"]


@dataclass
class Model3D(Model):
    """A 3D bonded-particle model: spheres, planar walls, contacts, material and controls.

    Parameters
    ----------
    particles : Particles3
    walls : Walls3
    material : ContactMaterial
        A 3D contact model's engine material (its law module declares ``DIMENSION = 3``).
    control : RunControl
        ``gravity_m_s2`` may give 2 or 3 components; ``threads`` must be 1.
    """

    cracks: CrackLog3 = field(default_factory=CrackLog3)

    _contacts_class = Contacts3
    _contacts_per_particle = 8
    _event_columns = EVENT_COLUMNS_3D

    def __post_init__(self):
        if K.law_dimension(self.material.law_module) != 3:
            raise ParameterError(f"material: {self.material.model!r} is a 2D contact model "
                                 "(its law declares no DIMENSION = 3); Model3D needs a 3D one")
        if self.control.threads != 1:
            raise ParameterError(f"threads: the 3D loop is serial, must be 1 "
                                 f"(got {self.control.threads!r})")
        self._allocate()
        n = len(self.particles)
        nw = len(self.walls)
        self._ref = KernelReference3(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(nw),
                                     np.zeros(nw), np.zeros(nw))
        self.last_wall_history = np.zeros((0, nw, 6))

    # -- parameters ------------------------------------------------------------------------
    def engine_params(self) -> EngineParams3:
        m = self.material
        c = self.control
        skin = c.skin_m if c.skin_m > 0 else 0.2 * float(self.particles.radius.min())
        g = tuple(float(v) for v in c.gravity_m_s2) + (0.0,) * (3 - len(c.gravity_m_s2))
        return EngineParams3(
            wall_emod_pa=float(m.wall_emod_pa), floor_stiffness_n_m2=float(m.floor_stiffness_n_m),
            damping=float(c.damping), gravity_x=g[0], gravity_y=g[1], gravity_z=g[2],
            skin_m=float(skin), timestep_safety=float(c.timestep_safety),
            fixed_timestep_s=float(c.fixed_timestep_s),
            velocity_limit_m_s=float(c.velocity_limit_m_s))

    # -- time stepping ---------------------------------------------------------------------
    def prepare(self) -> None:
        """Build the neighbour lists and estimate the timestep without stepping, growing the
        contact arrays as often as the candidates need (a wide skin lists many)."""
        while self.counters[K.C_NEED_REBUILD]:
            status, _ = self._call(0)
            if status != K.NEED_GROW:
                break
            self._grow()

    def advance(self, nsteps: int, record_walls: bool = False) -> None:
        """Advance ``nsteps`` steps; grows arrays as needed; raises on instability. With
        ``record_walls``, ``last_wall_history`` holds per step and wall the force on it (x, y,
        z) [N] and its point (x, y, z) [m]."""
        nsteps = int(nsteps)
        hist = np.zeros((nsteps if record_walls else 0, len(self.walls), 6))
        self._hist = hist
        try:
            super().advance(nsteps, record_walls=False)
        finally:
            self._hist = None
        self.last_wall_history = hist

    def _call(self, nsteps: int, hist=None):
        ev = self._begin_call()
        full = getattr(self, "_hist", None)
        if full is None or len(full) == 0:
            book_hist = np.zeros((0, len(self.walls), 6))
        else:
            # the steps done so far in this advance() are counted from the end
            book_hist = full[len(full) - nsteps:] if nsteps else full[:0]
        args = (nsteps, self.particles.kernel(), self.walls.kernel(), self.contacts.kernel(),
                self.wall_contacts.kernel(), self._ref,
                tuple(ev[name] for name in EVENT_COLUMNS_3D),
                KernelBook(book_hist, self.counters, self.clock), self.engine_params(),
                self.material.law)
        status, steps = K.loaded(self.material.law_module, "advance", args)(*args)
        self._end_call(ev)
        return int(status), int(steps)

    # -- observables -----------------------------------------------------------------------
    def kinetic_energy_j(self) -> float:
        """``sum m |v|^2 / 2 + I |w|^2 / 2`` [J] (of the half-step velocities the model holds)."""
        p = self.particles
        return float(0.5 * np.sum(p.mass * (p.vx**2 + p.vy**2 + p.vz**2)
                                  + p.inertia * (p.wx**2 + p.wy**2 + p.wz**2)))

    def contact_geometry(self):
        """Per live contact: i, j, unit normal (x, y, z), distance, overlap (arrays)."""
        c = self.contacts
        p = self.particles
        n = c.count
        i, j = c.i[:n], c.j[:n]
        dx = p.x[j] - p.x[i]
        dy = p.y[j] - p.y[i]
        dz = p.z[j] - p.z[i]
        d = np.sqrt(dx * dx + dy * dy + dz * dz)
        return i, j, dx / d, dy / d, dz / d, d, p.radius[i] + p.radius[j] - d

    def _resultant_forces(self, free: np.ndarray) -> np.ndarray:
        """``|F|`` [N] of the spheres where ``free`` is true (a zero where none is: the ratio
        of a specimen held entirely by its boundary is 0)."""
        p = self.particles
        if not free.any():
            return np.zeros(1)
        return np.sqrt(p.fx[free] ** 2 + p.fy[free] ** 2 + p.fz[free] ** 2)


def bonded_assembly(spheres: np.ndarray, bond_pairs: np.ndarray, material, *,
                    density_kg_m3: float, control: RunControl | None = None,
                    rng: np.random.Generator | None = None) -> Model3D:
    """A bonded 3D specimen built from given arrays (no genesis): ``spheres`` (N, 4) rows
    ``x y z r`` [m] (a 4-column packing file's layout), ``bond_pairs`` (B, 2) sphere indices
    (either order) to bond with the 3D ``material``. The bonds are installed stress-free with
    the material's strengths (``rng`` draws them when the material has a distribution). A bonded
    pair must be a neighbour candidate (closer than ``R_i + R_j`` plus the Verlet skin): with the
    automatic skin (``control.skin_m`` 0: ``0.2 R_min``) the skin is widened, on a copy of
    ``control``, to 1.1 times the widest gap among the pairs when that is larger. Returns the
    model, prepared (contacts built, timestep estimated)."""
    from rocklab.engine.state3d import Particles3, Walls3

    sph = np.asarray(spheres, dtype=np.float64)
    if sph.ndim != 2 or sph.shape[1] != 4:
        raise ParameterError(f"spheres: must be an (N, 4) array of x y z r (got shape "
                             f"{sph.shape})")
    if not np.all(np.isfinite(sph)) or np.any(sph[:, 3] <= 0):
        raise ParameterError("spheres: coordinates must be finite and radii > 0")
    pairs = np.sort(np.asarray(bond_pairs, dtype=np.int64).reshape(-1, 2), axis=1)
    if len(pairs) and (pairs.min() < 0 or pairs.max() >= len(sph)
                       or np.any(pairs[:, 0] == pairs[:, 1])):
        raise ParameterError("bond_pairs: indices must name two different spheres of "
                             f"0..{len(sph) - 1}")
    pairs = np.unique(pairs, axis=0)
    control = control or RunControl()
    if len(pairs) and control.skin_m <= 0:
        gap = (np.linalg.norm(sph[pairs[:, 1], :3] - sph[pairs[:, 0], :3], axis=1)
               - sph[pairs[:, 0], 3] - sph[pairs[:, 1], 3])
        if 1.1 * gap.max() > 0.2 * sph[:, 3].min():
            control = dataclasses.replace(control, skin_m=1.1 * float(gap.max()))
    p = Particles3.create(sph[:, 0], sph[:, 1], sph[:, 2], sph[:, 3], density_kg_m3)
    m = Model3D(p, Walls3.empty(), material, control)
    m.prepare()
    if len(pairs):
        m.material.plugin.install(m, pairs, rng or np.random.default_rng(0), None)
    return m


def read_spheres(path) -> np.ndarray:
    """A 3D packing file: one sphere per line, ``x y z r`` [m] (the layout of
    ``pack3d_N10000.txt``; ``#`` starts a comment). Returns the (N, 4) array, checked as
    :func:`bonded_assembly` checks it."""
    sph = np.loadtxt(path, comments="#", ndmin=2)
    if sph.shape[1] != 4:
        raise ParameterError(f"{path}: a 3D packing has 4 columns x y z r (got {sph.shape[1]})")
    if not np.all(np.isfinite(sph)) or np.any(sph[:, 3] <= 0):
        raise ParameterError(f"{path}: coordinates must be finite and radii > 0")
    return sph


def neighbour_pairs(spheres: np.ndarray, factor: float = 1.0) -> np.ndarray:
    """The pairs ``(i, j)``, ``i < j``, sorted, of spheres closer than ``factor (R_i + R_j)``
    (``factor`` 1: touching or overlapping; YADE's ``interactionDetectionFactor`` 1.05 bonds the
    pairs within 5 % of touching, as the 3D speed baseline of issue 31 does)."""
    from scipy.spatial import cKDTree

    sph = np.asarray(spheres, dtype=np.float64)
    if not factor >= 1.0:
        raise ParameterError(f"factor: must be >= 1 (got {factor!r})")
    if len(sph) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    reach = factor * 2.0 * float(sph[:, 3].max())
    pairs = cKDTree(sph[:, :3]).query_pairs(reach, output_type="ndarray").astype(np.int64)
    pairs = np.sort(pairs, axis=1)
    d = np.linalg.norm(sph[pairs[:, 1], :3] - sph[pairs[:, 0], :3], axis=1)
    pairs = pairs[d < factor * (sph[pairs[:, 0], 3] + sph[pairs[:, 1], 3])]
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
