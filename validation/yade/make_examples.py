"""Generate small example inputs for yade_runner.py (plain python3 + numpy, no YADE needed).

    python3 -m validation.yade.make_examples            # writes validation/yade/examples/*.json

Micro-parameters follow notes-pbm-and-yade.md (E* = Ebar* = 17.5 GPa, kappa = 2.5, lambda = 1,
t = 1 m, rho = 2950) mapped to contact-level PBM values exactly as rocklab would export them:
    Rb = lam*min(R1,R2), A = 2 Rb t, I = 2/3 Rb^3 t, knbar = Ebar/(R1+R2)
    kn_bond = knbar*A, ks_bond = kn_bond/kappa, kr_bond = knbar*I
    tensile_capacity = sigma_c*A, shear_capacity = c*A
    kn_lin = 2 t E* min(R1,R2)/(R1+R2), ks_lin = kn_lin/kappa       (deformability method)
Each file carries an "expected" block (closed forms) which the runner ignores.
"""
import json
import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, 'examples')
T = 1.0
RHO = 2950.0
EBAR = ESTAR = 17.5e9
KAPPA = 2.5
LAM = 1.0


def pbm(R1, R2, sigma_c=20e6, coh=40e6):
    Rb = LAM * min(R1, R2)
    A = 2 * Rb * T
    I = 2.0 / 3.0 * Rb ** 3 * T
    knbar = EBAR / (R1 + R2)
    kn_lin = 2 * T * ESTAR * min(R1, R2) / (R1 + R2)
    return dict(kn_bond_N_m=knbar * A, ks_bond_N_m=knbar * A / KAPPA, kr_bond_Nm_rad=knbar * I,
                tensile_capacity_N=sigma_c * A, shear_capacity_N=coh * A,
                kn_lin_N_m=kn_lin, ks_lin_N_m=kn_lin / KAPPA, Rb=Rb)


def dump(name, d):
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, name), 'w') as f:
        json.dump(d, f, indent=1)
    print('wrote', os.path.join(OUT, name))


# ------------------------------------------------------------------ two-particle bond tests
def two_particle():
    R1, R2 = 0.4e-3, 0.5e-3
    p = pbm(R1, R2)
    phi = 30.0
    bond = {k: p[k] for k in ('kn_bond_N_m', 'ks_bond_N_m', 'kr_bond_Nm_rad', 'tensile_capacity_N',
                              'shear_capacity_N')}
    bond['friction_angle_deg'] = phi
    bond['bond_radius_m'] = p['Rb']
    # particles touching (gap 0), normal rotated by 30 deg to exercise the frame handling
    a = math.radians(30.0)
    d = R1 + R2
    parts = {'x': [0.0, d * math.cos(a)], 'y': [0.0, d * math.sin(a)], 'r': [R1, R2]}
    dt = 1e-7
    base = dict(case='two_particle', dt_s=dt, density_kg_m3=RHO, thickness_m=T, damping=0.0,
                particles=parts, bond=bond)
    Mc = 2.0 / 3.0 * p['Rb'] ** 2 * 20e6          # PBM pure-bending capacity (beta = 1)
    cases = {
        'tension': dict(mode='tension', velocity_m_s=1e-3, steps=12000, sample_every=100),
        'shear': dict(mode='shear', velocity_m_s=5e-3, steps=12000, sample_every=100),
        'shear_compression': dict(mode='shear_compression', velocity_m_s=5e-3, preload_velocity_m_s=1e-3,
                                  preload_N=5000.0, steps=13000, sample_every=100),
        'bending': dict(mode='bending', angular_velocity_rad_s=2.0, steps=20000, sample_every=200),
    }
    for name, ld in cases.items():
        d = dict(base, label='two-particle %s, R1=0.4 mm R2=0.5 mm, PBM-mapped bond' % name, loading=ld)
        d['expected'] = {'kn_bond_N_m': p['kn_bond_N_m'], 'ks_bond_N_m': p['ks_bond_N_m'],
                         'kr_bond_Nm_rad': p['kr_bond_Nm_rad'],
                         'tensile_failure_N': p['tensile_capacity_N'],
                         'shear_failure_N': 'shear_capacity_N + |N| tan(phi) with N at break (compression)',
                         'pbm_bending_capacity_Nm_beta1': Mc,
                         'pbm_bending_failure_rotation_rad': Mc / p['kr_bond_Nm_rad']}
        dump('two_particle_%s.json' % name, d)


