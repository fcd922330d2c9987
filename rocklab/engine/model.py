"""The engine's Python face: a :class:`Model` holds the state arrays and advances them.

Lab tests drive walls and read observables through this small API (``advance``, wall and
particle accessors, energy and balance measures); they never call the jitted kernel directly.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rocklab.contact.law import EVENT_COLUMNS, ContactMaterial, ParameterError
from rocklab.engine import kernel as K
from rocklab.engine.state import (
    Contacts,
    CrackLog,
    EngineParams,
    KernelBook,
    KernelParticles,
    KernelReference,
    KernelThreads,
    Particles,
    RunControl,
    WallContacts,
    Walls,
)

__all__ = ["EngineInstability", "Model", "ParameterError", "validate_material"]


class EngineInstability(RuntimeError):
    """The run became numerically unstable (NaN or exploding velocities)."""


def validate_material(mat: ContactMaterial) -> None:
    """Reject non-physical micro-parameters (the plugin's own check; a message names the field
    and value). Spec-loaded materials were validated by the plugin's ``Params`` already; this
    guards materials built in SI units by code."""
    if not isinstance(mat, ContactMaterial):
        raise ParameterError(f"material: must be a rocklab.contact.law.ContactMaterial "
                             f"(got {type(mat).__name__})")
    check = getattr(mat.plugin, "validate", None)
    if check is not None:
        check(mat)


def _event_dtype(name: str) -> type:
    """The dtype of the crack-log column ``name`` (indices int64, the mode int8, else float64)."""
    if name in ("step", "particle_i", "particle_j"):
        return np.int64
    return np.int8 if name == "mode" else np.float64


def _clock(index: int, doc: str) -> property:
    """A read-only property: entry ``index`` of the model's ``clock`` (a float)."""
    return property(lambda self: float(self.clock[index]), doc=doc)


def _counter(index: int, doc: str) -> property:
    """A read-only property: entry ``index`` of the model's ``counters`` (an int)."""
    return property(lambda self: int(self.counters[index]), doc=doc)


