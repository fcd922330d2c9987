# -*- coding: utf-8 -*-
"""JSON-driven YADE (2023.02a) runner for the rocklab <-> YADE cross-check (issue 4).

Run:   yade -n -x validation/yade/yade_runner.py IN.json OUT.json      (add -j1 for one thread)
       In yade's -x mode sys.argv == [script, IN.json, OUT.json].  Exit code 0 = OK, 2 = bad
       input, 3 = run error (OUT.json then holds {"ok": false, "error": ...}).

Units: SI everywhere (m, s, kg, N, Pa, rad unless a field name says _deg).  2D: YADE spheres at
z = 0 with blockedDOFs 'zXY' (in-plane translation + spin about z), disk masses m = rho*pi*R^2*t,
I = m R^2/2, t = thickness_m (rocklab: t = 1 m).  Stiffness and strength are imposed per
interaction (never through YADE's E*R-based material formulas).  Sign conventions of the OUTPUT:
bond normal force N tension-positive; wall stresses and strains compression-positive; lateral
strain of free (unconfined) specimens extension-positive.

Every "per-bond" field below may be a scalar (same for all) or a list with one value per item.

------------------------------------------------------------------------------------------------
Common top-level fields
  case            "two_particle" | "assembly_compression" | "bonded_elastic"
  dt_s            time step [s] (fixed, O.dt)
  density_kg_m3   particle density [kg/m3]                        (default 2650)
  thickness_m     out-of-plane thickness t of the disks [m]      (default 1.0)
  damping         local non-viscous (Cundall) damping alpha        (default 0.7; two_particle: 0)
  damping_mode    "yade" (default: NewtonIntegrator's 2nd-order form, sign of the predicted
                  mid-step velocity) | "pfc" (PFC/rocklab: F_d = -alpha |F| sign(v) per DOF, applied
                  by a PyRunner before a damping-free NewtonIntegrator; assembly and bonded cases)
  label           free text, copied to the output
  particles       {"x": [...], "y": [...], "r": [...]}   [m]  (rows are ids 0..n-1)
  avoid_granular_ratcheting  Ig2_Sphere_Sphere_ScGeom(6D) flag (default true = YADE's default).
                  true: relative shear velocity (v2 - v1) (R1+R2)/d + w2 x (-R2 n) - w1 x (R1 n);
                  false: v2 - v1 + w x (contact point - centre) with lever arms R - u/2, which is
                  PFC's (and rocklab's) contact kinematics -- use false to compare with rocklab

case "two_particle"   (2 particles, kinematic control, CohFrict bond with bond_only mapping)
  bond: kn_bond_N_m (= kn_bar*A_bar), ks_bond_N_m (= ks_bar*A_bar), kr_bond_Nm_rad (= kn_bar*I_bar),
        tensile_capacity_N (= sigma_c*A_bar), shear_capacity_N (= c_bar*A_bar),
        friction_angle_deg (phi_bar; YADE: shear capacity + Fn*tan(phi) with Fn compression > 0)
        bond_radius_m (optional, Rb: only used to report the PBM bending capacity Tc*Rb/3)
  loading:
    mode                    "tension" | "shear" | "shear_compression" | "bending"
    velocity_m_s            tension: opening speed of particle 2 along n0 (1->2);
                            shear / shear_compression: speed of particle 2 along t0 = (-n0y, n0x)
    angular_velocity_rad_s  bending: relative spin w2 - w1, split w1 = -w R2/(R1+R2),
                            w2 = w R1/(R1+R2) (zero sliding at the contact point)
    preload_velocity_m_s    shear_compression: closing speed during the preload phase
    preload_steps           shear_compression: steps of closing (or give preload_N instead:
                            steps = ceil(preload_N / (kn_bond * v * dt)))
    steps                   steps of the main phase
    sample_every            output every k steps (default 1)
    velocities_m_s, angular_velocities_rad_s   optional explicit override of the main-phase
                            kinematics: [[vx1,vy1],[vx2,vy2]], [w1,w2]
  Particle 1 (id 0) does not translate; both particles have all DOFs blocked (velocities imposed).
  history (columns, sampled after the force computation of a step, i.e. forces and positions
  belong to the same configuration): step, time_s, dn_m (centre distance - initial, opening +),
  ds_m (displacement of 2 relative to 1 along t0), theta_rad (rotation 2 - rotation 1),
  N_N (bond normal force, tension +), S_N (shear force on particle 2 along current t),
  M_Nm (bond bending moment on particle 2 about +z), Fx2_N, Fy2_N, Tz2_Nm (total force/torque on
  particle 2), intact (1/0).
  summary: peak |N|, |S|, |M| while intact, break_step, break_mode, load at the last intact step,
  trial load at the break step, checks against closed forms.

case "assembly_compression"  (unbonded, linear + Coulomb, radius-independent stiffness)
  contact: kn_N_m, ks_N_m, friction (mu = tan phi)          particle-particle
           stiffness_rule "constant" (default: kn_N_m, ks_N_m for every pair) | "pfc_deformability"
           (emod_Pa, kratio: kn = 2 t E min(R1,R2)/(R1+R2), ks = kn/kratio per pair, exactly rocklab's
           linear law; one YADE material per distinct radius + MatchMaker over all radius pairs)
  walls:   kn_N_m, ks_N_m, friction (default 0)            particle-wall (4 infinite walls)
           x_left_m, x_right_m, y_bottom_m, y_top_m        initial wall positions
                                                           (default: particle extents, touching)
  consolidation (optional): steps, stress_Pa, servo_alpha, servo_max_velocity_m_s -- all four
           walls servo-controlled to stress_Pa for `steps` steps before loading (servo as below)
  loading:
    mode               "confined" (lateral walls fixed: uniaxial strain) | "biaxial" (lateral
                       walls servo-controlled to confining_stress_Pa)
    top_velocity_m_s, bottom_velocity_m_s   signed y velocities of the platens (e.g. -v/2, +v/2)
    confining_stress_Pa                      biaxial target lateral stress
    servo_alpha (0.5), servo_max_velocity_m_s (1.0), servo_every (1)
        PFC servo per wall: v_out = alpha (F - sigma_t L t) / (kn_wall * max(Nc,1) * dt), capped
    steps, sample_every
  history: step, time_s, eps_a, eps_l, eps_v (1 - WH/(W0H0)), sig_yy_Pa (mean top/bottom),
           sig_top_Pa, sig_bot_Pa, sig_xx_Pa, sig_left_Pa, sig_right_Pa, q_Pa (sig_yy - sig_xx),
           W_m, H_m, n_contacts_pp, coordination (2 Npp / N), sliding_fraction, n_wall_contacts,
           unbalanced, kinetic_J.  (W0, H0 = wall distances at the start of loading.)

case "bonded_elastic"  (bonded specimen between frictionless platens, no lateral walls)
  bonds: i, j (particle indices), kn_bond_N_m, ks_bond_N_m, kr_bond_Nm_rad,
         tensile_capacity_N, shear_capacity_N (default 1e30 = unbreakable), friction_angle_deg (0)
         kn_lin_N_m, ks_lin_N_m  (linear part; needed by mapping "bilinear"/"symmetric")
         u0_m   overlap at bonding (> 0 overlap; default: from positions)
  mapping: "bond_only" (default) | "bilinear" | "bilinear_stick" | "symmetric"   (see README)
           bilinear_stick = bilinear normal law, shear spring ks_bond + ks_lin on every pair in
           overlap at bonding (the PBM with linear friction large enough that no contact slips)
  contact: kn_N_m, ks_N_m, friction   -- unbonded particle-particle contacts (radius-independent;
           imposed through per-particle young = kn/R, poisson = ks/kn: exact for every pair)
  walls:   kn_N_m, ks_N_m (kn/2.5), friction (0), y_bottom_m, y_top_m (default: extents)
  loading: top_velocity_m_s, bottom_velocity_m_s, relax_steps (0), steps, sample_every
  specimen_width_m   width used for the axial stress (default: x extent max(x+r) - min(x-r))
  gauges (optional): left_ids, right_ids, bottom_ids, top_ids (default: particles within 1.5 mean
           radii of the extents) -- lateral strain from mean x of left/right gauges,
           local axial strain from mean y of bottom/top gauges
  fit_range: [lo, hi] fraction of the final platen strain for the E, nu fits (default [0.25, 1])
  history: step, time_s, eps_a (platens), eps_a_gauge, eps_lat (extension +), sig_a_Pa (mean),
           sig_top_Pa, sig_bot_Pa, n_bonds_intact, unbalanced
  summary: E_Pa (platen strain), E_gauge_Pa, nu (eps_lat vs eps_a_gauge), nu_platen,
           top/bottom mismatch, n_bonds, broken bonds, dt estimate.
------------------------------------------------------------------------------------------------
"""
import sys
import os
import json
import math
import time

