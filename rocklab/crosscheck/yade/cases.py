"""The cross-check cases: the specimens, the YADE-side inputs (specs) and the rocklab side of
every protocol.

Every case builds one specimen in rocklab (positions, radii, bonds) and exports it, with the
contact-level stiffnesses and strengths rocklab uses, to a JSON input of the YADE-side script
(``yade_side/yade_runner.py``, see :mod:`.execute`); the same protocol then runs in rocklab here.
The comparison is in :mod:`.compare`.

1. ``two_particle``: two bonded disks (R = 0.4 / 0.5 mm, normal at 30 deg) under imposed
   kinematics -- tension, shear, shear under compression, bending. Bond-only mapping: YADE's
   CohFrict bond gets ``kn_bar A_bar``, ``ks_bar A_bar``, ``kn_bar I_bar`` and the force
   capacities ``sigma_c A_bar``, ``c A_bar``; rocklab's linear part is switched off by
   ``emod = 1 Pa`` (k_n ~ 1 N/m, 1e-10 of the bond; there are no walls in this case) and the
   moment contribution by ``pb_moment_factor = 0`` (YADE bonds never break in bending).
2. ``assembly``: an unbonded frictional assembly from rocklab's genesis (continuous radii).
   Both codes use rocklab's radius-DEPENDENT linear law ``k_n = 2 t E min(R1,R2)/(R1+R2)``:
   YADE gets one material per distinct radius and a MatchMaker holding the exact value for every
   radius pair (``contact.stiffness_rule = "pfc_deformability"``). Walls: 4 frictionless walls
   with ``k_w = 2 t E`` (rocklab's wall law). Small-strain confined (uniaxial-strain)
   compression, and a biaxial test with PFC servo lateral walls to 5 % axial strain.
3. ``bonded``: elastic response of bonded specimens between frictionless platens:
   (a) bond-only on the genesis specimen with every radius reduced by ``delta`` (0.5 % of
   R_min), so rocklab's linear part never engages; (b) the same on a hexagonal lattice; (c) the
   genesis specimen with its real overlaps, rocklab's full parallel bond with mu = 0 vs YADE's
   exact bilinear normal law; (d) rocklab with mu = 0.5 vs YADE's bilinear and lumped-spring
   ("symmetric") mappings.
"""
from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rocklab.contact.parallel_bond import material_si
from rocklab.engine.model import Model
from rocklab.engine.state import Particles, RunControl, Walls
from rocklab.genesis.packing import vessel_walls
from rocklab.genesis.specimen import SpecimenSpec, bondable_pairs, get_specimen

T = 1.0  # disk thickness [m]
RHO = 2950.0
EBAR = 17.5e9  # bond modulus E_bar [Pa]
ESTAR = 17.5e9  # linear modulus E* [Pa] (bonded cases)
KAPPA = 2.5  # kn/ks for both parts
LAMBDA = 1.0
SIGMA_C = 20e6
COHESION = 40e6
PHI_BAR_DEG = 30.0
HUGE = 1e30

SIZES: dict[str, dict[str, Any]] = {
    "ci": {
        "assembly_n_packings": 3, "assembly_w_mm": 6.0, "assembly_h_mm": 12.0,
        "bonded_w_mm": 8.0, "bonded_h_mm": 16.0, "hex_ncol": 12, "hex_nrow": 20,
        # YADE biaxial runs per packing: the packing as given + (n - 1) round-off-perturbed copies.
        # The chaos band is 3 sqrt(sum_k s_k^2 (1/17 + 1/n)) / 3 (compare._asm_compare): on the
        # packings of 2026-12-25 (fastmath without 'contract') rocklab's per-packing sds of the
        # eps_v window mean are 4.6, 3.0 and 7.7 % (1.9-2.8 % on the earlier packings), so
        # n = 2 gave a 7.1 % band against the 5 % tolerance, n = 4 5.3 %, n = 5 4.8 %
        "biaxial_yade_runs": 5,
    },
    "full": {
        "assembly_n_packings": 12, "assembly_w_mm": 8.0, "assembly_h_mm": 16.0,
        "bonded_w_mm": 16.0, "bonded_h_mm": 32.0, "hex_ncol": 24, "hex_nrow": 40,
        "biaxial_yade_runs": 1,
    },
}