@dataclass
class Model:
    """A 2D bonded-particle model: particles, walls, contacts, material and controls.

    Parameters
    ----------
    particles : Particles
    walls : Walls
    material : ContactMaterial
        The contact model's engine material (law, parameters, state layout).
    control : RunControl
    thickness_m : float
        Out-of-plane thickness t of the disks [m] (PFC2D: 1).
    """

    particles: Particles
    walls: Walls
    material: ContactMaterial
    control: RunControl = field(default_factory=RunControl)
    thickness_m: float = 1.0
    contacts: Contacts | None = None
    wall_contacts: WallContacts | None = None
    cracks: CrackLog = field(default_factory=CrackLog)

    #: what a 3D model (:class:`rocklab.engine.model3d.Model3D`) sets otherwise: the contacts'
    #: class, the contact capacity per particle a model starts with, the crack log's columns
    _contacts_class = Contacts
    _contacts_per_particle = 4
    _event_columns = EVENT_COLUMNS

    def __post_init__(self):
        try:
            dim = K.law_dimension(self.material.law_module)
        except Exception:  # noqa: BLE001 - a law that does not import fails where the loop
            dim = 2  # is composed, as before
        if dim != 2:
            raise ParameterError(f"material: {self.material.model!r} is a {dim}D contact model; "
                                 "a 3D model runs in rocklab.engine.model3d.Model3D")
        self._allocate()
        n = len(self.particles)
        self._ref_x = np.zeros(n)
        self._ref_y = np.zeros(n)
        self._ref_wx = np.zeros(len(self.walls))
        self._ref_wy = np.zeros(len(self.walls))
        self.last_wall_history = np.zeros((0, len(self.walls), 4))
        threads = self.control.threads
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ParameterError(f"threads: must be an integer >= 1 (got {threads!r})")

    def _allocate(self) -> None:
        """A new model's contact and wall-contact arrays (unless given), ``_contacts_per_particle``
        contacts per particle to start with, its counters and clock (a rebuild requested) and no
        work buffers yet."""
        n = len(self.particles)
        if self.contacts is None:
            self.contacts = self._contacts_class.allocate(
                self._contacts_per_particle * n + 16, self.material.float_fields,
                self.material.state_fields)
        if self.wall_contacts is None:
            self.wall_contacts = WallContacts.allocate(n // 4 + 64)
        self.counters = np.zeros(K.N_COUNTERS, dtype=np.int64)
        self.counters[K.C_NCONTACTS] = self.contacts.count
        self.counters[K.C_NEED_REBUILD] = 1
        self.clock = np.zeros(K.N_CLOCK, dtype=np.float64)
        self._events = None
        self._threads = None

    # -- parameters ------------------------------------------------------------------------
    def engine_params(self) -> EngineParams:
        m = self.material
        c = self.control
        t = float(self.thickness_m)
        skin = c.skin_m if c.skin_m > 0 else 0.2 * float(self.particles.radius.min())
        return EngineParams(
            thickness_m=t,
            wall_emod_pa=float(m.wall_emod_pa),
            floor_stiffness_n_m=float(m.floor_stiffness_n_m) * t,
            damping=float(c.damping),
            gravity_x=float(c.gravity_m_s2[0]),
            gravity_y=float(c.gravity_m_s2[1]),
            skin_m=float(skin),
            timestep_safety=float(c.timestep_safety),
            fixed_timestep_s=float(c.fixed_timestep_s),
            velocity_limit_m_s=float(c.velocity_limit_m_s),
        )

    # -- time stepping ---------------------------------------------------------------------
    time_s = _clock(K.T_TIME, "Simulated time [s].")
    timestep_s = _clock(K.T_DT, "The timestep [s] (set at every neighbour rebuild).")
    critical_timestep_s = _clock(K.T_DT_CRIT, "The critical timestep of the last rebuild [s].")
    step = _counter(K.C_STEP, "Steps taken [-].")
    n_rebuilds = _counter(K.C_NREBUILDS, "Neighbour rebuilds done [-].")

    def request_rebuild(self) -> None:
        """Force a neighbour rebuild (after moving particles or walls by hand)."""
        self.counters[K.C_NEED_REBUILD] = 1

    def _event_buffers(self):
        c = self.contacts
        cap = int(self.material.plugin.max_breaks(c.cf[: c.count], c.cs[: c.count])) + 1
        if self._events is None or len(self._events["step"]) < cap:
            self._events = {name: np.zeros(cap, dtype=_event_dtype(name))
                            for name in self._event_columns}
        return self._events

    def _thread_buffers(self, ev: dict, blocks: int) -> KernelThreads:
        """The threaded phase's work arrays (:class:`KernelThreads`), for ``blocks`` blocks,
        the current contact capacity and an event capacity of ``ev``'s; reallocated only when
        one of them changes. Size: 36 bytes per contact of capacity and 16 per particle, plus per block 73 bytes
        per event of capacity (at 10^5 bonded disks, about 20 MB + 17 MB per block)."""
        n = len(self.particles)
        cap = self.contacts.capacity
        ecap = len(ev["step"])
        t = self._threads
        if (t is None or len(t.i_start) != n + 1 or len(t.force) != cap
                or t.ev[0].shape != (blocks, ecap)):
            scratch = tuple(np.zeros((blocks, ecap), dtype=_event_dtype(name))
                            for name in EVENT_COLUMNS)
            t = KernelThreads(np.zeros(n + 1, dtype=np.int64), np.zeros(n + 1, dtype=np.int64),
                              np.zeros(cap, dtype=np.int32), np.zeros((cap, 4)), scratch,
                              np.zeros(blocks, dtype=np.int64))
            self._threads = t
        return t

    def check_timestep(self) -> None:
        """Reject a fixed timestep above the stable one (after a rebuild estimated it)."""
        fixed = self.control.fixed_timestep_s
        if fixed > 0:
            self.prepare()
            crit = self.critical_timestep_s
            if fixed > crit:
                raise ParameterError(
                    f"fixed_timestep_s: {fixed:.3e} s exceeds the stable timestep "
                    f"{crit:.3e} s (sqrt(m/k) over the current contacts)")

    def prepare(self) -> None:
        """Build the neighbour lists and estimate the timestep without stepping."""
        if self.counters[K.C_NEED_REBUILD]:
            self._call(0)

    def advance(self, nsteps: int, record_walls: bool = False) -> None:
        """Advance ``nsteps`` steps; grows arrays as needed; raises on instability."""
        nsteps = int(nsteps)
        if record_walls:
            hist = np.zeros((nsteps, len(self.walls), 4))
        else:
            hist = np.zeros((0, len(self.walls), 4))
        done = 0
        while True:
            status, steps = self._call(nsteps - done, hist[done:] if record_walls else hist)
            done += steps
            if status == K.OK and done >= nsteps:
                break
            if status == K.NEED_GROW:
                self._grow()
                continue
            if status in (K.BLOWUP_NAN, K.BLOWUP_VELOCITY):
                p = int(self.counters[K.C_BAD_PARTICLE])
                what = "NaN velocity" if status == K.BLOWUP_NAN else (
                    f"velocity above {self.control.velocity_limit_m_s} m/s")
                raise EngineInstability(
                    f"numerical instability at step {self.step}: particle {p} has {what}; "
                    f"likely cause: timestep {self.timestep_s:.3e} s too large for the contact "
                    f"stiffness (critical {self.critical_timestep_s:.3e} s), a wall moving too "
                    f"fast, or non-physical micro-parameters")
            if status == K.OK and steps == 0 and nsteps - done > 0:
                continue
        self.last_wall_history = hist

    def _call(self, nsteps: int, hist=None):
        p = self.particles
        c = self.contacts
        w = self.walls
        wc = self.wall_contacts
        ev = self._begin_call()
        if hist is None:
            hist = np.zeros((0, len(w), 4))
        threads = int(self.control.threads)
        if threads > 1:
            import numba

            # as many numba threads as asked and launched (NUMBA_NUM_THREADS caps the pool),
            # for this call only (the count is the calling thread's); one contact block each
            previous = numba.get_num_threads()
            numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
            try:
                th = self._thread_buffers(ev, numba.get_num_threads())
                status, steps = self._advance_kernel(nsteps, p, w, c, wc, ev, hist, th)
            finally:
                numba.set_num_threads(previous)
        else:
            # the serial contact loop
            status, steps = self._advance_kernel(nsteps, p, w, c, wc, ev, hist, None)
        self._end_call(ev)
        return int(status), int(steps)

    def _begin_call(self) -> dict:
        """Before a call of the loop: the live contact count handed over, the event count
        zeroed; returns the crack-log buffers (:meth:`_event_buffers`)."""
        ev = self._event_buffers()
        self.counters[K.C_NCONTACTS] = self.contacts.count
        self.counters[K.C_NEVENTS] = 0
        return ev

    def _end_call(self, ev: dict) -> None:
        """After a call of the loop: the live contact and wall-contact counts taken back, the
        events it logged in ``ev`` appended to the crack log."""
        self.contacts.count = int(self.counters[K.C_NCONTACTS])
        self.wall_contacts.count = int(self.counters[K.C_NWALLCONTACTS])
        nev = int(self.counters[K.C_NEVENTS])
        if nev:
            self.cracks.extend(ev, nev)

    def _advance_kernel(self, nsteps, p, w, c, wc, ev, hist, th):
        """One call of the jitted loop (``kernel_template.advance``) on this model's arrays."""
        args = (nsteps, *self._kernel_args(p, w, c, wc, ev, hist), th)
        return K.loaded(self.material.law_module, "advance", args, th is None)(*args)

    def _kernel_args(self, p, w, c, wc, ev, hist) -> tuple:
        """The kernel's arguments between ``nsteps`` and ``th`` (arrays, parameters): the
        particles, walls, contacts, wall contacts, reference positions, crack-log buffers, the
        :class:`KernelBook` (wall history ``hist``, counters, clock) and the engine's and the
        law's parameters."""
        return (
            KernelParticles(p.x, p.y, p.radius, p.mass, p.inertia, p.vx, p.vy, p.omega,
                            p.rotation, p.fx, p.fy, p.moment, p.fixed),
            w.kernel(),
            c.kernel(), wc.kernel(),
            KernelReference(self._ref_x, self._ref_y, self._ref_wx, self._ref_wy),
            tuple(ev[name] for name in EVENT_COLUMNS),
            KernelBook(hist, self.counters, self.clock), self.engine_params(), self.material.law,
        )

    def _grow(self) -> None:
        need = int(self.counters[K.C_REQUIRED_CAPACITY])
        if need > self.contacts.capacity:
            self.contacts = self.contacts.grown(int(need * 1.5) + 16)
        needw = int(self.counters[K.C_REQUIRED_WALL_CAPACITY])
        if needw > len(self.wall_contacts.particle):
            self.wall_contacts = WallContacts.allocate(int(needw * 1.5) + 16)
        self.counters[K.C_NEED_REBUILD] = 1

    # -- bonds -----------------------------------------------------------------------------
    def contact_rows(self, pairs: np.ndarray) -> np.ndarray:
        """Rows of the live contacts of ``pairs`` ((B, 2), i < j); raises if one is missing."""
        c = self.contacts
        n = len(self.particles)
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        keys = c.i[: c.count] * n + c.j[: c.count]
        want = pairs[:, 0] * n + pairs[:, 1]
        idx = np.searchsorted(keys, want)
        found = (idx < c.count) & (keys[np.minimum(idx, max(c.count - 1, 0))] == want) \
            if c.count else np.zeros(len(want), dtype=bool)
        missing = int(np.count_nonzero(~found))
        if missing:
            raise ValueError(f"{missing} requested bond pairs are not neighbours")
        return idx

    def bonds_changed(self) -> None:
        """Bonds were installed: event buffers resized, timestep re-estimated with them."""
        self._events = None
        self.request_rebuild()
        self.prepare()

    def install_bonds(self, installation_gap_m: float, rng: np.random.Generator,
                      pairs: np.ndarray | None = None) -> int:
        """Install the material's bonds at ``pairs``, or at every pair with gap <=
        ``installation_gap_m`` (the plugin's ``install``, without locked-in forces). Returns
        the number of bonds installed."""
        if not self.material.bonded:
            return 0
        self.prepare()
        if pairs is None:
            i, j, *_, overlap = self.contact_geometry()
            sel = -overlap <= installation_gap_m
            pairs = np.stack([i[sel], j[sel]], axis=1)
        return int(self.material.plugin.install(self, pairs, rng, None))

    # -- observables -----------------------------------------------------------------------
    def bond_summary(self) -> tuple[np.ndarray, np.ndarray]:
        """Per live contact: bond state (0 none, 1/2 broken in tension/shear, 3 intact) and the
        bond's tension-positive normal force [N], as the contact model defines them."""
        c = self.contacts
        return self.material.plugin.bond_summary(c.cf[: c.count], c.cs[: c.count])

    def intact_bonds(self) -> np.ndarray:
        """Boolean mask of the live contacts that are bonded."""
        return self.bond_summary()[0] == BOND_INTACT

    def n_bonds_intact(self) -> int:
        return int(np.count_nonzero(self.intact_bonds()))

    def kinetic_energy_j(self) -> float:
        p = self.particles
        return float(0.5 * np.sum(p.mass * (p.vx**2 + p.vy**2) + p.inertia * p.omega**2))

    def contact_geometry(self):
        """Per live contact: i, j, unit normal, distance, overlap (arrays)."""
        c = self.contacts
        p = self.particles
        n = c.count
        i, j = c.i[:n], c.j[:n]
        dx = p.x[j] - p.x[i]
        dy = p.y[j] - p.y[i]
        d = np.hypot(dx, dy)
        return i, j, dx / d, dy / d, d, p.radius[i] + p.radius[j] - d

    def strain_energy_j(self) -> float:
        """Elastic energy stored in the contacts (as the contact model defines it) [J]."""
        return float(self.material.plugin.strain_energy_j(self))

    def unbalanced_force_ratio(self) -> float:
        """Mean |resultant force| per free particle / mean contact force (YADE's measure)."""
        p = self.particles
        if self.contacts.count == 0:
            return 0.0
        fn = np.abs(self.material.plugin.normal_forces(self))
        mean_contact = float(np.mean(fn[fn > 0])) if np.any(fn > 0) else 0.0
        if mean_contact == 0.0:
            return 0.0
        return float(np.mean(self._resultant_forces(p.fixed == 0)) / mean_contact)

    def _resultant_forces(self, free: np.ndarray) -> np.ndarray:
        """``|F|`` [N] of the particles where ``free`` is true."""
        p = self.particles
        return np.hypot(p.fx[free], p.fy[free])

    def coordination(self, gap_m: float = 0.0) -> np.ndarray:
        """Number of neighbours within ``gap_m`` (or bonded) per particle."""
        i, j, *_, overlap = self.contact_geometry()
        touching = (-overlap <= gap_m) | self.intact_bonds()
        cnt = np.zeros(len(self.particles), dtype=np.int64)
        np.add.at(cnt, i[touching], 1)
        np.add.at(cnt, j[touching], 1)
        return cnt


#: the bond state every contact model reports for a bonded contact (PFC's pb_state 3)
BOND_INTACT = 3