import numpy as np
import yade
from yade import utils  # noqa: F401  (O, engines, Vector3 ... come from the yade namespace)

SCHEMA_VERSION = 1
_HOOKS = {}           # PyRunner commands are executed in __main__: they call _HOOKS[...]()
BIG = 1e30


class InputError(Exception):
    pass


# ---------------------------------------------------------------------------------------- utils
def req(d, key, where=''):
    if key not in d:
        raise InputError('missing field %r%s' % (key, (' in ' + where) if where else ''))
    return d[key]


def per_item(val, n, name):
    if isinstance(val, (list, tuple)):
        if len(val) != n:
            raise InputError('%s: expected %d values, got %d' % (name, n, len(val)))
        return [float(v) for v in val]
    return [float(val)] * n


def zangle(b):
    axis, ang = b.state.ori.toAxisAngle()
    return ang if axis[2] >= 0 else -ang


def add_disk(x, y, r, mat, rho, t, blocked='zXY'):
    b = utils.sphere((x, y, 0.0), r, material=mat)
    m = rho * math.pi * r * r * t
    b.state.mass = m
    b.state.inertia = Vector3(1, 1, 1) * (0.5 * m * r * r)
    b.state.blockedDOFs = blocked
    return O.bodies.append(b)


def read_dynamics(spec):
    """Particles and the integration fields every dynamic case reads: x, y, r, n, density,
    thickness, time step and local damping."""
    x, y, r = read_particles(spec)
    return (x, y, r, len(x), float(spec.get('density_kg_m3', 2650.0)),
            float(spec.get('thickness_m', 1.0)), float(req(spec, 'dt_s')),
            float(spec.get('damping', 0.7)))


def read_particles(spec):
    p = req(spec, 'particles')
    x, y, r = (np.asarray(req(p, k, 'particles'), dtype=float) for k in ('x', 'y', 'r'))
    if not (len(x) == len(y) == len(r)) or len(x) == 0:
        raise InputError('particles.x/y/r must be equal-length non-empty lists')
    if np.any(r <= 0):
        raise InputError('radii must be > 0')
    return x, y, r


def linfit(xs, ys, lo, hi):
    xs = np.asarray(xs)
    ys = np.asarray(ys)
    xmax = np.max(np.abs(xs)) if len(xs) else 0.0
    sel = (np.abs(xs) >= lo * xmax) & (np.abs(xs) <= hi * xmax + 1e-300)
    if sel.sum() < 2:
        return float('nan'), float('nan')
    a, b = np.polyfit(xs[sel], ys[sel], 1)
    return float(a), float(b)


def agr_flag(spec):
    """Ig2_Sphere_Sphere_ScGeom(6D).avoidGranularRatcheting (YADE default True)."""
    return bool(spec.get('avoid_granular_ratcheting', True))


def damping_setup(spec, pids, default):
    """Local damping: ``(NewtonIntegrator damping, extra engines)``.

    damping_mode "yade" (default): YADE's NewtonIntegrator.cundallDamp2nd,
    a <- a (1 - alpha sign(a (v + a dt/2))). "pfc": PFC's / rocklab's F_d = -alpha |F| sign(v) per
    DOF (x, y, rotation z; sign(0) = 0), added in a PyRunner right before a NewtonIntegrator with
    damping 0 (Python cost ~6 us per particle per step).
    """
    alpha = float(spec.get('damping', default))
    mode = spec.get('damping_mode', 'yade')
    if mode not in ('yade', 'pfc'):
        raise InputError('damping_mode must be yade|pfc')
    if mode == 'yade' or alpha == 0.0:
        return alpha, []
    dyn = [(i, O.bodies[i].state) for i in pids]

    def damp():
        F = O.forces
        # read every force first: in 2023.02a, reading O.forces.f() after an addF() in the same
        # step returned 0 for the other bodies (unsynced container), so reads and writes are split
        ft = [(F.f(i), F.t(i)) for i, _ in dyn]
        # optional Python contact forces (mapping bilinear_mu): {body id: [fx, fy, mz]}, added to
        # the C++ forces before damping, so the damping sees the total force as in PFC/rocklab
        extra = _HOOKS['extra']() if 'extra' in _HOOKS else {}
        for (i, s), (f, tq) in zip(dyn, ft):
            ex = extra.get(i)
            f0, f1, t2 = (f[0], f[1], tq[2]) if ex is None else (f[0] + ex[0], f[1] + ex[1], tq[2] + ex[2])
            v = s.vel
            fx = -alpha * abs(f0) if v[0] > 0 else (alpha * abs(f0) if v[0] < 0 else 0.0)
            fy = -alpha * abs(f1) if v[1] > 0 else (alpha * abs(f1) if v[1] < 0 else 0.0)
            w = s.angVel[2]
            mz = -alpha * abs(t2) if w > 0 else (alpha * abs(t2) if w < 0 else 0.0)
            if ex is not None:
                fx, fy, mz = fx + ex[0], fy + ex[1], mz + ex[2]
            F.addF(i, Vector3(fx, fy, 0.0))
            F.addT(i, Vector3(0.0, 0.0, mz))
    _HOOKS['damp'] = damp
    return 0.0, [PyRunner(iterPeriod=1, initRun=True, command='_HOOKS["damp"]()')]


def columns(rows, keys):
    return {k: [row[k] for row in rows] for k in keys}


