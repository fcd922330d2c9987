"""The flat-joint law on one interface against closed forms (issue 11, item 1).

No engine: each test builds a one-row state as ``FlatJointModel.install`` does (through a
minimal stand-in of the model), then calls the jitted ``interact`` with hand-made increments
``d(delta_n)``, ``d(delta_s)``, ``d(theta)`` (the seam's contract, ``rocklab.contact.law``).

Setup "Test-TwoGrains" of the notes (§8, from Itasca's fistPkg25 script ``Test-TwoGrains_FJ``):
``R1 = R2 = 6.25 mm``, ``lambda = 0.8`` (``R_bar = 5 mm``), ``t = 1``,
``k_n = E*/(R1+R2) = 2.32e12 Pa/m`` and ``k_s = 1.0087e12 Pa/m`` (``E* = 29 GPa``,
``kappa* = 2.3``), ``N_r = 4``, ``g_0 = 0``, ``mu = 0``. The notes' numbers are quoted where
used: T1 2.32e7 N, T3 7.733e4 N m, T6 3.867e4 N m and 1.16e7 N.

Frame: ``n = (cos a, sin a)`` (``a = 0`` unless a test rotates it), ``t = (-sin a, cos a)``; the
returned ``fn`` is compression-positive, ``fs`` the shear force on ``j`` along ``t``,
``moment`` the couple on ``j`` about the contact point.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pydantic
import pytest
from numba import njit

from rocklab.contact import flat_joint as fjm
from rocklab.contact.flat_joint import (
    MODEL, FlatJointParams, element_normal, interact, persistent, release, stiffness)
from rocklab.contact.law import ContactMaterial, EventLog, Pair
from rocklab.contact.linear import disk_disk_normal_stiffness, linear_force

R = 6.25e-3  # grain radius [m] (Test-TwoGrains)
LAM = 0.8  # radius multiplier (Test-TwoGrains)
RBAR = LAM * R  # 5 mm
T = 1.0  # thickness [m]
EMOD_GPA = 29.0  # E* [GPa] -> k_n = 2.32e12 Pa/m (notes §8)
KRATIO = 2.3  # kappa* -> k_s = 1.0087e12 Pa/m (notes §8)
KN = EMOD_GPA * 1e9 / (2 * R)
KS = KN / KRATIO
AREA = 2 * RBAR * T
HUGE = 1e20  # "strengths 1e20" of the Test-TwoGrains script [Pa]
TINY = 1e-20  # "... later 1e-20 to force breakage" [Pa]
RTOL = 1e-12  # pure float64 round-off on closed forms
NR_ALL = list(range(1, 9))


def params(**kw) -> FlatJointParams:
    base = dict(emod_gpa=EMOD_GPA, kratio=KRATIO, fj_tensile_mpa=1.0, fj_cohesion_mpa=1.0,
                friction=0.0, fj_radius_multiplier=LAM, fj_elements=4)
    base.update(kw)
    return FlatJointParams(**base)


class Interface:
    """One contact row between two disks of radius ``R`` at distance ``2R - overlap`` along
    ``n = (cos a, sin a)``, set up by ``MODEL.install`` on a stand-in model."""

    def __init__(self, *, install=True, overlap=0.0, angle=0.0, tensile=HUGE, cohesion=HUGE,
                 seed=0, **kw):
        self.prm = params(**kw)
        self.mat: ContactMaterial = MODEL.material(self.prm)
        self.nx, self.ny = math.cos(angle), math.sin(angle)
        d = 2 * R - overlap
        self.overlap = overlap
        nf, ns = len(self.mat.float_fields), len(self.mat.state_fields)
        contacts = SimpleNamespace(i=np.array([0]), j=np.array([1]), count=1,
                                   cf=np.zeros((4, nf)), cs=np.zeros((4, ns), dtype=np.int8))
        particles = SimpleNamespace(x=np.array([0.0, d * self.nx]), y=np.array([0.0, d * self.ny]),
                                    radius=np.array([R, R]))
        # the Model methods install calls (its contact list already built here)
        self.model = SimpleNamespace(contacts=contacts, particles=particles, material=self.mat,
                                     thickness_m=T, prepare=lambda: None,
                                     bonds_changed=lambda: None)
        self.cf, self.cs = contacts.cf, contacts.cs
        if install:
            n = MODEL.install(self.model, np.array([[0, 1]]), np.random.default_rng(seed), 0.0)
            assert n == 1
            self.cf[0, fjm.F_TENSILE] = tensile
            self.cf[0, fjm.F_COHESION] = cohesion
        cap = 64
        self.ev = (np.zeros(cap, np.int64), np.zeros(cap), np.zeros(cap), np.zeros(cap),
                   np.zeros(cap, np.int64), np.zeros(cap, np.int64), np.zeros(cap, np.int8),
                   np.zeros(cap), np.zeros(cap), np.zeros(cap))
        self.nev = 0
        self.step_no = 0
        li = R - 0.5 * overlap
        self.px, self.py = li * self.nx, li * self.ny

    def step(self, dun=0.0, dus=0.0, dth=0.0):
        li = R - 0.5 * self.overlap
        pair = Pair(0, 1, R, R, self.nx, self.ny, self.overlap, li, li, dun, dus, dth, self.px,
                    self.py, T)
        fn, fs, m, self.nev = interact(self.cf, self.cs, 0, pair, self.mat.law,
                                       EventLog(self.ev, self.nev, self.step_no,
                                                1e-6 * self.step_no))
        self.step_no += 1
        return fn, fs, m

    def events(self):
        n = self.nev
        return {name: a[:n].copy() for name, a in zip(
            ("step", "time", "x", "y", "i", "j", "mode", "fn", "fs", "m"), self.ev)}

    def col(self, name):
        return self.cf[0, self.mat.column(name)]

    def state(self, e):
        return int(self.cs[0, self.mat.column(f"fj_state_{e}")])

    @property
    def kind(self):
        return int(self.cs[0, fjm.S_KIND])


def rho(e, nr):
    return RBAR * (nr + 1 - 2 * e) / nr


def close(a, b, rtol=RTOL, atol=0.0):
    return math.isclose(a, b, rel_tol=rtol, abs_tol=atol)


# ---- the closed-form element integrals ----------------------------------------------------
@pytest.mark.parametrize("ga,gb", [(-2e-6, 3e-6), (4e-6, -1e-6), (-1e-6, -3e-6), (2e-6, 5e-6),
                                   (-5e-6, 1e-9), (1e-9, -5e-6), (0.0, -2e-6), (3e-6, 0.0)])
@pytest.mark.parametrize("bonded", [False, True])
def test_element_integrals_match_quadrature(ga, gb, bonded):
    """[S1 eqs.30-36] against a 200,001-point Simpson rule of sigma over the element."""
    rh, kn = 1.25e-3, KN
    rl = np.linspace(rh, -rh, 200001)  # local coordinate: +rh at end a, -rh at end b
    g = ga + (gb - ga) * (rh - rl) / (2 * rh)
    sig = kn * g if bonded else kn * np.minimum(g, 0.0)
    h = rl[0] - rl[1]
    w = np.ones_like(rl)
    w[1:-1:2], w[2:-1:2] = 4, 2
    fn_q = float(np.sum(w * sig)) * h / 3 * T
    mb_q = float(np.sum(w * sig * rl)) * h / 3 * T
    fn, mb = element_normal(ga, gb, bonded, kn, rh, T)
    scale_f = kn * rh * T * (abs(ga) + abs(gb))
    scale_m = scale_f * rh
    assert abs(fn - fn_q) <= 1e-9 * scale_f
    assert abs(mb - mb_q) <= 1e-9 * scale_m


# ---- T1-T3 stiffness ----------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("nr", NR_ALL)
def test_t1_normal_stiffness(nr):
    """T1: F_n = k_n 2 R_bar t u, no moment, any N_r; u = 1 mm gives 2.32e7 N tension (notes)."""
    fi = Interface(fj_elements=nr)
    fn, fs, m = fi.step(dun=1e-3)
    assert close(-fn, KN * AREA * 1e-3)
    assert close(-fn, 2.32e7)  # notes §8 T1, loading case 1
    assert fs == 0.0 and abs(m) <= 1e-12 * KN * AREA * 1e-3 * RBAR
    fn, _, _ = fi.step(dun=-1.25e-3)  # to 0.25 mm overlap of the faces: compression
    assert close(fn, KN * AREA * 0.25e-3, rtol=1e-11)


@pytest.mark.parametrize("nr", NR_ALL)
def test_t2_shear_stiffness(nr):
    """T2: F_s = -k_s 2 R_bar t delta_s (restoring, on j along t), in 10 increments."""
    fi = Interface(fj_elements=nr)
    for _ in range(10):
        fn, fs, m = fi.step(dus=1e-5)
    assert close(fs, -KS * AREA * 1e-4, rtol=1e-11)
    assert close(-fs, 1.0087e6, rtol=1e-4)  # k_s 2 R_bar t 0.1 mm with the notes' k_s
    assert fn == 0.0 and m == 0.0


@pytest.mark.parametrize("nr", NR_ALL)
def test_t3_bending_stiffness(nr):
    """T3: M = -(2/3) k_n t R_bar^3 theta for every N_r incl. 1; theta = 0.4 rad gives
    |M| = 7.733e4 N m, F_n = 0, no shear (notes §8, loading case 3)."""
    fi = Interface(fj_elements=nr)
    fn, fs, m = fi.step(dth=0.4)
    assert close(m, -(2 / 3) * KN * T * RBAR ** 3 * 0.4, rtol=1e-11)
    assert close(-m, 7.733e4, rtol=1e-4)
    assert abs(fn) <= 1e-12 * KN * AREA * RBAR * 0.4 and fs == 0.0


# ---- T4 tension ---------------------------------------------------------------------------
@pytest.mark.parametrize("nr", [1, 2, 4, 7])
def test_t4_tensile_failure(nr):
    """T4: capacity sigma_c 2 R_bar t; every element breaks in the same step (one crack each,
    mode 1, at its centroid); no force while open afterwards, compression once closed."""
    sig_c = 1e6
    a = 0.7  # a rotated frame, so the crack positions test t = (-sin a, cos a)
    fi = Interface(fj_elements=nr, tensile=sig_c, angle=a)
    uc = sig_c / KN
    fn, _, _ = fi.step(dun=uc * (1 - 1e-9))
    assert close(-fn, sig_c * AREA * (1 - 1e-9), rtol=1e-11) and fi.nev == 0
    fn, fs, m = fi.step(dun=uc * 2e-9)
    assert (fn, fs, m) == (0.0, 0.0, 0.0)
    ev = fi.events()
    assert fi.nev == nr and list(ev["mode"]) == [1] * nr
    for e in range(1, nr + 1):
        assert fi.state(e) == 1
        k = e - 1
        assert close(ev["x"][k], fi.px - rho(e, nr) * math.sin(a), atol=1e-15)
        assert close(ev["y"][k], fi.py + rho(e, nr) * math.cos(a), atol=1e-15)
        assert close(ev["fn"][k], sig_c * AREA / nr * (1 + 1e-9), rtol=1e-9)  # tension +
        assert (ev["i"][k], ev["j"][k], ev["step"][k]) == (0, 1, 1)
    assert fi.step(dun=1e-4) == (0.0, 0.0, 0.0)
    assert fi.step(dun=-0.5e-4) == (0.0, 0.0, 0.0)  # still open
    fn, _, _ = fi.step(dun=-0.5e-4 - uc - 2e-6)  # 2 micrometres closed
    assert close(fn, KN * AREA * 2e-6, rtol=1e-6)
    assert fi.nev == nr  # no element breaks twice
    assert fi.kind == 1 and persistent(fi.cf, fi.cs, 0)


# ---- T5 bending failure -------------------------------------------------------------------
@pytest.mark.parametrize("nr", [2, 3, 4, 8])
def test_t5_bending_failure(nr):
    """T5 (g_s = 0, rotation control): the outermost tension element breaks first at
    theta_1 = sigma_c N_r / [k_n R_bar (N_r - 1)], so M_1 = (2/3) t R_bar^2 sigma_c N_r/(N_r-1);
    element e breaks at sigma_c / (k_n |rho(e)|), no redistribution."""
    sig_c = 1e6
    fi = Interface(fj_elements=nr, tensile=sig_c)
    th1 = sig_c * nr / (KN * RBAR * (nr - 1))
    _, _, m = fi.step(dth=th1 * (1 - 1e-9))
    assert fi.nev == 0
    assert close(-m, (2 / 3) * T * RBAR ** 2 * sig_c * nr / (nr - 1), rtol=1e-8)
    fi.step(dth=th1 * 2e-9)
    ev = fi.events()
    assert fi.nev == 1 and ev["mode"][0] == 1
    assert close(ev["y"][0], rho(nr, nr), rtol=1e-12)  # element N_r, at the -t end
    assert fi.state(nr) == 1 and all(fi.state(e) == 3 for e in range(1, nr))
    # the next tension element (if any) breaks at sigma_c / (k_n |rho|)
    tension = [e for e in range(1, nr) if rho(e, nr) < -1e-15]
    if tension:
        e2 = tension[-1]
        th2 = sig_c / (KN * abs(rho(e2, nr)))
        fi.step(dth=th2 * (1 - 1e-9) - fi.col("fj_rotation_rad"))
        assert fi.nev == 1
        fi.step(dth=th2 * 2e-9)
        assert fi.nev == 2 and fi.state(e2) == 1


def test_t5_single_element_never_fails_in_bending():
    """T5: with N_r = 1 the centroid sits on the contact point, so pure bending never breaks."""
    fi = Interface(fj_elements=1, tensile=1e3)
    for _ in range(10):
        _, _, m = fi.step(dth=0.04)
    assert fi.nev == 0 and fi.state(1) == 3
    assert close(m, -(2 / 3) * KN * T * RBAR ** 3 * 0.4, rtol=1e-11)


# ---- T6 rocking after damage --------------------------------------------------------------
def test_t6_rocking_after_damage_notes_case():
    """T6 (notes §8, Test-TwoGrains loading case 3): theta = 0.4 rad with strengths 1e20 gives
    7.733e4 N m; after the strengths drop to 1e-20 the tension half breaks (2 cracks, mode 1)
    and the interface still carries M = (1/3) k_n t R_bar^3 theta = 3.867e4 N m and
    F_n = (1/2) k_n t R_bar^2 theta = 1.16e7 N compression (the parallel bond gives 0)."""
    fi = Interface(fj_elements=4)
    _, _, m = fi.step(dth=0.4)
    assert close(-m, 7.733e4, rtol=1e-4)
    fi.cf[0, fjm.F_TENSILE] = TINY
    fi.cf[0, fjm.F_COHESION] = TINY
    fn, fs, m = fi.step()
    ev = fi.events()
    assert fi.nev == 2 and sorted(ev["mode"]) == [1, 1]
    assert [fi.state(e) for e in (1, 2, 3, 4)] == [3, 3, 1, 1]  # compression side stays bonded
    assert close(-m, KN * T * RBAR ** 3 * 0.4 / 3, rtol=1e-11)
    assert close(-m, 3.867e4, rtol=1e-4)
    assert close(fn, 0.5 * KN * T * RBAR ** 2 * 0.4, rtol=1e-11)
    assert close(fn, 1.16e7, rtol=1e-12)
    assert fs == 0.0


@pytest.mark.parametrize("nr", NR_ALL)
def test_t6_unbonded_interface_resists_rotation(nr):
    """T6 on a slit interface (all elements unbonded from installation): same M and F_n."""
    fi = Interface(fj_elements=nr, slit_fraction=0.999999)
    assert all(fi.state(e) == 0 for e in range(1, nr + 1))
    fn, _, m = fi.step(dth=0.4)
    assert close(-m, KN * T * RBAR ** 3 * 0.4 / 3, rtol=1e-11)
    assert close(fn, 0.5 * KN * T * RBAR ** 2 * 0.4, rtol=1e-11)
    assert fi.nev == 0


@pytest.mark.parametrize("nr", [1, 2, 3, 4, 5, 8])
@pytest.mark.parametrize("rho0_frac", [-0.83, -0.3, 0.1, 0.37, 0.61])
def test_t6_partial_contact_general_formula(nr, rho0_frac):
    """T6 general: unbonded, theta > 0, rho_0 = g_s/theta inside the interface and off element
    boundaries (case 1 in the element holding rho_0):
    F_n = -(1/2) k_n t theta (R_bar - rho_0)^2, M = k_n t [g_s (R_bar^2 - rho_0^2)/2
    - theta (R_bar^3 - rho_0^3)/3]."""
    th = 0.02
    rho0 = rho0_frac * RBAR
    gs = rho0 * th
    fi = Interface(fj_elements=nr, slit_fraction=0.999999)
    fn, _, m = fi.step(dun=gs, dth=th)
    assert close(fn, 0.5 * KN * T * th * (RBAR - rho0) ** 2, rtol=1e-10)
    m_cf = KN * T * (gs * (RBAR ** 2 - rho0 ** 2) / 2 - th * (RBAR ** 3 - rho0 ** 3) / 3)
    assert close(m, m_cf, rtol=1e-10)


@pytest.mark.parametrize("nr", [1, 2, 4, 5])
@pytest.mark.parametrize("states", ["bonded", "slit"])
@pytest.mark.parametrize("gs,th", [(3e-6, -0.004), (-2e-6, 0.003), (1e-6, 0.0005),
                                   (-4e-6, -0.0001)])
def test_interface_resultants_match_quadrature(nr, states, gs, th):
    """F_n and M of the whole interface against quadrature of sigma(rho), any sign of theta."""
    fi = Interface(fj_elements=nr, slit_fraction=0.999999 if states == "slit" else 0.0)
    fn, _, m = fi.step(dun=gs, dth=th)
    rr = np.linspace(-RBAR, RBAR, 400001)
    g = gs - rr * th
    sig = KN * g if states == "bonded" else KN * np.minimum(g, 0.0)
    h = rr[1] - rr[0]
    w = np.ones_like(rr)
    w[1:-1:2], w[2:-1:2] = 4, 2
    fn_q = -float(np.sum(w * sig)) * h / 3 * T  # compression +
    m_q = float(np.sum(w * sig * rr)) * h / 3 * T
    scale = KN * T * RBAR * (abs(gs) + abs(th) * RBAR)
    assert abs(fn - fn_q) <= 1e-8 * scale
    assert abs(m - m_q) <= 1e-8 * scale * RBAR


# ---- T7 shear break and sliding -----------------------------------------------------------
@pytest.mark.parametrize("nr", [1, 2, 4])
def test_t7_shear_break_then_sliding(nr):
    """T7: under compression N the peak shear is (c + |sigma| tan(phi)) 2 R_bar t with
    sigma = -N/(2 R_bar t); all elements break in shear (mode 2) in one step, F_s = 0 that step,
    then the interface slides at mu N (M_r = 0: no residual cohesion)."""
    c, phi, mu, n_load = 5e6, 30.0, 0.5, 1e5
    fi = Interface(fj_elements=nr, cohesion=c, fj_friction_angle_deg=phi, friction=mu)
    fn, _, _ = fi.step(dun=-n_load / (KN * AREA))
    assert close(fn, n_load, rtol=1e-12)
    sigma = -n_load / AREA
    peak = (c + abs(sigma) * math.tan(math.radians(phi))) * AREA
    dpk = peak / (KS * AREA)
    _, fs, _ = fi.step(dus=dpk * (1 - 1e-9))
    assert close(-fs, peak * (1 - 1e-9), rtol=1e-10) and fi.nev == 0
    fn, fs, m = fi.step(dus=dpk * 2e-9)
    ev = fi.events()
    assert fi.nev == nr and list(ev["mode"]) == [2] * nr
    assert all(fi.state(e) == 2 for e in range(1, nr + 1))
    assert np.allclose(-ev["fs"], peak / nr * (1 + 1e-9), rtol=1e-9, atol=0)  # trial at failure
    assert np.allclose(ev["fn"], -n_load / nr, rtol=1e-12, atol=0)
    assert fs == 0.0 and close(fn, n_load, rtol=1e-12)
    for _ in range(5):
        fn, fs, m = fi.step(dus=1e-6)
    assert close(fs, -mu * n_load, rtol=1e-12) and close(fn, n_load, rtol=1e-12)
    # reversing the slip unloads elastically, then slides the other way at mu N
    _, fs, _ = fi.step(dus=-1e-7)
    assert close(fs, -mu * n_load + KS * AREA * 1e-7, rtol=1e-9)
    for _ in range(12):  # 12 k_s 2 R_bar t um > 2 mu N
        _, fs, _ = fi.step(dus=-1e-6)
    assert close(fs, mu * n_load, rtol=1e-12)
    assert fi.nev == nr


def test_t7_residual_is_zero_without_compression():
    """T7: a fully broken interface at zero gap carries no shear (residual mu N with N = 0)."""
    fi = Interface(fj_elements=2, cohesion=1e6, friction=0.6)
    fi.step(dus=2e6 * AREA / (KS * AREA))  # beyond c 2 R_bar t: breaks in shear
    assert fi.nev == 2
    for _ in range(3):
        fn, fs, m = fi.step(dus=1e-6)
        assert (fn, fs, m) == (0.0, 0.0, 0.0)


def test_shear_strength_reduced_by_tension():
    """tau_c = c - sigma tan(phi): tension (sigma > 0) lowers the shear strength."""
    c, phi, sig = 5e6, 40.0, 1e6
    fi = Interface(fj_elements=2, cohesion=c, fj_friction_angle_deg=phi)
    fi.step(dun=sig / KN)
    cap = (c - sig * math.tan(math.radians(phi))) * AREA
    fi.step(dus=cap * (1 - 1e-9) / (KS * AREA))
    assert fi.nev == 0
    fn, fs, _ = fi.step(dus=cap * 2e-9 / (KS * AREA))
    assert fi.nev == 2
    assert fn == 0.0 and fs == 0.0  # broken elements are open: nothing carried


# ---- T9 gapped, T10 alpha rule ------------------------------------------------------------
def test_t9_gapped_contact():
    """T9: a gapped interface (g_0 = 0.01 mm, installed through gap_fraction/gap_mm) carries
    nothing until the closure u exceeds g_0, then F = k_n 2 R_bar t (u - g_0)."""
    fi = Interface(fj_elements=4, gap_fraction=0.999999, gap_mm=0.01)
    g0 = 1e-5
    assert close(fi.col("fj_gap_m"), g0) and all(fi.state(e) == 0 for e in range(1, 5))
    for _ in range(9):
        assert fi.step(dun=-g0 / 10) == (0.0, 0.0, 0.0)
    fi.step(dun=-g0 / 10)
    fn, _, m = fi.step(dun=-0.5 * g0)
    assert close(fn, KN * AREA * 0.5 * g0, rtol=1e-9)
    assert abs(m) <= 1e-9 * fn * RBAR


@pytest.mark.parametrize("nr", [1, 4])
def test_t10_alpha_rule(nr):
    """T10: an unbonded element closing within one step (centroid gap g0 > 0 -> g1 < 0) stores
    only alpha = g1/(g1 - g0) of that step's shear increment; the next step stores all of it."""
    g0, g1, dus = 1e-6, -3e-6, 1e-7
    fi = Interface(fj_elements=nr, gap_fraction=0.999999, gap_mm=g0 * 1e3, friction=0.5)
    _, fs, _ = fi.step(dun=g1 - g0, dus=dus)
    alpha = g1 / (g1 - g0)
    assert close(alpha, 0.75, rtol=1e-15)
    assert close(fs, -KS * AREA * alpha * dus, rtol=1e-9)
    _, fs2, _ = fi.step(dus=dus)
    assert close(fs2 - fs, -KS * AREA * dus, rtol=1e-9)