def _pbm_contact(r1: float, r2: float, *, ebar=EBAR, estar=ESTAR, kappa=KAPPA, lam=LAMBDA):
    """Contact-level PBM values exactly as rocklab computes them (kernel.py / parallel_bond.py)."""
    rmin = min(r1, r2)
    rb = lam * rmin
    area = 2 * rb * T
    inert = 2.0 / 3.0 * rb ** 3 * T
    knbar = ebar / (r1 + r2)
    kn_lin = 2 * T * estar * rmin / (r1 + r2)
    return {"rb": rb, "area": area, "inertia": inert, "kn_bond": knbar * area,
            "ks_bond": knbar * area / kappa, "kr_bond": knbar * inert,
            "kn_lin": kn_lin, "ks_lin": kn_lin / kappa}


def _material(**kw):
    base = dict(emod_pa=ESTAR, kratio=KAPPA, friction=0.0, pb_emod_pa=EBAR, pb_kratio=KAPPA,
                pb_tensile_pa=HUGE, pb_cohesion_pa=HUGE, pb_friction_angle_deg=0.0,
                pb_radius_multiplier=LAMBDA, pb_moment_factor=0.0)
    base.update(kw)
    return material_si(**base)


# ============================================================================ case 1
TP_R1, TP_R2 = 0.4e-3, 0.5e-3
TP_ANGLE_DEG = 30.0
TP_DT = 1e-7
TP_LOADS = {
    "tension": {"mode": "tension", "velocity_m_s": 1e-3, "steps": 12000},
    "shear": {"mode": "shear", "velocity_m_s": 5e-3, "steps": 12000},
    "shear_compression": {"mode": "shear_compression", "velocity_m_s": 5e-3,
                          "preload_velocity_m_s": 1e-3, "preload_N": 5000.0, "steps": 13000},
    "bending": {"mode": "bending", "angular_velocity_rad_s": 2.0, "steps": 20000},
}


def _tp_geometry():
    a = math.radians(TP_ANGLE_DEG)
    d0 = TP_R1 + TP_R2  # touching: gap 0
    n0 = np.array([math.cos(a), math.sin(a)])
    return d0, n0, np.array([-n0[1], n0[0]])


def _tp_phases(load: dict):
    """(name, steps, [[vx1,vy1],[vx2,vy2]], [w1,w2]) exactly as the YADE runner builds them."""
    d0, n0, t0 = _tp_geometry()
    zero = [0.0, 0.0]
    mode = load["mode"]
    if mode == "tension":
        return [("main", load["steps"], [zero, list(load["velocity_m_s"] * n0)], [0.0, 0.0])]
    if mode == "shear":
        return [("main", load["steps"], [zero, list(load["velocity_m_s"] * t0)], [0.0, 0.0])]
    if mode == "shear_compression":
        vp = abs(load["preload_velocity_m_s"])
        return [("preload", load["preload_steps"], [zero, list(-vp * n0)], [0.0, 0.0]),
                ("main", load["steps"], [zero, list(load["velocity_m_s"] * t0)], [0.0, 0.0])]
    w = load["angular_velocity_rad_s"]
    return [("main", load["steps"], [zero, zero],
             [-w * TP_R2 / (TP_R1 + TP_R2), w * TP_R1 / (TP_R1 + TP_R2)])]


def two_particle_spec(name: str) -> dict:
    """YADE runner input of two-particle test ``name`` (bond_only mapping of rocklab's bond)."""
    d0, n0, _ = _tp_geometry()
    pc = _pbm_contact(TP_R1, TP_R2)
    load = dict(TP_LOADS[name])
    if "preload_N" in load:
        load["preload_steps"] = int(math.ceil(load.pop("preload_N") /
                                              (pc["kn_bond"] * abs(load["preload_velocity_m_s"]) * TP_DT)))
    load["sample_every"] = 1
    return {
        "case": "two_particle", "label": f"rocklab cross-check: two particles, {name}",
        "avoid_granular_ratcheting": False,
        "dt_s": TP_DT, "density_kg_m3": RHO, "thickness_m": T, "damping": 0.0,
        "particles": {"x": [0.0, d0 * n0[0]], "y": [0.0, d0 * n0[1]], "r": [TP_R1, TP_R2]},
        "bond": {"kn_bond_N_m": pc["kn_bond"], "ks_bond_N_m": pc["ks_bond"],
                 "kr_bond_Nm_rad": pc["kr_bond"], "tensile_capacity_N": SIGMA_C * pc["area"],
                 "shear_capacity_N": COHESION * pc["area"], "friction_angle_deg": PHI_BAR_DEG,
                 "bond_radius_m": pc["rb"]},
        "loading": load,
    }