# ------------------------------------------------------------------------------- two particles
def run_two_particle(spec):
    x, y, r = read_particles(spec)
    if len(x) != 2:
        raise InputError('two_particle needs exactly 2 particles')
    rho = float(spec.get('density_kg_m3', 2650.0))
    t = float(spec.get('thickness_m', 1.0))
    dt = float(req(spec, 'dt_s'))
    bond = req(spec, 'bond')
    kn = float(req(bond, 'kn_bond_N_m', 'bond'))
    ks = float(req(bond, 'ks_bond_N_m', 'bond'))
    kr = float(req(bond, 'kr_bond_Nm_rad', 'bond'))
    Tc = float(req(bond, 'tensile_capacity_N', 'bond'))
    Sc = float(req(bond, 'shear_capacity_N', 'bond'))
    phi = math.radians(float(bond.get('friction_angle_deg', 0.0)))
    load = req(spec, 'loading')
    mode = req(load, 'mode', 'loading')
    if mode not in ('tension', 'shear', 'shear_compression', 'bending'):
        raise InputError('loading.mode %r' % mode)
    steps = int(req(load, 'steps', 'loading'))
    every = max(1, int(load.get('sample_every', 1)))

    O.reset()
    O.dt = dt
    mat = O.materials.append(CohFrictMat(young=1e9, poisson=0.5, frictionAngle=phi, density=rho,
                                         isCohesive=True, momentRotationLaw=True, fragile=True,
                                         normalCohesion=BIG, shearCohesion=BIG, etaRoll=-1, etaTwist=-1))
    ids = [add_disk(x[k], y[k], r[k], mat, rho, t, blocked='xyzXYZ') for k in range(2)]
    d0vec = np.array([x[1] - x[0], y[1] - y[0]])
    d0 = float(np.linalg.norm(d0vec))
    n0 = d0vec / d0
    t0 = np.array([-n0[1], n0[0]])
    gap0 = d0 - r[0] - r[1]
    fdet = 1.0 + max(0.0, gap0) / (r[0] + r[1]) * 1.01 + 1e-9
    ig = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=fdet, avoidGranularRatcheting=agr_flag(spec))
    ip = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, setCohesionOnNewContacts=True)
    law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True, always_use_moment_law=False)
    O.engines = [ForceResetter(),
                 InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=fdet)]),
                 InteractionLoop([ig], [ip], [law]),
                 PyRunner(iterPeriod=1, initRun=True, command='_HOOKS["tp"]()'),
                 NewtonIntegrator(damping=float(spec.get('damping', 0.0)))]
    utils.createInteraction(ids[0], ids[1])
    ip.setCohesionOnNewContacts = False
    I = O.interactions[ids[0], ids[1]]
    ph = I.phys
    if ph.cohesionBroken:
        raise RuntimeError('bond was not made cohesive at creation')
    ph.kn, ph.ks, ph.kr, ph.ktw = kn, ks, kr, 0.0
    ph.normalAdhesion, ph.shearAdhesion = Tc, Sc
    ph.tangensOfFrictionAngle = math.tan(phi)
    ph.unp = I.geom.penetrationDepth          # stress-free bond whatever the initial overlap/gap
    ph.unpMax = -1.0
    ph.fragile = True
    ph.momentRotationLaw = True
    unp = ph.unp

    # kinematics
    R1, R2 = float(r[0]), float(r[1])
    zero = [0.0, 0.0]
    phases = []
    if mode == 'tension':
        v = float(req(load, 'velocity_m_s', 'loading'))
        phases.append(('main', steps, [zero, list(v * n0)], [0.0, 0.0]))
    elif mode == 'shear':
        v = float(req(load, 'velocity_m_s', 'loading'))
        phases.append(('main', steps, [zero, list(v * t0)], [0.0, 0.0]))
    elif mode == 'shear_compression':
        v = float(req(load, 'velocity_m_s', 'loading'))
        vp = float(req(load, 'preload_velocity_m_s', 'loading'))
        if 'preload_steps' in load:
            npre = int(load['preload_steps'])
        else:
            npre = int(math.ceil(float(req(load, 'preload_N', 'loading')) / (kn * abs(vp) * dt)))
        phases.append(('preload', npre, [zero, list(-abs(vp) * n0)], [0.0, 0.0]))
        phases.append(('main', steps, [zero, list(v * t0)], [0.0, 0.0]))
    else:
        w = float(req(load, 'angular_velocity_rad_s', 'loading'))
        phases.append(('main', steps, [zero, zero], [-w * R2 / (R1 + R2), w * R1 / (R1 + R2)]))
    if 'velocities_m_s' in load or 'angular_velocities_rad_s' in load:
        name, nst, vv, ww = phases[-1]
        vv = load.get('velocities_m_s', vv)
        ww = load.get('angular_velocities_rad_s', ww)
        phases[-1] = (name, nst, vv, ww)

    b1, b2 = O.bodies[ids[0]], O.bodies[ids[1]]
    th10, th20 = zangle(b1), zangle(b2)
    rows = []
    st = {'intact': True, 'break_step': None, 'break_mode': None, 'last_intact': None,
          'trial_at_break': None, 'phase': None, 'erased_step': None, 'sample': every}

    def hook():
        it = O.iter
        p1 = np.array([b1.state.pos[0], b1.state.pos[1]])
        p2 = np.array([b2.state.pos[0], b2.state.pos[1]])
        dv = p2 - p1
        dist = float(np.linalg.norm(dv))
        n = dv / dist
        tt = np.array([-n[1], n[0]])
        rel = dv - d0vec
        exists = O.interactions.has(ids[0], ids[1]) and O.interactions[ids[0], ids[1]].isReal
        N = S = M = 0.0
        cohesive = False
        if exists:
            I2 = O.interactions[ids[0], ids[1]]
            p = I2.phys
            g = I2.geom
            Fn_c = p.normalForce.dot(g.normal)             # YADE: compression > 0
            N = -Fn_c
            S = p.shearForce[0] * tt[0] + p.shearForce[1] * tt[1]   # shearForce acts on body 2
            M = p.moment_bending[2] if (p.momentRotationLaw and not p.cohesionBroken) else 0.0
            cohesive = not p.cohesionBroken
        f2 = O.forces.f(ids[1])
        tq2 = O.forces.t(ids[1])
        row = {'step': it, 'time_s': it * O.dt, 'phase': st['phase'], 'dn_m': dist - d0,
               'ds_m': float(rel.dot(t0)), 'theta_rad': (zangle(b2) - th20) - (zangle(b1) - th10),
               'N_N': N, 'S_N': S, 'M_Nm': M, 'Fx2_N': f2[0], 'Fy2_N': f2[1], 'Tz2_Nm': tq2[2],
               'intact': 1 if (exists and cohesive) else 0}
        if st['intact'] and not (exists and cohesive):
            st['intact'] = False
            st['break_step'] = it
            un = R1 + R2 - dist
            Ntrial = kn * (unp - un)      # tension + ; same geometry as this step's force law
            st['break_mode'] = 'tension' if (not exists and Ntrial > Tc) else 'shear'
            st['trial_at_break'] = {'N_trial_N': Ntrial, 'erased': not exists}
            rows.append(row)              # always keep the break step
        elif st['intact']:
            st['last_intact'] = row
            if it % every == 0:
                rows.append(row)
        elif it % every == 0:
            rows.append(row)
        if not exists and st['erased_step'] is None:
            st['erased_step'] = it
    _HOOKS['tp'] = hook

    t_start = time.time()
    for name, nst, vv, ww in phases:
        st['phase'] = name
        b1.state.vel = Vector3(float(vv[0][0]), float(vv[0][1]), 0)
        b2.state.vel = Vector3(float(vv[1][0]), float(vv[1][1]), 0)
        b1.state.angVel = Vector3(0, 0, float(ww[0]))
        b2.state.angVel = Vector3(0, 0, float(ww[1]))
        O.run(nst, True)
    wall = time.time() - t_start

    intact_rows = [rw for rw in rows if rw['intact']] + ([st['last_intact']] if st['last_intact'] else [])
    peak = {'N_tension_max_N': max([rw['N_N'] for rw in intact_rows] + [0.0]),
            'N_compression_max_N': max([-rw['N_N'] for rw in intact_rows] + [0.0]),
            'S_abs_max_N': max([abs(rw['S_N']) for rw in intact_rows] + [0.0]),
            'M_abs_max_Nm': max([abs(rw['M_Nm']) for rw in intact_rows] + [0.0])}
    li = st['last_intact']
    summary = {'mode': mode, 'broke': st['break_step'] is not None, 'break_step': st['break_step'],
               'break_time_s': None if st['break_step'] is None else st['break_step'] * dt,
               'break_mode': st['break_mode'], 'interaction_erased_step': st['erased_step'],
               'last_intact': li, 'trial_at_break': st['trial_at_break'], 'peak': peak,
               'phase_steps': {nm: ns for nm, ns, _, _ in phases}}
    # closed-form checks (bond_only mapping)
    chk = {}
    main = [rw for rw in rows if rw['phase'] == 'main' and rw['intact']]
    if mode == 'tension' and len(main) > 2:
        a, _ = np.polyfit([rw['dn_m'] for rw in main], [rw['N_N'] for rw in main], 1)
        chk['axial_stiffness_N_m'] = {'yade': a, 'expected': kn, 'ratio': a / kn}
        if li:
            chk['tensile_failure_load_N'] = {'yade_last_intact': li['N_N'], 'expected': Tc,
                                             'ratio': li['N_N'] / Tc,
                                             'resolution_kn_v_dt_N': kn * abs(float(load['velocity_m_s'])) * dt}
    if mode in ('shear', 'shear_compression') and li:
        a, _ = np.polyfit([rw['ds_m'] for rw in main], [rw['S_N'] for rw in main], 1) if len(main) > 2 else (float('nan'), 0)
        chk['shear_stiffness_N_m'] = {'yade': -a, 'expected': ks, 'ratio': -a / ks}
        Fc = -li['N_N']                  # compression > 0
        exp = Sc + Fc * math.tan(phi)
        chk['shear_failure_load_N'] = {'yade_last_intact_abs_S': abs(li['S_N']), 'N_at_break_N': li['N_N'],
                                       'expected_Sc_plus_Fn_tanphi': exp, 'ratio': abs(li['S_N']) / exp,
                                       'expected_no_normal_term': Sc,
                                       'resolution_ks_v_dt_N': ks * abs(float(load['velocity_m_s'])) * dt}
        post = [rw for rw in rows if not rw['intact'] and rw['step'] > (st['break_step'] or 0)]
        if post:
            chk['post_break_last'] = {'S_abs_N': abs(post[-1]['S_N']), 'N_N': post[-1]['N_N'],
                                      'expected_frictional_abs_S': max(0.0, -post[-1]['N_N']) * math.tan(phi)}
    if mode == 'bending' and len(main) > 2:
        a, _ = np.polyfit([rw['theta_rad'] for rw in main], [rw['M_Nm'] for rw in main], 1)
        chk['bending_stiffness_Nm_rad'] = {'yade': -a, 'expected': kr, 'ratio': -a / kr}
        if 'bond_radius_m' in bond:      # PBM pure-bending capacity (beta = 1): M_c = Tc * Rb / 3
            Mc = Tc * float(bond['bond_radius_m']) / 3.0
            over = [rw for rw in main if abs(rw['M_Nm']) >= Mc]
            chk['pbm_bending_capacity_beta1_Nm'] = Mc
            chk['max_M_over_pbm_capacity'] = peak['M_abs_max_Nm'] / Mc
            chk['first_sample_step_beyond_pbm_capacity'] = over[0]['step'] if over else None
        chk['note'] = ('YADE 2023.02a CohFrict bonds never break by moment; PBM bending capacity '
                       '(2/3) Rb^2 sigma_c / beta is NOT checked by YADE')
    summary['checks'] = chk
    hist_keys = ['step', 'time_s', 'phase', 'dn_m', 'ds_m', 'theta_rad', 'N_N', 'S_N', 'M_Nm',
                 'Fx2_N', 'Fy2_N', 'Tz2_Nm', 'intact']
    notes = ['bond_only mapping: CohFrict one-spring bond, kn/ks/kr/adhesions overridden per interaction, '
             'unp = initial penetration (stress-free), unpMax = -1',
             'shear force update is incremental with the rotating contact frame; particle 2 translates '
             'along the initial tangent t0 so the centre distance grows by ~ds^2/(2 d0) (second-order '
             'opening, visible in N_N during shear)',
             'YADE bonds never break in bending (2023.02a): no moment-driven failure']
    return {'summary': summary, 'history': columns(rows, hist_keys), 'notes': notes, 'wallclock_s': wall}