def test_open_unbonded_element_loses_shear_memory():
    """An unbonded element that opens (sigma >= 0) drops its shear force (notes §9 item 5)."""
    fi = Interface(fj_elements=2, slit_fraction=0.999999, friction=0.5)
    fi.step(dun=-1e-6)
    _, fs, _ = fi.step(dus=1e-8)
    assert fs < 0
    assert fi.step(dun=2e-6)[1] == 0.0
    _, fs, _ = fi.step(dun=-2e-6)
    assert fs == 0.0  # closes with no remembered shear


# ---- the linear branch --------------------------------------------------------------------
@pytest.mark.parametrize("linear_group", [{}, {"linear_emod_gpa": 1.5, "linear_kratio": 1.7,
                                               "linear_friction": 0.3}])
def test_zero_row_is_a_linear_contact(linear_group):
    """A row of zeros is a fresh PFC linear contact: exactly ``linear_force`` with the flat
    joint's E*, kappa*, mu (or the linear group's), reference gap applied, no moment."""
    fi = Interface(install=False, overlap=2e-6, friction=0.4, **linear_group)
    fi.cf[0, fjm.F_REFERENCE_GAP] = -0.5e-6
    assert not persistent(fi.cf, fi.cs, 0)
    e = linear_group.get("linear_emod_gpa", EMOD_GPA) * 1e9
    kap = linear_group.get("linear_kratio", KRATIO)
    mu = linear_group.get("linear_friction", 0.4)
    kn = disk_disk_normal_stiffness(R, R, e, T)
    fs_ref = 0.0
    for dus in (1e-8, 3e-8, -2e-8, 5e-7, -1e-6):
        fn, fs, m = fi.step(dus=dus)
        fn_ref, fs_ref, _ = linear_force(2e-6 - 0.5e-6, dus, fs_ref, kn, kn / kap, mu)
        assert (fn, fs, m) == (fn_ref, fs_ref, 0.0)
        assert fi.col("linear_shear_force_n") == fs_ref
    assert fi.nev == 0
    release(fi.cf, fi.cs, 0)
    assert fi.col("linear_shear_force_n") == 0.0 and fi.col("reference_gap_m") == -0.5e-6