def two_particle_rocklab(spec: dict, moment_factor: float = 0.0) -> dict:
    """Run the two-particle spec in rocklab; history with the YADE runner's columns."""

    p = spec["particles"]
    parts = Particles.create(p["x"], p["y"], p["r"], spec["density_kg_m3"], T)
    parts.fixed[:] = 7  # all velocities prescribed
    # bond-only: linear part switched off (emod 1 Pa -> k_n ~ 1 N/m), no friction
    mat = _material(emod_pa=1.0, friction=0.0, pb_tensile_pa=SIGMA_C, pb_cohesion_pa=COHESION,
                    pb_friction_angle_deg=PHI_BAR_DEG, pb_moment_factor=moment_factor)
    model = Model(parts, Walls.empty(), mat, RunControl(damping=0.0, fixed_timestep_s=spec["dt_s"]), T)
    if model.install_bonds(0.0, np.random.default_rng(0), pairs=np.array([[0, 1]])) != 1:
        raise RuntimeError("two_particle: bond not installed")
    d0vec = np.array([parts.x[1] - parts.x[0], parts.y[1] - parts.y[0]])
    d0 = float(np.linalg.norm(d0vec))
    t0 = np.array([-d0vec[1], d0vec[0]]) / d0
    cols = {k: [] for k in ("step", "phase", "dn_m", "ds_m", "theta_rad", "N_N", "S_N", "M_Nm", "intact")}
    step = 0
    t_start = time.time()
    for name, nst, vv, ww in _tp_phases(spec["loading"]):
        parts.vx[:] = [vv[0][0], vv[1][0]]
        parts.vy[:] = [vv[0][1], vv[1][1]]
        parts.omega[:] = ww
        for _ in range(int(nst)):
            rel = np.array([parts.x[1] - parts.x[0], parts.y[1] - parts.y[0]])
            dn = float(np.linalg.norm(rel)) - d0
            ds = float((rel - d0vec) @ t0)
            th = float(parts.rotation[1] - parts.rotation[0])
            model.advance(1)
            # the force of this step was computed at the configuration recorded above
            c = model.contacts
            if c.count:
                k = 0
                intact = int(c.bond_state[k] == 3)
                N, S, M = c.bond_normal_force[k], c.bond_shear_force[k], c.bond_moment[k]
            else:
                intact, N, S, M = 0, 0.0, 0.0, 0.0
            for key, val in (("step", step), ("phase", name), ("dn_m", dn), ("ds_m", ds),
                             ("theta_rad", th), ("N_N", float(N)), ("S_N", float(S)),
                             ("M_Nm", float(M)), ("intact", intact)):
                cols[key].append(val)
            step += 1
    cr = model.cracks
    return {"history": cols, "break_step": int(cr.step[0]) if len(cr) else None,
            "break_mode": {1: "tension", 2: "shear"}.get(int(cr.mode[0])) if len(cr) else None,
            "wallclock_s": time.time() - t_start}