# ------------------------------------------------------------------------------ walls & servo
def make_walls(xl, xr, yb, yt, wmat, with_lateral=True):
    ids = {}
    ids['bottom'] = O.bodies.append(utils.wall((0, yb, 0), axis=1, sense=1, material=wmat))
    ids['top'] = O.bodies.append(utils.wall((0, yt, 0), axis=1, sense=-1, material=wmat))
    if with_lateral:
        ids['left'] = O.bodies.append(utils.wall((xl, 0, 0), axis=0, sense=1, material=wmat))
        ids['right'] = O.bodies.append(utils.wall((xr, 0, 0), axis=0, sense=-1, material=wmat))
    return ids


# axis, sign of outward normal
WALL_AX = {'bottom': (1, -1.0), 'top': (1, 1.0), 'left': (0, -1.0), 'right': (0, 1.0)}


def wall_pos(ids, name):
    ax, _ = WALL_AX[name]
    return O.bodies[ids[name]].state.pos[ax]


def wall_stress(ids, name, t, W, H):
    ax, sgn = WALL_AX[name]
    f = O.forces.f(ids[name])[ax] * sgn          # outward component of the force ON the wall
    L = W if ax == 1 else H
    return f / (L * t), f


def n_wall_contacts(wid):
    return sum(1 for i in O.interactions.withBody(wid) if i.isReal and i.geom.penetrationDepth > 0)


def servo_step(ids, names, target, t, kw, alpha, vmax, dt):
    W = wall_pos(ids, 'right') - wall_pos(ids, 'left')
    H = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
    for nm in names:
        ax, sgn = WALL_AX[nm]
        L = W if ax == 1 else H
        _, f = wall_stress(ids, nm, t, W, H)
        nc = max(1, n_wall_contacts(ids[nm]))
        vout = alpha * (f - target * L * t) / (kw * nc * dt)
        vout = max(-vmax, min(vmax, vout))
        v = Vector3(0, 0, 0)
        v[ax] = sgn * vout
        O.bodies[ids[nm]].state.vel = v


def contact_stats(npart, walls_set):
    npp = nsl = nw = 0
    for i in O.interactions:
        if not i.isReal or i.geom.penetrationDepth <= 0:
            continue
        if i.id1 in walls_set or i.id2 in walls_set:
            nw += 1
            continue
        npp += 1
        p = i.phys
        fn = p.normalForce.norm()
        if fn > 0 and p.shearForce.norm() >= (1 - 1e-9) * fn * p.tangensOfFrictionAngle:
            nsl += 1
    return npp, (2.0 * npp / npart if npart else 0.0), (nsl / npp if npp else 0.0), nw