def test_activity_deactivates_to_linear():
    """An interface without bonded elements stays active while sqrt(g_s^2 + delta_s^2) <= 2 R_bar,
    then becomes fj_kind 2 (float state zeroed, element states kept) and a linear contact."""
    fi = Interface(fj_elements=2, overlap=1e-6, tensile=1e3)
    fi.step(dun=1e-6)  # breaks both elements in tension
    assert fi.nev == 2 and fi.kind == 1
    fi.step(dun=2 * RBAR - 1e-6 - 1e-9)  # g_s just below 2 R_bar: still active
    assert fi.kind == 1 and persistent(fi.cf, fi.cs, 0)
    fi.step(dun=2e-9)
    assert fi.kind == 2 and not persistent(fi.cf, fi.cs, 0)
    assert np.all(fi.cf[0] == 0.0) and fi.state(1) == 1 and fi.state(2) == 1
    state, fn = MODEL.bond_summary(fi.cf[:1], fi.cs[:1])
    assert state[0] == 1 and fn[0] == 0.0 and not MODEL.intact(fi.cf[:1], fi.cs[:1])[0]
    fn, fs, m = fi.step(dus=1e-8)
    kn = disk_disk_normal_stiffness(R, R, EMOD_GPA * 1e9, T)
    assert (fn, fs, m) == linear_force(1e-6, 1e-8, 0.0, kn, kn / KRATIO, 0.0)[:2] + (0.0,)