def _tp_closed_forms(spec: dict) -> dict:
    """Closed forms of the imposed (continuous) kinematics, rocklab's PBM formulas."""
    pc = _pbm_contact(TP_R1, TP_R2)
    kn, ks = pc["kn_bond"], pc["ks_bond"]
    Tc, Sc = SIGMA_C * pc["area"], COHESION * pc["area"]
    tanp = math.tan(math.radians(PHI_BAR_DEG))
    d0 = TP_R1 + TP_R2
    load = spec["loading"]
    out = {"kn": kn, "ks": ks, "kr": pc["kr_bond"], "tension_capacity": Tc,
           "bending_capacity_beta1": pc["inertia"] * SIGMA_C / pc["rb"]}
    if load["mode"] in ("shear", "shear_compression"):
        d1 = d0
        if load["mode"] == "shear_compression":
            d1 = d0 - load["preload_steps"] * abs(load["preload_velocity_m_s"]) * TP_DT
        # particle 2 translates along the initial tangent by s: d = sqrt(d1^2 + s^2), the
        # tangent turns so the shear displacement along it is d1 asinh(s/d1); N = kn (d - d0)
        def crit(s):
            d = math.hypot(d1, s)
            N = kn * (d - d0)
            S = ks * d1 * math.asinh(s / d1)
            return S - (Sc - N * tanp)
        s_b = brentq(crit, 0.0, 10 * Sc / ks)
        d = math.hypot(d1, s_b)
        out["shear_capacity"] = ks * d1 * math.asinh(s_b / d1)
        out["N_at_shear_break"] = kn * (d - d0)
    return out


# ============================================================================ case 2
ASM_E = 1.0e9  # linear modulus of the granular assembly [Pa]: k_n = t E for equal radii
ASM_MU = 0.5
ASM_SIGMA0 = 1e5
ASM_V_CONFINED = 0.005  # per platen [m/s]
ASM_V_BIAXIAL = 0.025
ASM_EPS_CONFINED = 1e-3
ASM_EPS_BIAXIAL = 0.05
SERVO_ALPHA = 0.5
SERVO_VMAX = 0.5
PERTURB_M = 1e-12  # chaos control: random displacement of every particle [m]
N_CHAOS_REPLICAS = 16
CHAOS_K = 3.0
BIAX_TOL = {"q_peak": 5.0, "q_end": 5.0, "q_curve": 5.0, "phi_peak": 4.0, "ev_curve": 10.0,
            "sxx_end": 2.0, "q_avg": 5.0, "ev_avg": 10.0}


def assembly_specimen(size: dict, seed: int):
    """Frictionless genesis packing at 0.1 MPa (rocklab), radii uniform in [0.3, 0.498] mm."""

    spec = SpecimenSpec(shape="rectangle", length_mm=size["assembly_h_mm"],
                        width_mm=size["assembly_w_mm"], r_min_mm=0.3, r_ratio=1.66,
                        density_kg_m3=RHO, porosity=0.16, installation_stress_mpa=ASM_SIGMA0 / 1e6,
                        packing_emod_gpa=ASM_E / 1e9, seed=seed)
    return get_specimen(spec)


def _asm_dt(x, y, r) -> float:
    """0.7 x rocklab's (conservative) critical timestep of the packing in its vessel."""

    W, H = float(np.max(x + r)), float(np.max(y + r))
    m = Model(Particles.create(x, y, r, RHO, T), vessel_walls(W, H),
              _material(emod_pa=ASM_E, pb_emod_pa=0.0, friction=ASM_MU), RunControl(), T)
    m.prepare()
    return float(f"{0.7 * m.critical_timestep_s:.3g}")