# ------------------------------------------------------------------------ assembly compression
def run_assembly(spec):
    x, y, r, n, rho, t, dt, alpha_d = read_dynamics(spec)
    c = req(spec, 'contact')
    rule = c.get('stiffness_rule', 'constant')
    if rule not in ('constant', 'pfc_deformability'):
        raise InputError('contact.stiffness_rule must be constant|pfc_deformability')
    MU = float(c.get('friction', 0.0))
    if rule == 'constant':
        KN, KS = float(req(c, 'kn_N_m', 'contact')), float(req(c, 'ks_N_m', 'contact'))
    else:   # rocklab / PFC deformability method: kn = 2 t E min(R1,R2)/(R1+R2), ks = kn/kratio
        EC = float(req(c, 'emod_Pa', 'contact'))
        KR = float(req(c, 'kratio', 'contact'))
        KN = EC * float(spec.get('thickness_m', 1.0))    # equal-radius value (only a default)
        KS = KN / KR
    wl = spec.get('walls', {})
    KW = float(wl.get('kn_N_m', KN))
    KWS = float(wl.get('ks_N_m', KW * KS / KN))
    MUW = float(wl.get('friction', 0.0))
    xl = float(wl.get('x_left_m', np.min(x - r)))
    xr = float(wl.get('x_right_m', np.max(x + r)))
    yb = float(wl.get('y_bottom_m', np.min(y - r)))
    yt = float(wl.get('y_top_m', np.max(y + r)))
    load = req(spec, 'loading')
    mode = req(load, 'mode', 'loading')
    if mode not in ('confined', 'biaxial'):
        raise InputError('loading.mode must be confined|biaxial')
    steps = int(req(load, 'steps', 'loading'))
    every = max(1, int(load.get('sample_every', 100)))
    vtop = float(load.get('top_velocity_m_s', 0.0))
    vbot = float(load.get('bottom_velocity_m_s', 0.0))
    s_alpha = float(load.get('servo_alpha', 0.5))
    s_vmax = float(load.get('servo_max_velocity_m_s', 1.0))
    s_every = max(1, int(load.get('servo_every', 1)))
    sig_c = float(load.get('confining_stress_Pa', 0.0))
    if mode == 'biaxial' and sig_c <= 0:
        raise InputError('biaxial needs confining_stress_Pa > 0')

    O.reset()
    O.dt = dt
    wm = O.materials.append(FrictMat(young=1.0, poisson=1.0, frictionAngle=math.atan(MUW), density=0.0))
    if rule == 'constant':
        pm = O.materials.append(FrictMat(young=1.0, poisson=1.0, frictionAngle=math.atan(MU), density=rho))
        pids = [add_disk(x[k], y[k], r[k], pm, rho, t) for k in range(n)]
        m_kn, m_ks = [(pm, pm, KN), (pm, wm, KW)], [(pm, pm, KS), (pm, wm, KWS)]
        m_fa = [(pm, pm, math.atan(MU)), (pm, wm, math.atan(MUW))]
    else:
        # one material per distinct radius; MatchMaker holds the exact per-pair value of every
        # radius pair (YADE looks the pair up once, when the interaction's phys is created)
        radii = sorted(set(float(v) for v in r))
        mid = {rr: O.materials.append(FrictMat(young=1.0, poisson=1.0, frictionAngle=math.atan(MU), density=rho))
               for rr in radii}
        pids = [add_disk(x[k], y[k], r[k], mid[float(r[k])], rho, t) for k in range(n)]
        m_kn, m_ks, m_fa = [], [], []
        for a_i, ra in enumerate(radii):
            for rb in radii[a_i:]:
                kn_ab = 2.0 * t * EC * min(ra, rb) / (ra + rb)
                m_kn.append((mid[ra], mid[rb], kn_ab))
                m_ks.append((mid[ra], mid[rb], kn_ab / KR))
            m_kn.append((mid[ra], wm, KW))
            m_ks.append((mid[ra], wm, KWS))
            m_fa.append((mid[ra], wm, math.atan(MUW)))
    ids = make_walls(xl, xr, yb, yt, wm)
    wset = set(ids.values())
    ip = Ip2_FrictMat_FrictMat_FrictPhys(
        kn=MatchMaker(matches=m_kn, algo='val', val=KN),
        ks=MatchMaker(matches=m_ks, algo='val', val=KS),
        frictAngle=MatchMaker(matches=m_fa, algo='val', val=math.atan(MU)))
    st = {'servo': [], 'target': 0.0, 'phase': 'none', 'W0': xr - xl, 'H0': yt - yb,
          'alpha': s_alpha, 'vmax': s_vmax}
    rows = []

    def servo():
        if st['servo'] and O.iter % s_every == 0:
            servo_step(ids, st['servo'], st['target'], t, KW, st['alpha'], st['vmax'], dt * s_every)

    def sample():
        if st['phase'] != 'loading' or O.iter % every:
            return
        W = wall_pos(ids, 'right') - wall_pos(ids, 'left')
        H = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
        s = {nm: wall_stress(ids, nm, t, W, H)[0] for nm in ids}
        npp, cn, slf, nw = contact_stats(n, wset)
        W0, H0 = st['W0'], st['H0']
        rows.append({'step': O.iter - st['iter0'], 'time_s': (O.iter - st['iter0']) * dt,
                     'eps_a': (H0 - H) / H0, 'eps_l': (W0 - W) / W0, 'eps_v': 1 - W * H / (W0 * H0),
                     'sig_yy_Pa': 0.5 * (s['top'] + s['bottom']), 'sig_top_Pa': s['top'], 'sig_bot_Pa': s['bottom'],
                     'sig_xx_Pa': 0.5 * (s['left'] + s['right']), 'sig_left_Pa': s['left'], 'sig_right_Pa': s['right'],
                     'q_Pa': 0.5 * (s['top'] + s['bottom'] - s['left'] - s['right']), 'W_m': W, 'H_m': H,
                     'n_contacts_pp': npp, 'coordination': cn, 'sliding_fraction': slf, 'n_wall_contacts': nw,
                     'unbalanced': utils.unbalancedForce(), 'kinetic_J': utils.kineticEnergy()})
    _HOOKS['servo'] = servo
    _HOOKS['sample'] = sample
    O.engines = [ForceResetter(),
                 InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=agr_flag(spec)),
                                  Ig2_Wall_Sphere_ScGeom()], [ip],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 PyRunner(iterPeriod=1, initRun=True, command='_HOOKS["sample"](); _HOOKS["servo"]()')]
    alpha_d, extra = damping_setup(spec, pids, 0.7)
    O.engines = O.engines + extra + [NewtonIntegrator(damping=alpha_d)]
    t_start = time.time()
    cons = spec.get('consolidation')
    cons_out = None
    if cons:
        st['servo'] = ['left', 'right', 'bottom', 'top']
        st['target'] = float(req(cons, 'stress_Pa', 'consolidation'))
        st['phase'] = 'consolidation'
        st['alpha'] = float(cons.get('servo_alpha', s_alpha))
        st['vmax'] = float(cons.get('servo_max_velocity_m_s', s_vmax))
        O.run(int(req(cons, 'steps', 'consolidation')), True)
        W = wall_pos(ids, 'right') - wall_pos(ids, 'left')
        H = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
        cons_out = {nm: wall_stress(ids, nm, t, W, H)[0] for nm in ids}
        cons_out.update({'W_m': W, 'H_m': H, 'steps': O.iter, 'unbalanced': utils.unbalancedForce()})
        for nm in ids:
            O.bodies[ids[nm]].state.vel = Vector3(0, 0, 0)
    # loading
    st['W0'] = wall_pos(ids, 'right') - wall_pos(ids, 'left')
    st['H0'] = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
    st['iter0'] = O.iter
    st['phase'] = 'loading'
    st['alpha'], st['vmax'] = s_alpha, s_vmax
    if mode == 'biaxial':
        st['servo'], st['target'] = ['left', 'right'], sig_c
    else:
        st['servo'] = []
        for nm in ('left', 'right'):
            O.bodies[ids[nm]].state.vel = Vector3(0, 0, 0)
    O.bodies[ids['top']].state.vel = Vector3(0, vtop, 0)
    O.bodies[ids['bottom']].state.vel = Vector3(0, vbot, 0)
    O.run(steps + 1, True)
    wall = time.time() - t_start
    keys = list(rows[0].keys()) if rows else []
    summary = {'mode': mode, 'n_particles': n, 'W0_m': st['W0'], 'H0_m': st['H0'], 'consolidation': cons_out}
    if rows:
        q = [rw['q_Pa'] for rw in rows]
        k = int(np.argmax(q))
        summary.update({'q_peak_Pa': q[k], 'eps_a_at_peak': rows[k]['eps_a'],
                        'final': rows[-1]})
        if mode == 'biaxial':
            s1, s3 = rows[k]['sig_yy_Pa'], rows[k]['sig_xx_Pa']
            if s1 > 0 and s3 > 0:
                summary['peak_friction_angle_deg'] = math.degrees(math.asin((s1 - s3) / (s1 + s3)))
        ea = [rw['eps_a'] for rw in rows]
        if mode == 'confined':
            sl, _ = linfit(ea, [rw['sig_yy_Pa'] for rw in rows], 0.25, 1.0)
            summary['constrained_modulus_fit_Pa'] = sl
    notes = ['walls are infinite YADE Walls (planes); stresses = wall force / (current wall distance * t)',
             ('radius-independent kn, ks via MatchMaker(algo=val)' if rule == 'constant' else
              'rocklab/PFC deformability stiffness kn = 2 t E min(R1,R2)/(R1+R2), ks = kn/kratio, exact per '
              'radius pair via one material per distinct radius and MatchMaker') + '; friction via frictAngle MatchMaker',
             'servo: PFC formula per wall, Nc = wall contacts with overlap > 0 (min 1), executed in a '
             'PyRunner after the force computation, velocity used by the next position update']
    return {'summary': summary, 'history': columns(rows, keys), 'notes': notes, 'wallclock_s': wall}