def test_bonded_interface_stays_active_far_apart():
    fi = Interface(fj_elements=2)
    fi.step(dun=3 * RBAR)
    assert fi.kind == 1


def test_shear_displacement_counts_for_activity():
    fi = Interface(fj_elements=2, slit_fraction=0.999999)
    fi.step(dus=1.5 * RBAR)
    fi.step(dun=1.2 * RBAR)  # sqrt(1.44 + 2.25) R_bar = 1.92 R_bar
    assert fi.kind == 1
    fi.step(dun=0.2 * RBAR)  # sqrt(1.96 + 2.25) R_bar = 2.05 R_bar
    assert fi.kind == 2


# ---- stiffness, energy, hooks -------------------------------------------------------------
def test_stiffness_for_the_timestep():
    fi = Interface(fj_elements=4)
    kt, kri, krj = stiffness(fi.cf, fi.cs, 0, R, R, fi.mat.law, T)
    inert = (2 / 3) * T * RBAR ** 3
    assert close(kt, (KN + KS) * AREA)
    assert close(kri, KS * AREA * R * R + KN * inert) and kri == krj
    lin = Interface(install=False, linear_emod_gpa=2.0, linear_kratio=1.5)
    kt, kri, _ = stiffness(lin.cf, lin.cs, 0, R, 0.5 * R, lin.mat.law, T)
    kn = 2 * T * 2e9 * 0.5 * R / (1.5 * R)
    assert close(kt, kn * (1 + 1 / 1.5)) and close(kri, kn / 1.5 * R * R)