# --------------------------------------------------------- soft-disk packing (numpy only)
def soft_pack(n=200, rmin=0.3e-3, rmax=0.5e-3, phi=0.81, aspect=2.0, seed=1, iters=6000, shrink=True):
    rng = np.random.default_rng(seed)
    r = rng.uniform(rmin, rmax, n)
    area = np.sum(np.pi * r ** 2) / phi
    W = math.sqrt(area / aspect)
    H = aspect * W
    x = rng.uniform(0, W, n)
    y = rng.uniform(0, H, n)
    step = 0.2
    for it in range(iters):
        dx = x[:, None] - x[None, :]
        dy = y[:, None] - y[None, :]
        dist = np.sqrt(dx ** 2 + dy ** 2) + np.eye(n)
        ov = (r[:, None] + r[None, :]) - dist
        np.fill_diagonal(ov, 0.0)
        ov = np.clip(ov, 0, None)
        fx = np.sum(ov * dx / dist, axis=1)
        fy = np.sum(ov * dy / dist, axis=1)
        fx += np.clip(r - x, 0, None) - np.clip(x + r - W, 0, None)   # box walls
        fy += np.clip(r - y, 0, None) - np.clip(y + r - H, 0, None)
        x += step * fx
        y += step * fy
    # shrink radii uniformly so that no pair overlaps any more (closest pairs exactly touching):
    # a near-jammed, force-free packing; the walls are put at the particle extents by the runner
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    ratio = np.sqrt(dx ** 2 + dy ** 2) / (r[:, None] + r[None, :])
    np.fill_diagonal(ratio, np.inf)
    if shrink:
        r = r * min(1.0, float(ratio.min()))
    return x, y, r, W, H


def pairs_within(x, y, r, gap):
    n = len(x)
    I, J, G = [], [], []
    for a in range(n):
        d = np.hypot(x[a + 1:] - x[a], y[a + 1:] - y[a]) - r[a] - r[a + 1:]
        for k in np.nonzero(d <= gap)[0]:
            I.append(a)
            J.append(a + 1 + int(k))
            G.append(float(d[k]))
    return I, J, G


def assemblies():
    # slightly over-compressed soft packing (overlaps ~1 % of R): the consolidation servo releases
    # it to the target stress, so the assembly starts jammed
    x, y, r, W, H = soft_pack(phi=0.845, shrink=False)
    parts = {'x': x.tolist(), 'y': y.tolist(), 'r': r.tolist()}
    KN, KS = 1.0e10, 4.0e9
    common = dict(case='assembly_compression', dt_s=5e-8, density_kg_m3=RHO, thickness_m=T, damping=0.7,
                  particles=parts,
                  contact={'kn_N_m': KN, 'ks_N_m': KS, 'friction': 0.5},
                  walls={'kn_N_m': 2 * KN, 'ks_N_m': 0.0, 'friction': 0.0},   # positions: particle extents
                  consolidation={'steps': 60000, 'stress_Pa': 1e5, 'servo_alpha': 0.5,
                                 'servo_max_velocity_m_s': 0.05})
    d = dict(common, label='200 disks, confined (uniaxial-strain) compression after servo to 0.1 MPa',
             loading={'mode': 'confined', 'top_velocity_m_s': -0.01, 'bottom_velocity_m_s': 0.01,
                      'steps': 20000, 'sample_every': 500})
    dump('assembly_confined.json', d)
    d = dict(common, label='200 disks, biaxial compression, lateral servo 0.1 MPa',
             loading={'mode': 'biaxial', 'top_velocity_m_s': -0.025, 'bottom_velocity_m_s': 0.025,
                      'confining_stress_Pa': 1e5, 'servo_alpha': 0.5, 'servo_max_velocity_m_s': 0.5,
                      'steps': 100000, 'sample_every': 1000})
    dump('assembly_biaxial.json', d)