# ------------------------------------------------------------------------------ bonded elastic
def run_bonded(spec):
    x, y, r, n, rho, t, dt, alpha_d = read_dynamics(spec)
    mapping = spec.get('mapping', 'bond_only')
    if mapping not in ('bond_only', 'bilinear', 'bilinear_stick', 'bilinear_mu', 'symmetric'):
        raise InputError('mapping must be bond_only|bilinear|bilinear_stick|bilinear_mu|symmetric')
    if mapping == 'bilinear_mu' and spec.get('damping_mode', 'yade') != 'pfc' and float(spec.get('damping', 0.7)) != 0.0:
        raise InputError('mapping bilinear_mu needs damping_mode "pfc" (its forces enter the damping hook)')
    B = req(spec, 'bonds')
    bi = [int(v) for v in req(B, 'i', 'bonds')]
    bj = [int(v) for v in req(B, 'j', 'bonds')]
    nb = len(bi)
    if len(bj) != nb or nb == 0:
        raise InputError('bonds.i/j must be equal-length non-empty')
    P = {k: per_item(B[k], nb, 'bonds.' + k) for k in ('kn_bond_N_m', 'ks_bond_N_m', 'kr_bond_Nm_rad') if k in B}
    for k in ('kn_bond_N_m', 'ks_bond_N_m', 'kr_bond_Nm_rad'):
        if k not in P:
            raise InputError('bonds.%s missing' % k)
    P['Tc'] = per_item(B.get('tensile_capacity_N', BIG), nb, 'bonds.tensile_capacity_N')
    P['Sc'] = per_item(B.get('shear_capacity_N', BIG), nb, 'bonds.shear_capacity_N')
    P['phi'] = [math.radians(v) for v in per_item(B.get('friction_angle_deg', 0.0), nb, 'bonds.friction_angle_deg')]
    if mapping != 'bond_only':
        P['knl'] = per_item(req(B, 'kn_lin_N_m', 'bonds'), nb, 'bonds.kn_lin_N_m')
        P['ksl'] = per_item(req(B, 'ks_lin_N_m', 'bonds'), nb, 'bonds.ks_lin_N_m')
    c = req(spec, 'contact')
    KN, KS, MU = float(req(c, 'kn_N_m', 'contact')), float(req(c, 'ks_N_m', 'contact')), float(c.get('friction', 0.0))
    wl = spec.get('walls', {})
    KW = float(wl.get('kn_N_m', KN))
    KWS = float(wl.get('ks_N_m', KW / 2.5))
    MUW = float(wl.get('friction', 0.0))
    yb = float(wl.get('y_bottom_m', np.min(y - r)))
    yt = float(wl.get('y_top_m', np.max(y + r)))
    Wspec = float(spec.get('specimen_width_m', np.max(x + r) - np.min(x - r)))
    load = req(spec, 'loading')
    steps = int(req(load, 'steps', 'loading'))
    every = max(1, int(load.get('sample_every', 100)))
    relax = int(load.get('relax_steps', 0))
    vtop = float(load.get('top_velocity_m_s', 0.0))
    vbot = float(load.get('bottom_velocity_m_s', 0.0))
    lo, hi = spec.get('fit_range', [0.25, 1.0])
    rmean = float(np.mean(r))
    g = spec.get('gauges', {})

    def gauge(key, sel):
        return [int(v) for v in g[key]] if key in g else [int(k) for k in np.nonzero(sel)[0]]
    gl = gauge('left_ids', x - r < np.min(x - r) + 1.5 * rmean)
    gr = gauge('right_ids', x + r > np.max(x + r) - 1.5 * rmean)
    gb = gauge('bottom_ids', y - r < np.min(y - r) + 1.5 * rmean)
    gt = gauge('top_ids', y + r > np.max(y + r) - 1.5 * rmean)

    O.reset()
    O.dt = dt
    # one material per particle: young_i = KN / R_i, poisson = KS/KN  =>  kn = KN, ks = KS for EVERY
    # new (unbonded) pair, independent of radii (YADE: kn = 2 E1R1 E2R2 / (E1R1 + E2R2)).
    mats = {}
    pids = []
    for k in range(n):
        key = float(r[k])
        if key not in mats:
            mats[key] = O.materials.append(CohFrictMat(young=KN / key, poisson=KS / KN, frictionAngle=math.atan(MU),
                                                       density=rho, isCohesive=True, momentRotationLaw=True,
                                                       fragile=True, normalCohesion=BIG, shearCohesion=BIG,
                                                       alphaKr=0.0, alphaKtw=0.0, etaRoll=-1, etaTwist=-1))
        pids.append(add_disk(x[k], y[k], r[k], mats[key], rho, t))
    wm = O.materials.append(FrictMat(young=1.0, poisson=1.0, frictionAngle=math.atan(MUW), density=0.0))
    ids = make_walls(0, 0, yb, yt, wm, with_lateral=False)
    # largest gap among listed bonds -> detection factors for bond creation
    gaps = [math.hypot(x[a] - x[b], y[a] - y[b]) - r[a] - r[b] for a, b in zip(bi, bj)]
    fdet = 1.0 + max(0.0, max(gaps)) / (2 * float(np.min(r))) * 1.01 + 1e-9
    ig = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=fdet, avoidGranularRatcheting=agr_flag(spec))
    bo = Bo1_Sphere_Aabb(aabbEnlargeFactor=fdet)
    ip = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, setCohesionOnNewContacts=True)
    ipw = Ip2_FrictMat_FrictMat_FrictPhys(kn=MatchMaker(algo='val', val=KW), ks=MatchMaker(algo='val', val=KWS),
                                          frictAngle=MatchMaker(algo='val', val=math.atan(MUW)))
    law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True, always_use_moment_law=False)
    O.engines = [ForceResetter(),
                 InsertionSortCollider([bo, Bo1_Wall_Aabb()]),
                 PyRunner(iterPeriod=1, initRun=True, command='_HOOKS["pre"]()'),
                 InteractionLoop([ig, Ig2_Wall_Sphere_ScGeom()], [ip, ipw],
                                 [law, Law2_ScGeom_FrictPhys_CundallStrack()]),
                 PyRunner(iterPeriod=1, initRun=True, command='_HOOKS["sample"]()')]
    alpha_d, extra = damping_setup(spec, pids, 0.7)
    O.engines = O.engines + extra + [NewtonIntegrator(damping=alpha_d)]
    PH, GE, U0 = [], [], []
    u0_in = per_item(B['u0_m'], nb, 'bonds.u0_m') if 'u0_m' in B else None
    u0_dev = 0.0
    for k in range(nb):
        I = utils.createInteraction(pids[bi[k]], pids[bj[k]])
        I = O.interactions[pids[bi[k]], pids[bj[k]]]
        ph, ge = I.phys, I.geom
        if ph.cohesionBroken:
            raise RuntimeError('bond %d not cohesive at creation' % k)
        u = ge.penetrationDepth
        u0 = u0_in[k] if u0_in else u
        u0_dev = max(u0_dev, abs(u0 - u))
        knb, ksb = P['kn_bond_N_m'][k], P['ks_bond_N_m'][k]
        ph.kr, ph.ktw = P['kr_bond_Nm_rad'][k], 0.0
        ph.normalAdhesion, ph.shearAdhesion = P['Tc'][k], P['Sc'][k]
        ph.tangensOfFrictionAngle = math.tan(P['phi'][k])
        ph.unpMax = -1.0
        ph.fragile = True
        ph.momentRotationLaw = True
        if mapping == 'bond_only':
            ph.kn, ph.ks, ph.unp = knb, ksb, u0
        elif mapping == 'symmetric':
            ph.kn, ph.ks = P['knl'][k] + knb, P['ksl'][k] + ksb
            ph.unp = u0 * knb / ph.kn          # keeps the locked-in kn_lin*u0 (F = kn_lin u + knb (u - u0))
        else:   # bilinear(_stick): kn/unp set per step by the 'pre' hook; initial values here
            ph.ks = ksb + (P['ksl'][k] if mapping == 'bilinear_stick' and u > 0 else 0.0)
            if u > 0:
                ph.kn = P['knl'][k] + knb
                ph.unp = knb * u0 / ph.kn
            else:
                ph.kn, ph.unp = knb, u0
        PH.append(ph)
        GE.append(ge)
        U0.append(u0)
    ip.setCohesionOnNewContacts = False
    ig.interactionDetectionFactor = 1.0
    bo.aabbEnlargeFactor = 1.0
    st = {'phase': 'relax', 'iter0': 0, 'broken': set(), 'opened': set()}
    U_START = [GE[k].penetrationDepth for k in range(nb)]

    knl, ksl = P.get('knl'), P.get('ksl')
    knbl = P['kn_bond_N_m']

    def pre():
        if mapping not in ('bilinear', 'bilinear_stick', 'bilinear_mu'):
            return
        for k in range(nb):
            ph = PH[k]
            if ph.cohesionBroken:
                if k not in st['broken']:   # PFC: after failure only the linear part remains
                    st['broken'].add(k)
                    ph.kn, ph.ks, ph.unp, ph.kr = knl[k], ksl[k], 0.0, 0.0
                continue
            u = GE[k].penetrationDepth
            if mapping == 'bilinear_stick' and U_START[k] > 0 and u <= 0:
                st['opened'].add(k)   # the linear shear spring stays: counted, reported
            if u > 0:
                kk = knl[k] + knbl[k]
                ph.kn = kk
                ph.unp = knbl[k] * U0[k] / kk
            else:
                ph.kn = knbl[k]
                ph.unp = U0[k]

    if mapping == 'bilinear_mu':
        # the PBM's linear shear part in parallel with the bond (rocklab/PFC linear law): per pair,
        # F_s <- F_s - ks_lin (v_s dt) with v_s = t.(v_j - v_i) - (l_i w_i + l_j w_j), l = R - u/2,
        # t = (-n_y, n_x), n from i to j; |F_s| <= mu kn_lin u, cleared while u <= 0; on j: F_s t
        # and moment -l_j F_s, on i: -F_s t and -l_i F_s. Bond shear stays in the CohFrict spring.
        FS = [0.0] * nb
        BI = [O.bodies[pids[bi[k]]] for k in range(nb)]
        BJ = [O.bodies[pids[bj[k]]] for k in range(nb)]
        RI = [float(r[bi[k]]) for k in range(nb)]
        RJ = [float(r[bj[k]]) for k in range(nb)]
        KNL, KSL = list(knl), list(ksl)
        slip_now = {'n': 0, 'max': 0}

        def extra():
            out = {}
            nslip = 0
            for k in range(nb):
                si, sj = BI[k].state, BJ[k].state
                pi, pj = si.pos, sj.pos
                dx, dy = pj[0] - pi[0], pj[1] - pi[1]
                d = math.sqrt(dx * dx + dy * dy)
                u = RI[k] + RJ[k] - d
                if u <= 0.0:
                    FS[k] = 0.0
                    continue
                nx, ny = dx / d, dy / d
                li, lj = RI[k] - 0.5 * u, RJ[k] - 0.5 * u
                vi, vj = si.vel, sj.vel
                vs = -(vj[0] - vi[0]) * ny + (vj[1] - vi[1]) * nx - (li * si.angVel[2] + lj * sj.angVel[2])
                fs = FS[k] - KSL[k] * vs * dt
                cap = MU * KNL[k] * u
                if abs(fs) > cap:
                    fs = math.copysign(cap, fs)
                    nslip += 1
                FS[k] = fs
                if fs == 0.0:
                    continue
                a, b_ = out.setdefault(pids[bi[k]], [0.0, 0.0, 0.0]), out.setdefault(pids[bj[k]], [0.0, 0.0, 0.0])
                fx, fy = -fs * ny, fs * nx
                b_[0] += fx
                b_[1] += fy
                b_[2] -= lj * fs
                a[0] -= fx
                a[1] -= fy
                a[2] -= li * fs
            slip_now['n'] = nslip
            if st['phase'] == 'loading':
                slip_now['max'] = max(slip_now['max'], nslip)
            return out
        _HOOKS['extra'] = extra
    else:
        _HOOKS.pop('extra', None)

    b_l = [O.bodies[pids[k]] for k in gl]
    b_r = [O.bodies[pids[k]] for k in gr]
    b_b = [O.bodies[pids[k]] for k in gb]
    b_t = [O.bodies[pids[k]] for k in gt]

    def meanc(bs, ax):
        return sum(b.state.pos[ax] for b in bs) / len(bs)
    rows = []

    def sample():
        if st['phase'] != 'loading' or (O.iter - st['iter0']) % every:
            return
        H = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
        Wg = meanc(b_r, 0) - meanc(b_l, 0)
        Hg = meanc(b_t, 1) - meanc(b_b, 1)
        s_top = wall_stress(ids, 'top', t, Wspec, H)[0]
        s_bot = wall_stress(ids, 'bottom', t, Wspec, H)[0]
        nint = sum(1 for ph in PH if not ph.cohesionBroken)
        rows.append({'step': O.iter - st['iter0'], 'time_s': (O.iter - st['iter0']) * dt,
                     'eps_a': (st['H0'] - H) / st['H0'], 'eps_a_gauge': (st['Hg0'] - Hg) / st['Hg0'],
                     'eps_lat': (Wg - st['Wg0']) / st['Wg0'], 'sig_a_Pa': 0.5 * (s_top + s_bot),
                     'sig_top_Pa': s_top, 'sig_bot_Pa': s_bot, 'n_bonds_intact': nint,
                     'unbalanced': utils.unbalancedForce()})
    _HOOKS['pre'] = pre
    _HOOKS['sample'] = sample
    t_start = time.time()
    if relax > 0:
        O.run(relax, True)
    st['phase'] = 'loading'
    st['iter0'] = O.iter
    st['H0'] = wall_pos(ids, 'top') - wall_pos(ids, 'bottom')
    st['Hg0'] = meanc(b_t, 1) - meanc(b_b, 1)
    st['Wg0'] = meanc(b_r, 0) - meanc(b_l, 0)
    O.bodies[ids['top']].state.vel = Vector3(0, vtop, 0)
    O.bodies[ids['bottom']].state.vel = Vector3(0, vbot, 0)
    O.run(steps + 1, True)
    wall = time.time() - t_start
    ea = [rw['eps_a'] for rw in rows]
    eg = [rw['eps_a_gauge'] for rw in rows]
    sa = [rw['sig_a_Pa'] for rw in rows]
    el = [rw['eps_lat'] for rw in rows]
    E, _ = linfit(ea, sa, lo, hi)
    Eg, _ = linfit(eg, sa, lo, hi)
    nu_g, _ = linfit(eg, el, lo, hi)
    nu_p, _ = linfit(ea, el, lo, hi)
    # stiffness-based critical time step estimate (translational, sum of kn+ks of bonds per body)
    ksum = np.zeros(n)
    for k in range(nb):
        kk = PH[k].kn + PH[k].ks
        ksum[bi[k]] += kk
        ksum[bj[k]] += kk
    m = rho * math.pi * r ** 2 * t
    sel = ksum > 0
    dtc = float(np.min(np.sqrt(m[sel] / ksum[sel]))) if sel.any() else float('nan')
    fin = rows[-1] if rows else {}
    mism = (abs(fin['sig_top_Pa'] - fin['sig_bot_Pa']) / max(abs(fin['sig_a_Pa']), 1e-300)) if rows else None
    summary = {'mapping': mapping, 'n_particles': n, 'n_bonds': nb, 'E_Pa': E, 'E_gauge_Pa': Eg,
               'nu': nu_g, 'nu_platen': nu_p, 'fit_range': [lo, hi], 'specimen_width_m': Wspec,
               'H0_m': st['H0'], 'gauge_ids': {'left': gl, 'right': gr, 'bottom': gb, 'top': gt},
               'final': fin, 'top_bottom_mismatch_final': mism,
               'bonds_broken': nb - (fin.get('n_bonds_intact', nb) if rows else nb),
               'max_abs_u0_input_minus_geometry_m': u0_dev,
               'n_stick_pairs_opened': len(st['opened']),
               'max_linear_at_slip_loading': slip_now['max'] if mapping == 'bilinear_mu' else None,
               'dt_estimate_sqrt_m_over_sum_k_s': dtc, 'dt_s': dt}
    notes = ['bond_only: bonded contact = one CohFrict spring (kn_bond, ks_bond, kr_bond), stress-free at creation; '
             'engine counterpart: PBM with linear part OFF on bonded contacts',
             'bilinear: per-step PyRunner (before InteractionLoop, one-step lag) switches kn/unp so that '
             'Fn = kn_lin*max(u,0) + kn_bond*(u-u0); shear = bond only -> engine with linear mu = 0',
             'bilinear_stick: bilinear normal law, shear ks_bond + ks_lin (no slip) on pairs in overlap at '
             'bonding -> engine with a linear friction no contact reaches (n_stick_pairs_opened: pairs '
             'that opened during the run while keeping their linear shear spring)',
             'bilinear_mu: bilinear normal law; shear = bond spring (CohFrict) + the PBM linear shear '
             'spring with Coulomb slip mu = contact.friction, computed in Python per step and added '
             'before the PFC damping -> engine with linear mu > 0',
             'symmetric: kn_lin+kn_bond, ks_lin+ks_bond in one spring also in tension (upper bound, not PFC)',
             'YADE bond moments never break bonds; bond strengths are forces (tensile/shear_capacity_N)',
             'unbonded new contacts: kn = contact.kn_N_m exactly (per-particle young = kn/R trick), no moment']
    return {'summary': summary, 'history': columns(rows, list(rows[0].keys()) if rows else []),
            'notes': notes, 'wallclock_s': wall}