def test_material_and_params():
    p = params(fj_elements=3, linear_emod_gpa=40.0)
    mat = MODEL.material(p)
    assert mat.law_module == "rocklab.contact.flat_joint" and mat.plugin is MODEL and mat.bonded
    assert mat.wall_emod_pa == EMOD_GPA * 1e9
    assert close(mat.floor_stiffness_n_m, 2 * 40e9 * (1 + 1 / KRATIO))
    assert len(mat.float_fields) == 8 + 3 * 3 and len(mat.state_fields) == 4
    assert mat.column("fj_moment_nm_3") == 8 + 3 * 2 + 2
    from rocklab.analysis.calibration import parameter_bounds

    bounds = parameter_bounds(FlatJointParams)  # the Field constraints: finite for every field
    assert all(math.isfinite(lo) and math.isfinite(hi) for lo, hi in bounds.values())
    for name, (lo, hi) in bounds.items():
        base = dict(MODEL.conformance_params)
        if name == "gap_fraction":
            base["gap_mm"] = 0.1
        if name == "fj_elements":
            bad, good = (lo - 1, hi + 1), (lo, hi)
        else:
            span = hi - lo
            bad, good = (lo - 1e-6 * span, hi + 1e-6 * span), (lo + 0.5 * span,)
        for v in bad:  # the Field constraints are the stated bounds
            with pytest.raises(pydantic.ValidationError):
                FlatJointParams(**{**base, name: v})
        for v in good:
            FlatJointParams(**{**base, name: v})
    with pytest.raises(pydantic.ValidationError):
        params(emod_gpa=float("inf"))
    with pytest.raises(pydantic.ValidationError):
        params(fj_friction_angle_deg=90.0)
    with pytest.raises(pydantic.ValidationError):
        params(slit_fraction=0.6, gap_fraction=0.5, gap_mm=0.1)
    with pytest.raises(pydantic.ValidationError):
        params(gap_fraction=0.2)  # no gap
    with pytest.raises(pydantic.ValidationError):
        params(nonsense=1.0)
    FlatJointParams(**MODEL.conformance_params)