def bonded_random():
    # relaxed packing at phi = 0.80, radii shrunk by the largest residual overlap (s < 1) so that no
    # pair overlaps; bond all pairs whose gap <= 2 (1 - s) * mean(R1 + R2) (= the pairs that were in
    # contact before shrinking). Bonds across gaps are stress-free in both codes (u0 < 0).
    x0, y0, r0, W, H = soft_pack(phi=0.80, shrink=False)
    x, y, r, W, H = soft_pack(phi=0.80, shrink=True)
    s = float(r[0] / r0[0])
    gi = 2 * (1 - s) * 2 * float(np.mean(r))
    I, J, G = pairs_within(x, y, r, gi)
    ps = [pbm(r[a], r[b]) for a, b in zip(I, J)]

    def col(k):
        return [q[k] for q in ps]
    bonds = {'i': I, 'j': J, 'kn_bond_N_m': col('kn_bond_N_m'), 'ks_bond_N_m': col('ks_bond_N_m'),
             'kr_bond_Nm_rad': col('kr_bond_Nm_rad'), 'tensile_capacity_N': 1e30, 'shear_capacity_N': 1e30,
             'friction_angle_deg': 0.0, 'kn_lin_N_m': col('kn_lin_N_m'), 'ks_lin_N_m': col('ks_lin_N_m'),
             'u0_m': [-g for g in G]}
    for mapping in ('bond_only', 'bilinear'):
        d = dict(case='bonded_elastic', label='200 disks random packing, %d bonds, %s' % (len(I), mapping),
                 dt_s=3e-8, density_kg_m3=RHO, thickness_m=T, damping=0.7, mapping=mapping,
                 particles={'x': list(map(float, x)), 'y': list(map(float, y)), 'r': list(map(float, r))},
                 bonds=bonds, contact={'kn_N_m': T * ESTAR, 'ks_N_m': T * ESTAR / KAPPA, 'friction': 0.5},
                 walls={'kn_N_m': 2 * T * ESTAR, 'ks_N_m': 0.0, 'friction': 0.0},
                 loading={'top_velocity_m_s': -0.0125, 'bottom_velocity_m_s': 0.0125, 'relax_steps': 2000,
                          'steps': 30000, 'sample_every': 500},
                 fit_range=[0.25, 1.0])
        dump('bonded_random_%s.json' % mapping, d)


def bonded_hex(ncol=12, nrow=20, R=0.5e-3, name='bonded_hex_bond_only.json'):
    d = 2 * R
    xs, ys = [], []
    for j in range(nrow):
        for i in range(ncol):
            xs.append(i * d + (0.5 * d if j % 2 else 0.0))
            ys.append(j * d * math.sqrt(3) / 2)
    x, y = np.array(xs), np.array(ys)
    r = np.full(len(x), R)
    I, J, G = pairs_within(x, y, r, 1e-3 * R)
    p = pbm(R, R)
    kn, ks = p['kn_bond_N_m'], p['ks_bond_N_m']
    E = 2 * math.sqrt(3) * kn * (kn + ks) / (T * (3 * kn + ks))
    nu = (kn - ks) / (3 * kn + ks)
    # gauges: two interior columns (avoid the free-edge boundary layer), top/bottom rows
    col = np.rint((x - np.where(np.arange(len(x)) // ncol % 2 == 1, 0.5 * d, 0.0)) / d).astype(int)
    row = np.arange(len(x)) // ncol
    g = {'left_ids': [int(k) for k in np.nonzero(col == 2)[0]],
         'right_ids': [int(k) for k in np.nonzero(col == ncol - 3)[0]],
         'bottom_ids': [int(k) for k in np.nonzero(row == 2)[0]],
         'top_ids': [int(k) for k in np.nonzero(row == nrow - 3)[0]]}
    KW = 20 * kn
    dd = dict(case='bonded_elastic', label='hexagonal lattice %dx%d, R=0.5 mm, bond_only' % (ncol, nrow),
              dt_s=5e-8, density_kg_m3=RHO, thickness_m=T, damping=0.7, mapping='bond_only',
              particles={'x': x.tolist(), 'y': y.tolist(), 'r': r.tolist()},
              bonds={'i': I, 'j': J, 'kn_bond_N_m': kn, 'ks_bond_N_m': ks, 'kr_bond_Nm_rad': p['kr_bond_Nm_rad']},
              contact={'kn_N_m': kn, 'ks_N_m': ks, 'friction': 0.5},
              walls={'kn_N_m': KW, 'ks_N_m': 0.0, 'friction': 0.0},
              specimen_width_m=ncol * d, gauges=g,
              loading={'top_velocity_m_s': -0.005 * nrow / 20, 'bottom_velocity_m_s': 0.005 * nrow / 20,
                       'relax_steps': 0,
                       'steps': 30000, 'sample_every': 500},
              fit_range=[0.25, 1.0],
              expected={'what': 'affine hexagonal lattice (normal + shear springs, no particle rotation)',
                        'E_Pa': E, 'nu': nu,
                        'formula': 'E = 2 sqrt(3) kn (kn+ks) / (t (3 kn + ks)),  nu = (kn-ks)/(3 kn + ks)',
                        'compare': 'E_gauge_Pa (gauge rows 2 and nrow-3; interior strain) and nu '
                                   '(interior gauge columns); platen E_Pa includes wall compliance and '
                                   'the free-edge boundary layer'})
    dump(name, dd)


if __name__ == '__main__':
    two_particle()
    assemblies()
    bonded_random()
    bonded_hex()