# ------------------------------------------------------------------------------------- main
def main(argv):
    args = [a for a in argv[1:]]
    if len(args) < 2:
        print('usage: yade -n -x yade_runner.py IN.json OUT.json')
        return 2
    fin, fout = args[0], args[1]
    out = {'ok': False, 'schema_version': SCHEMA_VERSION, 'input_file': os.path.abspath(fin)}
    code = 0
    try:
        with open(fin) as f:
            spec = json.load(f)
        out['case'] = spec.get('case')
        out['label'] = spec.get('label')
        try:
            out['yade_version'] = yade.config.version
        except Exception:
            out['yade_version'] = 'unknown'
        out['omp_threads'] = O.numThreads if hasattr(O, 'numThreads') else None
        runners = {'two_particle': run_two_particle, 'assembly_compression': run_assembly,
                   'bonded_elastic': run_bonded}
        if spec.get('case') not in runners:
            raise InputError('case must be one of %s' % sorted(runners))
        res = runners[spec['case']](spec)
        out.update(res)
        out['ok'] = True
    except InputError as e:
        out['error'] = 'input: %s' % e
        code = 2
    except Exception as e:
        import traceback
        out['error'] = '%s: %s' % (type(e).__name__, e)
        out['traceback'] = traceback.format_exc()
        code = 3
    with open(fout, 'w') as f:
        json.dump(out, f, indent=1, default=float)
    print('yade_runner: %s -> %s ok=%s%s' % (fin, fout, out['ok'], '' if out['ok'] else ' ' + out.get('error', '')))
    return code


if __name__ in ('__main__', 'builtins') or 'yade' in sys.modules:
    _rc = main(sys.argv)
    if _rc:
        sys.exit(_rc)