def _stand_in(n_pairs, seed=3, **kw):
    """A row of 2 n disks on a line: pairs (2k, 2k+1) touching (overlap 1 um), (2k+1, 2k+2)
    apart; contacts are all neighbour pairs, sorted by key."""
    p = params(**kw)
    mat = MODEL.material(p)
    n = 2 * n_pairs
    r = np.full(n, R)
    x = np.zeros(n)
    for k in range(1, n):
        x[k] = x[k - 1] + (2 * R - 1e-6 if k % 2 else 2 * R + 1e-6)
    ii = np.arange(n - 1)
    nc = n - 1
    contacts = SimpleNamespace(i=ii, j=ii + 1, count=nc,
                               cf=np.zeros((nc + 5, len(mat.float_fields))),
                               cs=np.zeros((nc + 5, len(mat.state_fields)), dtype=np.int8))
    particles = SimpleNamespace(x=x, y=np.zeros(n), radius=r)
    model = SimpleNamespace(contacts=contacts, particles=particles, material=mat, thickness_m=T,
                            prepare=lambda: None, bonds_changed=lambda: None)
    return model


def test_install_fractions_strengths_and_reference_gap():
    m = _stand_in(3000, slit_fraction=0.3, gap_fraction=0.2, gap_mm=0.002, gap_sd_mm=0.001,
                  strength_cov=0.2, fj_tensile_mpa=10.0, fj_cohesion_mpa=30.0)
    c = m.contacts
    # 2000 of the 3000 touching pairs (2k, 2k+1), and 1500 pairs (2k+1, 2k+2) that are 1 um
    # apart (within an installation gap: their faces start touching); 3500 interfaces
    pairs = np.stack([np.arange(0, 4000, 2), np.arange(1, 4000, 2)], axis=1)
    pairs = np.concatenate([pairs, np.stack([np.arange(1, 3000, 2), np.arange(2, 3001, 2)], 1)])
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    n = MODEL.install(m, pairs, np.random.default_rng(1), packing_emod_pa=10e9)
    assert n == len(pairs)
    rows = pairs[:, 0]  # contact row of pair (k, k+1) is k
    kind = c.cs[:c.count, 0]
    assert np.all(kind[rows] == 1) and np.count_nonzero(kind) == len(pairs)
    st = c.cs[rows, 1:]
    bonded = np.all(st == 3, axis=1)
    unb = np.all(st == 0, axis=1)
    assert np.all(bonded | unb)
    g0 = c.cf[rows, fjm.F_GAP]
    gapped = g0 > 0
    assert not np.any(bonded & gapped)
    # fractions: 3500 draws; 4 sd of a binomial proportion is < 0.034
    assert abs(bonded.mean() - 0.5) < 0.035
    assert abs((unb & ~gapped).mean() - 0.3) < 0.035  # slit, plus gapped drawn <= 0
    assert abs(np.mean(g0[gapped]) - 2.1e-6) < 0.15e-6  # N(2, 1) um truncated at 0: mean ~2.1
    assert np.allclose(c.cf[rows, fjm.F_RADIUS], LAM * R)
    ten = c.cf[rows, fjm.F_TENSILE]
    assert abs(ten.mean() / 10e6 - 1) < 0.02 and abs(ten.std() / 10e6 - 0.2) < 0.02
    assert np.all(c.cf[rows, fjm.F_ELEMENTS:] == 0.0)
    # touching linear contacts keep the packing force: g_r = -(1 - E_pack/E) overlap
    lin = np.setdiff1d(np.arange(c.count), rows)
    touching = lin[lin % 2 == 0]
    assert len(touching) == 1000
    assert np.allclose(c.cf[touching, fjm.F_REFERENCE_GAP], -(1 - 10 / EMOD_GPA) * 1e-6,
                       rtol=1e-6, atol=0)
    apart = lin[lin % 2 == 1]
    assert len(apart) and np.all(c.cf[apart, fjm.F_REFERENCE_GAP] == 0.0)
    assert MODEL.max_breaks(c.cf[:c.count], c.cs[:c.count]) == 4 * int(bonded.sum())
    with pytest.raises(ValueError, match="not live contacts"):
        MODEL.install(m, np.array([[0, 2]]), np.random.default_rng(0), 0.0)


