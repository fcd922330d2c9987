"""The engine's Python face: a :class:`Model` holds the state arrays and advances them.

Lab tests drive walls and read observables through this small API (``advance``, wall and
particle accessors, energy and balance measures); they never call the jitted kernel directly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rocklab.contact.parallel_bond import BOND_INTACT
from rocklab.engine import kernel as K
from rocklab.engine.state import (
    Contacts,
    CrackLog,
    KernelParams,
    MaterialParams,
    Particles,
    RunControl,
    WallContacts,
    Walls,
)


class EngineInstability(RuntimeError):
    """The run became numerically unstable (NaN or exploding velocities)."""


class ParameterError(ValueError):
    """A non-physical engine parameter; the message names the field and value."""


def _check_positive(name: str, value: float) -> None:
    if not (value > 0) or not math.isfinite(value):
        raise ParameterError(f"{name}: must be > 0 (got {value!r})")


def validate_material(mat: MaterialParams) -> None:
    """Reject non-physical micro-parameters with a message naming the field and value."""
    _check_positive("emod_pa", mat.emod_pa)
    _check_positive("kratio", mat.kratio)
    if mat.friction < 0:
        raise ParameterError(f"friction: must be >= 0 (got {mat.friction!r})")
    if mat.bonded:
        _check_positive("pb_kratio", mat.pb_kratio)
        _check_positive("pb_tensile_pa", mat.pb_tensile_pa)
        _check_positive("pb_cohesion_pa", mat.pb_cohesion_pa)
        _check_positive("pb_radius_multiplier (lambda)", mat.pb_radius_multiplier)
        if not 0 <= mat.pb_friction_angle_deg < 90:
            raise ParameterError(
                f"pb_friction_angle_deg: must be in [0, 90) (got {mat.pb_friction_angle_deg!r})")
    elif mat.pb_emod_pa < 0:
        raise ParameterError(f"pb_emod_pa: must be >= 0 (got {mat.pb_emod_pa!r})")


@dataclass
class Model:
    """A 2D bonded-particle model: particles, walls, contacts, material and controls.

    Parameters
    ----------
    particles : Particles
    walls : Walls
    material : MaterialParams
    control : RunControl
    thickness_m : float
        Out-of-plane thickness t of the disks [m] (PFC2D: 1).
    """

    particles: Particles
    walls: Walls
    material: MaterialParams
    control: RunControl = field(default_factory=RunControl)
    thickness_m: float = 1.0
    contacts: Contacts | None = None
    wall_contacts: WallContacts | None = None
    cracks: CrackLog = field(default_factory=CrackLog)

    def __post_init__(self):
        n = len(self.particles)
        if self.contacts is None:
            self.contacts = Contacts.allocate(4 * n + 16)
        if self.wall_contacts is None:
            self.wall_contacts = WallContacts.allocate(n // 4 + 64)
        self.counters = np.zeros(K.N_COUNTERS, dtype=np.int64)
        self.counters[K.C_NCONTACTS] = self.contacts.count
        self.counters[K.C_NEED_REBUILD] = 1
        self.clock = np.zeros(K.N_CLOCK, dtype=np.float64)
        self._ref_x = np.zeros(n)
        self._ref_y = np.zeros(n)
        self._ref_wx = np.zeros(len(self.walls))
        self._ref_wy = np.zeros(len(self.walls))
        self._events = None
        self.last_wall_history = np.zeros((0, len(self.walls), 4))

    # -- parameters ------------------------------------------------------------------------
    def kernel_params(self) -> KernelParams:
        m = self.material
        c = self.control
        skin = c.skin_m if c.skin_m > 0 else 0.2 * float(self.particles.radius.min())
        return KernelParams(
            emod_pa=float(m.emod_pa),
            inv_kratio=1.0 / float(m.kratio),
            friction=float(m.friction),
            pb_emod_pa=float(m.pb_emod_pa),
            pb_inv_kratio=1.0 / float(m.pb_kratio),
            pb_tan_friction=math.tan(math.radians(m.pb_friction_angle_deg)),
            pb_moment_factor=float(m.pb_moment_factor),
            thickness_m=float(self.thickness_m),
            wall_emod_pa=float(m.emod_pa),
            damping=float(c.damping),
            gravity_x=float(c.gravity_m_s2[0]),
            gravity_y=float(c.gravity_m_s2[1]),
            skin_m=float(skin),
            timestep_safety=float(c.timestep_safety),
            fixed_timestep_s=float(c.fixed_timestep_s),
            velocity_limit_m_s=float(c.velocity_limit_m_s),
            rolling_friction=float(m.rolling_friction),
        )

    # -- time stepping ---------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return float(self.clock[K.T_TIME])

    @property
    def timestep_s(self) -> float:
        return float(self.clock[K.T_DT])

    @property
    def critical_timestep_s(self) -> float:
        return float(self.clock[K.T_DT_CRIT])

    @property
    def step(self) -> int:
        return int(self.counters[K.C_STEP])

    @property
    def n_rebuilds(self) -> int:
        return int(self.counters[K.C_NREBUILDS])

    def request_rebuild(self) -> None:
        """Force a neighbour rebuild (after moving particles or walls by hand)."""
        self.counters[K.C_NEED_REBUILD] = 1

    def _event_buffers(self):
        cap = int(np.count_nonzero(self.contacts.live("bond_state") == BOND_INTACT)) + 1
        if self._events is None or len(self._events["step"]) < cap:
            self._events = {
                "step": np.zeros(cap, dtype=np.int64), "time_s": np.zeros(cap),
                "x_m": np.zeros(cap), "y_m": np.zeros(cap),
                "particle_i": np.zeros(cap, dtype=np.int64),
                "particle_j": np.zeros(cap, dtype=np.int64),
                "mode": np.zeros(cap, dtype=np.int8), "normal_force_n": np.zeros(cap),
                "shear_force_n": np.zeros(cap), "moment_nm": np.zeros(cap),
            }
        return self._events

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
        ev = self._event_buffers()
        self.counters[K.C_NCONTACTS] = c.count
        self.counters[K.C_NEVENTS] = 0
        if hist is None:
            hist = np.zeros((0, len(w), 4))
        status, steps = K.advance(
            nsteps, p.x, p.y, p.radius, p.mass, p.inertia, p.vx, p.vy, p.omega, p.rotation,
            p.fx, p.fy, p.moment, p.fixed,
            c.i, c.j, c.shear_force, c.bond_state, c.bond_normal_force, c.bond_shear_force,
            c.bond_moment, c.bond_tensile_pa, c.bond_cohesion_pa, c.bond_radius_m,
            c.reference_gap_m, c.rolling_moment,
            w.x0, w.y0, w.x1, w.y1, w.nx, w.ny, w.vx, w.vy, w.fx, w.fy, w.n_contacts,
            w.servo, w.servo_target_pa, w.servo_area_m2, w.servo_gain, w.servo_vmax_m_s, w.active,
            wc.particle, wc.wall, self._ref_x, self._ref_y, self._ref_wx, self._ref_wy,
            ev["step"], ev["time_s"], ev["x_m"], ev["y_m"], ev["particle_i"], ev["particle_j"],
            ev["mode"], ev["normal_force_n"], ev["shear_force_n"], ev["moment_nm"],
            hist, self.counters, self.clock, self.kernel_params(),
        )
        c.count = int(self.counters[K.C_NCONTACTS])
        wc.count = int(self.counters[K.C_NWALLCONTACTS])
        nev = int(self.counters[K.C_NEVENTS])
        if nev:
            self.cracks.extend(ev, nev)
        return int(status), int(steps)

    def _grow(self) -> None:
        need = int(self.counters[K.C_REQUIRED_CAPACITY])
        if need > self.contacts.capacity:
            self.contacts = self.contacts.grown(int(need * 1.5) + 16)
        needw = int(self.counters[K.C_REQUIRED_WALL_CAPACITY])
        if needw > len(self.wall_contacts.particle):
            self.wall_contacts = WallContacts.allocate(int(needw * 1.5) + 16)
        self.counters[K.C_NEED_REBUILD] = 1

    # -- bonds -----------------------------------------------------------------------------
    def install_bonds(self, installation_gap_m: float, rng: np.random.Generator,
                      pairs: np.ndarray | None = None) -> int:
        """Install parallel bonds at every pair with gap <= ``installation_gap_m``.

        Bond force and moment start at zero (P&C 2004); strengths are the material's means,
        or drawn per bond from its distribution (normal truncated at > 0, or Weibull with the
        same mean and coefficient of variation). Returns the number of bonds installed.
        """
        mat = self.material
        if not mat.bonded:
            return 0
        self.prepare()
        c = self.contacts
        p = self.particles
        n = c.count
        ii, jj = c.i[:n], c.j[:n]
        if pairs is not None:
            keys = ii * len(p) + jj
            want = np.asarray(pairs[:, 0], dtype=np.int64) * len(p) + np.asarray(pairs[:, 1])
            sel = np.isin(keys, want)
            missing = len(want) - int(sel.sum())
            if missing:
                raise ValueError(f"{missing} requested bond pairs are not neighbours")
        else:
            d = np.hypot(p.x[jj] - p.x[ii], p.y[jj] - p.y[ii])
            gap = d - (p.radius[ii] + p.radius[jj])
            sel = gap <= installation_gap_m
        idx = np.nonzero(sel)[0]
        nb = len(idx)
        c.bond_state[idx] = BOND_INTACT
        c.bond_normal_force[idx] = 0.0
        c.bond_shear_force[idx] = 0.0
        c.bond_moment[idx] = 0.0
        rmin = np.minimum(p.radius[ii[idx]], p.radius[jj[idx]])
        c.bond_radius_m[idx] = mat.pb_radius_multiplier * rmin
        factor = strength_factors(mat.strength_distribution, mat.strength_cov, nb, rng)
        c.bond_tensile_pa[idx] = mat.pb_tensile_pa * factor
        # one draw per bond scales both strengths, keeping K_sigma = c/sigma_c per bond
        c.bond_cohesion_pa[idx] = mat.pb_cohesion_pa * factor
        self._events = None
        # the bonds add stiffness: the critical timestep must be re-estimated with them
        self.request_rebuild()
        self.prepare()
        return nb

    # -- observables -----------------------------------------------------------------------
    def n_bonds_intact(self) -> int:
        return int(np.count_nonzero(self.contacts.live("bond_state") == BOND_INTACT))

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

    def linear_normal_stiffness(self) -> np.ndarray:
        c = self.contacts
        r = self.particles.radius
        ri, rj = r[c.i[: c.count]], r[c.j[: c.count]]
        return 2.0 * self.thickness_m * self.material.emod_pa * np.minimum(ri, rj) / (ri + rj)

    def strain_energy_j(self) -> float:
        """Elastic energy stored in linear springs and intact bonds [J]."""
        c = self.contacts
        n = c.count
        if n == 0:
            return 0.0
        _, _, _, _, _, overlap = self.contact_geometry()
        kn = self.linear_normal_stiffness()
        ks = kn / self.material.kratio
        ov = np.maximum(overlap, 0.0)
        e = 0.5 * kn * ov**2 + 0.5 * np.where(ov > 0, c.shear_force[:n], 0.0) ** 2 / ks
        bonded = np.nonzero(c.bond_state[:n] == BOND_INTACT)[0]
        if self.material.bonded and len(bonded):
            r = self.particles.radius
            rsum = r[c.i[bonded]] + r[c.j[bonded]]
            rbar = c.bond_radius_m[bonded]
            area = 2 * rbar * self.thickness_m
            inert = (2.0 / 3.0) * rbar**3 * self.thickness_m
            knb = self.material.pb_emod_pa / rsum
            ksb = knb / self.material.pb_kratio
            eb = (0.5 * c.bond_normal_force[bonded] ** 2 / (knb * area)
                  + 0.5 * c.bond_shear_force[bonded] ** 2 / (ksb * area)
                  + 0.5 * c.bond_moment[bonded] ** 2 / (knb * inert))
            e = np.append(e, eb)
        wc = self.wall_contacts
        if wc.count:
            pw = wc.particle[: wc.count]
            ww = wc.wall[: wc.count]
            w = self.walls
            p = self.particles
            sd = (p.x[pw] - w.x0[ww]) * w.nx[ww] + (p.y[pw] - w.y0[ww]) * w.ny[ww]
            ov = np.maximum(p.radius[pw] - sd, 0.0)
            e = np.append(e, 0.5 * 2 * self.thickness_m * self.material.emod_pa * ov**2)
        return float(np.sum(e))

    def unbalanced_force_ratio(self) -> float:
        """Mean |resultant force| per free particle / mean contact force (YADE's measure)."""
        p = self.particles
        c = self.contacts
        n = c.count
        if n == 0:
            return 0.0
        _, _, _, _, _, overlap = self.contact_geometry()
        fn = np.abs(self.linear_normal_stiffness() * np.maximum(overlap, 0)
                    - np.where(c.bond_state[:n] == BOND_INTACT, c.bond_normal_force[:n], 0.0))
        mean_contact = float(np.mean(fn[fn > 0])) if np.any(fn > 0) else 0.0
        if mean_contact == 0.0:
            return 0.0
        free = p.fixed == 0
        res = np.hypot(p.fx[free], p.fy[free])
        return float(np.mean(res) / mean_contact)

    def coordination(self, gap_m: float = 0.0) -> np.ndarray:
        """Number of neighbours within ``gap_m`` (or bonded) per particle."""
        i, j, _, _, d, overlap = self.contact_geometry()
        c = self.contacts
        touching = (-overlap <= gap_m) | (c.bond_state[: c.count] == BOND_INTACT)
        cnt = np.zeros(len(self.particles), dtype=np.int64)
        np.add.at(cnt, i[touching], 1)
        np.add.at(cnt, j[touching], 1)
        return cnt

    def wall_stress_pa(self, k: int, area_m2: float) -> float:
        """Compressive normal stress on wall ``k`` over ``area_m2`` [Pa]."""
        return self.walls.normal_force_n(k) / area_m2

    def average_stress_pa(self, area_m2: float) -> np.ndarray:
        """Love–Weber average stress ``sigma_ij = -(1/A) sum_c f_i l_j`` [Pa], compression +.

        Sums over ball-ball contacts (branch vector ``l`` from i to j, force on j) and returns a
        2x2 tensor with compression positive; ``area_m2`` is the specimen area times thickness.
        """
        c = self.contacts
        n = c.count
        p = self.particles
        i, j, nx, ny, d, overlap = self.contact_geometry()
        kn = self.linear_normal_stiffness()
        fn = kn * np.maximum(overlap, 0)
        fs = np.where(overlap > 0, c.shear_force[:n], 0.0)
        bonded = c.bond_state[:n] == BOND_INTACT
        fn = fn - np.where(bonded, c.bond_normal_force[:n], 0.0)
        fs = fs + np.where(bonded, c.bond_shear_force[:n], 0.0)
        fx = fn * nx - fs * ny
        fy = fn * ny + fs * nx
        lx, ly = p.x[j] - p.x[i], p.y[j] - p.y[i]
        s = np.array([[np.sum(fx * lx), np.sum(fx * ly)], [np.sum(fy * lx), np.sum(fy * ly)]])
        return s / area_m2


def strength_factors(distribution: str, cov: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """Per-bond multipliers of the mean strength (mean 1, coefficient of variation ``cov``)."""
    if distribution == "uniform" or cov == 0 or n == 0:
        return np.ones(n)
    if distribution == "normal":
        f = rng.normal(1.0, cov, n)
        # truncate at > 0 by redrawing (P&C 2004 used normal strengths, necessarily positive)
        bad = f <= 0.05
        while bad.any():
            f[bad] = rng.normal(1.0, cov, int(bad.sum()))
            bad = f <= 0.05
        return f
    if distribution == "weibull":
        from scipy.optimize import brentq
        from scipy.special import gamma

        def cov_of(m):
            g1 = gamma(1 + 1 / m)
            return math.sqrt(gamma(1 + 2 / m) - g1 * g1) / g1

        m = brentq(lambda mm: cov_of(mm) - cov, 0.3, 200.0)
        scale = 1.0 / gamma(1 + 1 / m)
        return scale * rng.weibull(m, n)
    raise ValueError(f"strength_distribution: unknown {distribution!r}")