def assembly_spec(sp, mode: str, dt: float) -> dict:
    eps = ASM_EPS_CONFINED if mode == "confined" else ASM_EPS_BIAXIAL
    v = ASM_V_CONFINED if mode == "confined" else ASM_V_BIAXIAL
    steps = int(math.ceil(eps * sp.height_m / (2 * v * dt)))
    every = max(1, steps // 200)
    load = {"mode": mode, "top_velocity_m_s": -v, "bottom_velocity_m_s": v, "steps": steps,
            "sample_every": every}
    if mode == "biaxial":
        load.update(confining_stress_Pa=ASM_SIGMA0, servo_alpha=SERVO_ALPHA,
                    servo_max_velocity_m_s=SERVO_VMAX)
    return {
        "case": "assembly_compression", "label": f"rocklab genesis seed {sp.spec.seed}, {mode}",
        "avoid_granular_ratcheting": False, "damping_mode": "pfc",
        "dt_s": dt, "density_kg_m3": RHO, "thickness_m": T, "damping": 0.7,
        "particles": {"x": sp.x.tolist(), "y": sp.y.tolist(), "r": sp.radius.tolist()},
        "contact": {"stiffness_rule": "pfc_deformability", "emod_Pa": ASM_E, "kratio": KAPPA,
                    "friction": ASM_MU},
        "walls": {"kn_N_m": 2 * T * ASM_E, "ks_N_m": 0.0, "friction": 0.0,
                  "x_left_m": 0.0, "x_right_m": sp.width_m, "y_bottom_m": 0.0, "y_top_m": sp.height_m},
        "loading": load,
    }


def perturbed_spec(spec: dict, seed: int) -> dict:
    """A copy of an assembly spec with every particle displaced by a random ~``PERTURB_M``
    (normal, per coordinate): the same packing up to round-off, the chaos control. YADE and rocklab
    get the identical perturbed state for the same ``seed``."""
    rng = np.random.default_rng(seed)
    p = spec["particles"]
    x = np.asarray(p["x"], dtype=float)
    y = np.asarray(p["y"], dtype=float)
    x = x + rng.normal(0.0, PERTURB_M, len(x))
    y = y + rng.normal(0.0, PERTURB_M, len(y))
    return dict(spec, particles=dict(p, x=x.tolist(), y=y.tolist()),
                label=f"{spec.get('label', '')}, perturbed (seed {seed})")


def assembly_rocklab(spec: dict, perturb_seed: int | None = None) -> dict:
    """The assembly_compression spec in rocklab (walls = long one-sided segments).

    ``perturb_seed``: displace every particle by a random ~1e-12 m (the chaos control: the same
    engine started from a round-off-perturbed copy of the packing).
    """

    if perturb_seed is not None:
        spec = perturbed_spec(spec, perturb_seed)
    p = spec["particles"]
    wl = spec["walls"]
    load = spec["loading"]
    dt = spec["dt_s"]
    parts = Particles.create(p["x"], p["y"], p["r"], spec["density_kg_m3"], T)
    W0, H0 = wl["x_right_m"] - wl["x_left_m"], wl["y_top_m"] - wl["y_bottom_m"]
    walls = vessel_walls(W0, H0)  # bottom, top, right, left; segments 2x longer than the box
    for k in range(4):
        walls.x0[k] += wl["x_left_m"]
        walls.x1[k] += wl["x_left_m"]
        walls.y0[k] += wl["y_bottom_m"]
        walls.y1[k] += wl["y_bottom_m"]
    c = spec["contact"]
    mat = _material(emod_pa=c["emod_Pa"], kratio=c["kratio"], friction=c["friction"], pb_emod_pa=0.0)
    if abs(2 * T * c["emod_Pa"] - wl["kn_N_m"]) > 1e-9 * wl["kn_N_m"]:
        raise ValueError("rocklab's wall stiffness is 2 t E: walls.kn_N_m must equal it")
    model = Model(parts, walls, mat, RunControl(damping=spec["damping"], fixed_timestep_s=dt), T)
    biax = load["mode"] == "biaxial"
    if biax:
        walls.servo[2:4] = 1
        walls.servo_target_pa[2:4] = load["confining_stress_Pa"]
        walls.servo_gain[2:4] = load["servo_alpha"]
        walls.servo_vmax_m_s[2:4] = load["servo_max_velocity_m_s"]
    walls.vy[0] = load["bottom_velocity_m_s"]
    walls.vy[1] = load["top_velocity_m_s"]
    every, steps = int(load["sample_every"]), int(load["steps"])
    rows = {k: [] for k in ("step", "eps_a", "eps_l", "eps_v", "sig_yy_Pa", "sig_top_Pa", "sig_bot_Pa",
                            "sig_xx_Pa", "q_Pa", "W_m", "H_m", "coordination", "sliding_fraction")}
    mu = c["friction"]
    r = parts.radius

    def geometry_at_force():
        # the last force computation used the positions before the last move (x - v dt)
        xl = walls.x0[3] - walls.vx[3] * dt
        xr = walls.x0[2] - walls.vx[2] * dt
        yb = walls.y0[0] - walls.vy[0] * dt
        yt = walls.y0[1] - walls.vy[1] * dt
        return xr - xl, yt - yb

    def sample(step):
        W, H = geometry_at_force()
        s = [walls.normal_force_n(k) / ((W if k < 2 else H) * T) for k in range(4)]
        cc = model.contacts
        n = cc.count
        i, j = cc.i[:n], cc.j[:n]
        xi = parts.x - parts.vx * dt
        yi = parts.y - parts.vy * dt
        d = np.hypot(xi[j] - xi[i], yi[j] - yi[i])
        ov = r[i] + r[j] - d
        touch = ov > 0
        kn = 2 * T * c["emod_Pa"] * np.minimum(r[i], r[j]) / (r[i] + r[j])
        fn = kn * np.maximum(ov, 0)
        fs = np.abs(cc.shear_force[:n])
        slide = touch & (fs >= (1 - 1e-9) * mu * fn) & (fn > 0)
        npp = int(touch.sum())
        vals = {"step": step, "eps_a": (H0 - H) / H0, "eps_l": (W0 - W) / W0,
                "eps_v": 1 - W * H / (W0 * H0), "sig_yy_Pa": 0.5 * (s[0] + s[1]),
                "sig_top_Pa": s[1], "sig_bot_Pa": s[0], "sig_xx_Pa": 0.5 * (s[2] + s[3]),
                "q_Pa": 0.5 * (s[0] + s[1] - s[2] - s[3]), "W_m": W, "H_m": H,
                "coordination": 2.0 * npp / len(r), "sliding_fraction": slide.sum() / max(npp, 1)}
        for k, v in vals.items():
            rows[k].append(float(v))

    def servo_areas():
        if biax:
            walls.servo_area_m2[2:4] = (walls.y0[1] - walls.y0[0]) * T

    t0 = time.time()
    servo_areas()
    model.advance(1)
    sample(0)
    done = 1
    while done < steps + 1:
        servo_areas()  # PFC/YADE use the current wall length; rocklab's area is set per chunk
        nxt = min(every, steps + 1 - done)
        model.advance(nxt)
        done += nxt
        sample(done - 1)
    return {"history": rows, "wallclock_s": time.time() - t0}


# ============================================================================ case 3
BOND_EPS = 5e-4  # final axial strain of the elastic tests
BOND_V = 0.01  # platen speed [m/s] (each)
SHRINK = 0.005  # bond-only: radii reduced by SHRINK * R_min (uniformly)
GHOST_GAP = 0.02  # bilinear: unbonded pairs with gap < GHOST_GAP * R_mean pre-registered in YADE


def bonded_specimen(size: dict, seed: int = 1):

    spec = SpecimenSpec(shape="rectangle", length_mm=size["bonded_h_mm"], width_mm=size["bonded_w_mm"],
                        r_min_mm=0.3, r_ratio=1.66, density_kg_m3=RHO, porosity=0.16,
                        installation_stress_mpa=0.1, installation_gap_ratio=1e-3,
                        packing_emod_gpa=20.0, seed=seed)
    return get_specimen(spec)


def hex_lattice(ncol: int, nrow: int, R0: float = 0.5e-3):
    d = 2 * R0
    xs, ys = [], []
    for j in range(nrow):
        for i in range(ncol):
            xs.append(i * d + (0.5 * d if j % 2 else 0.0))
            ys.append(j * d * math.sqrt(3) / 2)
    x, y = np.array(xs), np.array(ys)
    col = np.rint((x - np.where(np.arange(len(x)) // ncol % 2 == 1, 0.5 * d, 0.0)) / d).astype(int)
    row = np.arange(len(x)) // ncol
    gauges = {"left_ids": np.nonzero(col == 2)[0].tolist(),
              "right_ids": np.nonzero(col == ncol - 3)[0].tolist(),
              "bottom_ids": np.nonzero(row == 2)[0].tolist(),
              "top_ids": np.nonzero(row == nrow - 3)[0].tolist()}

    pairs = bondable_pairs(x, y, np.full(len(x), R0), 1e-6 * R0)
    return x, y, np.full(len(x), R0), pairs, gauges, ncol * d


def _default_gauges(x, y, r):
    rm = float(np.mean(r))
    g = {"left_ids": x - r < np.min(x - r) + 1.5 * rm, "right_ids": x + r > np.max(x + r) - 1.5 * rm,
         "bottom_ids": y - r < np.min(y - r) + 1.5 * rm, "top_ids": y + r > np.max(y + r) - 1.5 * rm}
    return {k: np.nonzero(v)[0].tolist() for k, v in g.items()}


def _bonded_dt(x, y, r, pairs, mat) -> float:

    m = Model(Particles.create(x, y, r, RHO, T), Walls.empty(), mat, RunControl(), T)
    m.install_bonds(0.0, np.random.default_rng(0), pairs=pairs)
    m.request_rebuild()
    m.prepare()
    return float(f"{0.8 * m.critical_timestep_s:.3g}")


def bonded_spec(x, y, r, pairs, *, mapping: str, dt: float, mu: float, gauges: dict, width: float,
                relax_steps: int, ghosts: np.ndarray | None = None, label: str = "") -> dict:
    """YADE runner input for a bonded elastic test of rocklab's parallel-bond specimen."""
    H = float(np.max(y + r) - np.min(y - r))
    steps = int(math.ceil(BOND_EPS * H / (2 * BOND_V * dt)))
    pcs = [_pbm_contact(r[a], r[b]) for a, b in pairs]
    bi, bj = [int(a) for a in pairs[:, 0]], [int(b) for b in pairs[:, 1]]
    u0 = [float(r[a] + r[b] - math.hypot(x[b] - x[a], y[b] - y[a])) for a, b in pairs]
    kn = [q["kn_bond"] for q in pcs]
    ks = [q["ks_bond"] for q in pcs]
    kr = [q["kr_bond"] for q in pcs]
    knl = [q["kn_lin"] for q in pcs]
    ksl = [q["ks_lin"] for q in pcs]
    if ghosts is not None and len(ghosts):
        # unbonded neighbours: "bonds" of negligible stiffness -> in the bilinear mapping they act
        # as kn_lin * max(u, 0) with zero shear: rocklab's frictionless radius-dependent contact
        for a, b in ghosts:
            q = _pbm_contact(r[a], r[b])
            bi.append(int(a))
            bj.append(int(b))
            u0.append(float(r[a] + r[b] - math.hypot(x[b] - x[a], y[b] - y[a])))
            kn.append(1e-6)
            ks.append(1e-6)
            kr.append(0.0)
            knl.append(q["kn_lin"])
            ksl.append(0.0)
    return {
        "case": "bonded_elastic", "label": label, "avoid_granular_ratcheting": False,
        "damping_mode": "pfc", "dt_s": dt, "density_kg_m3": RHO, "thickness_m": T,
        "damping": 0.7, "mapping": mapping,
        "particles": {"x": list(map(float, x)), "y": list(map(float, y)), "r": list(map(float, r))},
        "bonds": {"i": bi, "j": bj, "kn_bond_N_m": kn, "ks_bond_N_m": ks, "kr_bond_Nm_rad": kr,
                  "tensile_capacity_N": HUGE, "shear_capacity_N": HUGE, "friction_angle_deg": 0.0,
                  "kn_lin_N_m": knl, "ks_lin_N_m": ksl, "u0_m": u0},
        "contact": {"kn_N_m": T * ESTAR, "ks_N_m": T * ESTAR / KAPPA, "friction": mu},
        "walls": {"kn_N_m": 2 * T * ESTAR, "ks_N_m": 2 * T * ESTAR / KAPPA, "friction": 0.0,
                  "y_bottom_m": float(np.min(y - r)), "y_top_m": float(np.max(y + r))},
        "specimen_width_m": float(width), "gauges": gauges, "fit_range": [0.25, 1.0],
        "loading": {"top_velocity_m_s": -BOND_V, "bottom_velocity_m_s": BOND_V,
                    "relax_steps": int(relax_steps), "steps": steps, "sample_every": max(1, steps // 100)},
    }


def bonded_rocklab(spec: dict, pairs: np.ndarray, mat) -> dict:
    """The bonded_elastic spec in rocklab (bonds on ``pairs`` only; ghosts are YADE-only)."""

    p = spec["particles"]
    x, y, r = (np.asarray(p[k]) for k in ("x", "y", "r"))
    wl = spec["walls"]
    if abs(2 * T * mat.wall_emod_pa - wl["kn_N_m"]) > 1e-9 * wl["kn_N_m"]:
        raise ValueError("rocklab's wall stiffness is 2 t E: walls.kn_N_m must equal it")
    dt = spec["dt_s"]
    W = float(np.max(x + r) - np.min(x - r))
    xa, xb = float(np.min(x - r)) - W, float(np.max(x + r)) + W
    yb, yt = wl["y_bottom_m"], wl["y_top_m"]
    walls = Walls.create([(xa, yb), (xb, yt)], [(xb, yb), (xa, yt)], [(0, 1), (0, -1)])
    parts = Particles.create(x, y, r, spec["density_kg_m3"], T)
    model = Model(parts, walls, mat, RunControl(damping=spec["damping"], fixed_timestep_s=dt), T)
    nb = model.install_bonds(0.0, np.random.default_rng(0), pairs=pairs)
    if nb != len(pairs):
        raise RuntimeError("bonded: not all bonds installed")
    g = spec["gauges"]
    gl, gr, gb, gt = (np.asarray(g[k]) for k in ("left_ids", "right_ids", "bottom_ids", "top_ids"))
    Wspec = spec["specimen_width_m"]
    load = spec["loading"]
    t0 = time.time()
    if load["relax_steps"]:
        model.advance(int(load["relax_steps"]))
    walls.vy[0] = load["bottom_velocity_m_s"]
    walls.vy[1] = load["top_velocity_m_s"]
    rows = {k: [] for k in ("step", "eps_a", "eps_a_gauge", "eps_lat", "sig_a_Pa", "sig_top_Pa",
                            "sig_bot_Pa", "n_overlapping_pairs", "n_overlapping_unbonded",
                            "n_linear_at_slip")}
    mu = float(spec["contact"]["friction"])
    mat_emod = float(spec["contact"]["kn_N_m"]) / T  # the linear E*: k_n = 2 t E* min(R)/(R1+R2)
    ref = {}

    def config(first):
        # positions at the last force computation: x - v dt (walls: y0 - vy dt); before the
        # first loading step: the current positions (the YADE runner's references)
        if first:
            return parts.x.copy(), parts.y.copy(), walls.y0[1] - walls.y0[0]
        return (parts.x - parts.vx * dt, parts.y - parts.vy * dt,
                (walls.y0[1] - walls.vy[1] * dt) - (walls.y0[0] - walls.vy[0] * dt))

    xs, ys, H = config(True)
    ref.update(H0=H, Wg0=xs[gr].mean() - xs[gl].mean(), Hg0=ys[gt].mean() - ys[gb].mean())

    def sample(step):
        xs, ys, H = config(False)
        Wg = xs[gr].mean() - xs[gl].mean()
        Hg = ys[gt].mean() - ys[gb].mean()
        st = walls.normal_force_n(1) / (Wspec * T)
        sb = walls.normal_force_n(0) / (Wspec * T)
        cc = model.contacts
        n = cc.count
        i, j = cc.i[:n], cc.j[:n]
        ov = r[i] + r[j] - np.hypot(xs[j] - xs[i], ys[j] - ys[i])
        bonded = cc.bond_state[:n] == 3
        fn_lin = 2 * T * mat_emod * np.minimum(r[i], r[j]) / (r[i] + r[j]) * np.maximum(ov, 0.0)
        slip = (ov > 0) & (fn_lin > 0) & (mu > 0) & (np.abs(cc.shear_force[:n]) >= (1 - 1e-9) * mu * fn_lin)
        vals = {"step": step, "eps_a": (ref["H0"] - H) / ref["H0"],
                "eps_a_gauge": (ref["Hg0"] - Hg) / ref["Hg0"], "eps_lat": (Wg - ref["Wg0"]) / ref["Wg0"],
                "sig_a_Pa": 0.5 * (st + sb), "sig_top_Pa": st, "sig_bot_Pa": sb,
                "n_overlapping_pairs": int((ov > 0).sum()),
                "n_overlapping_unbonded": int(((ov > 0) & ~bonded).sum()),
                "n_linear_at_slip": int(slip.sum())}
        for k, v in vals.items():
            rows[k].append(float(v))

    every, steps = int(load["sample_every"]), int(load["steps"])
    model.advance(1)
    sample(0)
    done = 1
    while done < steps + 1:
        nxt = min(every, steps + 1 - done)
        model.advance(nxt)
        done += nxt
        sample(done - 1)
    return {"history": rows, "wallclock_s": time.time() - t0, "n_bonds": nb}