def test_summary_forces_and_energy():
    """bond_summary (tension +), normal_forces (compression +) and strain_energy_j on a bent and
    stretched interface: E = F^2/(2 k_n 2 R_bar t) + (k_n I) theta^2 / 2 exactly (bonded)."""
    fi = Interface(fj_elements=4)
    u, th = 2e-7, 1e-4
    fn, _, m = fi.step(dun=u, dth=th)
    state, fbond = MODEL.bond_summary(fi.cf[:1], fi.cs[:1])
    assert state[0] == 3 and close(fbond[0], KN * AREA * u)
    assert MODEL.intact(fi.cf[:1], fi.cs[:1])[0]
    assert close(MODEL.normal_forces(fi.model)[0], -KN * AREA * u)
    e_ref = 0.5 * KN * AREA * u * u + 0.5 * KN * (2 / 3) * T * RBAR ** 3 * th * th
    assert close(MODEL.strain_energy_j(fi.model), e_ref, rtol=1e-10)
    lin = Interface(install=False, overlap=3e-6)
    _, fs, _ = lin.step(dus=1e-8)
    kn = disk_disk_normal_stiffness(R, R, EMOD_GPA * 1e9, T)
    assert close(MODEL.normal_forces(lin.model)[0], kn * 3e-6, rtol=1e-9)
    assert close(MODEL.strain_energy_j(lin.model),
                 0.5 * kn * 9e-12 + 0.5 * fs * fs / (kn / KRATIO), rtol=1e-9)
    st, _ = MODEL.bond_summary(lin.cf[:1], lin.cs[:1])
    assert st[0] == 0


# ---- a kernel-shaped caller (until the seam's engine lands) --------------------------------
@njit
def _kernel_pair(nsteps, dt, x, y, r, vx, vy, w, cf, cs, prm, t, ev, nev):
    """One contact (0, 1) driven as ``engine/kernel.ball_contacts`` drives a law: kinematics
    ``n``, overlap, ``l = R - overlap/2``, ``d(delta_n) = v_n dt``,
    ``d(delta_s) = [(v_j - v_i).t - (l_i w_i + l_j w_j)] dt``, ``d(theta) = (w_j - w_i) dt``;
    force on ``j`` ``fn n + fs t``, moments ``mz_j += M - l_j fs``, ``mz_i += -M - l_i fs``;
    positions then advance with the prescribed velocities. Returns the last step's loads."""
    fx = np.zeros(2)
    fy = np.zeros(2)
    mz = np.zeros(2)
    i, j = 0, 1
    for s in range(nsteps):
        fx[:] = 0.0
        fy[:] = 0.0
        mz[:] = 0.0
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        d = math.sqrt(dx * dx + dy * dy)
        nx = dx / d
        ny = dy / d
        overlap = r[i] + r[j] - d
        if overlap <= 0.0 and not persistent(cf, cs, 0):
            release(cf, cs, 0)
        else:
            li = r[i] - 0.5 * overlap
            lj = r[j] - 0.5 * overlap
            dvx = vx[j] - vx[i]
            dvy = vy[j] - vy[i]
            vn = dvx * nx + dvy * ny
            vs = -dvx * ny + dvy * nx - (li * w[i] + lj * w[j])
            pair = Pair(i, j, r[i], r[j], nx, ny, overlap, li, lj, vn * dt, vs * dt,
                        (w[j] - w[i]) * dt, x[i] + li * nx, y[i] + li * ny, t)
            fn, fs, mom, nev = interact(cf, cs, 0, pair, prm, EventLog(ev, nev, s, s * dt))
            fcx = fn * nx - fs * ny
            fcy = fn * ny + fs * nx
            fx[j] += fcx
            fy[j] += fcy
            fx[i] -= fcx
            fy[i] -= fcy
            mz[j] += mom - lj * fs
            mz[i] += -mom - li * fs
        for p in range(2):
            x[p] += vx[p] * dt
            y[p] += vy[p] * dt
    return fx, fy, mz, nev


def _pair_state(nr=4):
    fi = Interface(fj_elements=nr)
    return fi, np.array([0.0, 2 * R]), np.zeros(2), np.array([R, R])


@pytest.mark.slow
def test_kernel_shaped_t1_opening():
    """T1 through a kernel-shaped loop: j pulled off at 1 m/s for 1000 steps of 1 us (1 mm):
    2.32e7 N pulling j back (notes §8), the reaction on i, no moments."""
    fi, x, y, r = _pair_state()
    fx, fy, mz, nev = _kernel_pair(1000, 1e-6, x, y, r, np.array([0.0, 1.0]), np.zeros(2),
                                   np.zeros(2), fi.cf, fi.cs, fi.mat.law, T, fi.ev, 0)
    assert close(fx[1], -2.32e7, rtol=1e-9) and close(fx[0], 2.32e7, rtol=1e-9)
    assert abs(fy[1]) < 1e-6 and abs(mz[1]) < 1e-6 * 2.32e7 * RBAR and nev == 0


def test_kernel_shaped_t6_rocking():
    """T3/T6 through a kernel-shaped loop: opposite spins (no shear at the contact point) to a
    relative rotation of 0.4 rad: 7.733e4 N m restoring on j; after the strengths drop to 1e-20
    the tension half breaks and j still feels 3.867e4 N m and 1.16e7 N compression (notes §8)."""
    fi, x, y, r = _pair_state()
    w = np.array([-200.0, 200.0])  # rad/s: 1000 steps of 1 us -> theta = 0.4 rad
    fx, fy, mz, nev = _kernel_pair(1000, 1e-6, x, y, r, np.zeros(2), np.zeros(2), w,
                                   fi.cf, fi.cs, fi.mat.law, T, fi.ev, 0)
    assert close(fi.col("fj_rotation_rad"), 0.4, rtol=1e-12)
    assert close(mz[1], -7.733e4, rtol=1e-4) and close(mz[0], 7.733e4, rtol=1e-4)
    assert close(mz[1], -(2 / 3) * KN * T * RBAR ** 3 * 0.4, rtol=1e-9)
    fi.cf[0, fjm.F_TENSILE] = TINY
    fi.cf[0, fjm.F_COHESION] = TINY
    fx, fy, mz, nev = _kernel_pair(1, 1e-6, x, y, r, np.zeros(2), np.zeros(2), np.zeros(2),
                                   fi.cf, fi.cs, fi.mat.law, T, fi.ev, 0)
    assert nev == 2
    assert close(mz[1], -3.867e4, rtol=1e-4) and close(mz[1], -KN * T * RBAR ** 3 * 0.4 / 3,
                                                       rtol=1e-9)
    assert close(fx[1], 1.16e7, rtol=1e-9) and close(fx[0], -1.16e7, rtol=1e-9)


def test_element_integrals_stay_finite_for_vanishing_gaps():
    # a pair settling to rest drives its gaps geometrically to ~1e-170 m: the closed forms must
    # not underflow to 0/0 (a NaN that blew up a triaxial test), and must scale linearly
    from rocklab.contact.flat_joint import element_normal

    for ga, gb in ((-1.9e-172, 8.0e-168), (3.0e-170, -2.0e-171)):
        f, m = element_normal(ga, gb, False, 1e12, 1e-4, 1.0)
        f1, m1 = element_normal(ga * 1e160, gb * 1e160, False, 1e12, 1e-4, 1.0)
        assert math.isfinite(f) and math.isfinite(m)
        assert f == pytest.approx(f1 * 1e-160, rel=1e-9)
        assert m == pytest.approx(m1 * 1e-160, rel=1e-9)
