"""The 3D UCS of a bonded cylinder and the 3D Brazilian (issue 31 item 3, first part): the curve,
E and nu at half the peak, TS = 2P/(pi D t), and the exact scalings the 2D UCS is held to
(tests/labtests/test_labtests.py), on a 6 x 12 mm cylinder of 752 spheres and an 8 x 4 mm disk of
454 (parallel bond, installation gap 0.1 mean radii)."""
from __future__ import annotations

import numpy as np
import pytest

from rocklab.contact.parallel_bond3d import MODEL as PB3
from rocklab.genesis.specimen3d import Specimen3, Specimen3Spec, get_specimen3
from rocklab.labtests.brazilian import SPLIT_DROP, first_peak
from rocklab.labtests.ucs3d import (Triaxial3Params, UCS3Params, run_brazilian3, run_triaxial3,
                                    run_ucs3)

BASE = dict(emod_gpa=20.0, kratio=2.0, pb_emod_gpa=20.0, pb_kratio=2.0, pb_tensile_mpa=30.0,
            strength_ratio=1.5, friction=0.5, pb_friction_angle_deg=30.0,
            pb_radius_multiplier=1.0)


def initial_modulus_gpa(r: dict) -> float:
    """The slope of the curve up to 30 % of the peak [GPa]."""
    st, e = r["axial_stress_mpa"], r["axial_strain"]
    k = int(np.argmax(st))
    m = (st > 0) & (st <= 0.3 * st[k]) & (np.arange(len(st)) < k)
    return float(np.polyfit(e[m], st[m], 1)[0] / 1e3)


@pytest.fixture(scope="module")
def runs():
    specimen = get_specimen3(Specimen3Spec(shape="cylinder", diameter_mm=6, length_mm=12,
                                           installation_gap_ratio=0.1, seed=1))
    variants = {"base": {}, "stiff": {"emod_gpa": 40.0, "pb_emod_gpa": 40.0},
                "strong": {"pb_tensile_mpa": 45.0}}
    return {name: run_ucs3(specimen, PB3.material(PB3.Params(**dict(BASE, **upd))),
                           UCS3Params())
            for name, upd in variants.items()}


@pytest.mark.slow
def test_the_curve_rises_to_a_peak_and_the_post_peak_rule_stops_it(runs):
    r = runs["base"]
    st, e, lat = r["axial_stress_mpa"], r["axial_strain"], r["lateral_strain"]
    k = int(np.argmax(st))
    assert 0 < k < len(st) - 1 and st[k] == r["ucs_mpa"] > 0
    assert np.all(np.diff(e) > 0)  # the platens close throughout
    # stopped by the post-peak rule (below 0.7 of the peak after cracking), not the hard stop
    assert st[-1] < 0.7 * st[k] and e[-1] < UCS3Params().max_axial_strain
    assert r["n_cracks"] > 0
    # the specimen bulges: lateral strain (compression positive) falls below zero while loaded
    assert np.all(lat[1:k + 1] < 0)
    # nu of a bonded sphere model lies below its 3D ceiling of 1/4 (Zhao et al., IJNAMG 2018);
    # measured 0.179 (seed 1) and 0.169 (seed 2) (2026-12-25, the 3D loop without 'reassoc')
    assert 0.0 < r["poisson"] < 0.25


@pytest.mark.slow
def test_modulus_scales_with_both_moduli(runs):
    # as in 2D: doubling E_c and E_bar doubles every stiffness; measured on seeds 1 and 2
    # (2026-12-25, the 3D loop without 'reassoc'): initial modulus ratio 1.981 / 1.979 (2D bound
    # 2 %), E at half the peak 1.982 / 1.981 (2D bound 5 %), UCS 1.022 / 0.993 (2D bound: the
    # seed band, 20 %)
    base, stiff = runs["base"], runs["stiff"]
    assert initial_modulus_gpa(stiff) / initial_modulus_gpa(base) == pytest.approx(2.0, rel=0.02)
    assert stiff["young_gpa"] / base["young_gpa"] == pytest.approx(2.0, rel=0.05)
    assert stiff["ucs_mpa"] / base["ucs_mpa"] == pytest.approx(1.0, rel=0.20)


@pytest.mark.slow
def test_strength_scales_with_bond_strength(runs):
    # bond strengths x 1.5: UCS x 1.5 (measured 1.522 / 1.551 on seeds 1 / 2; the 2D bound,
    # 6 %), E at half the peak unchanged (1.0078 / 1.0075; 2D bound 2 %)
    base, strong = runs["base"], runs["strong"]
    assert strong["ucs_mpa"] / base["ucs_mpa"] == pytest.approx(1.5, rel=0.06)
    assert strong["young_gpa"] / base["young_gpa"] == pytest.approx(1.0, rel=0.02)


def test_a_non_cylinder_is_refused():
    empty = np.zeros(0)
    specimen = Specimen3(Specimen3Spec(shape="prism", width_mm=5, depth_mm=5, length_mm=8),
                         empty, empty, empty, empty, np.zeros((0, 2), dtype=np.int64),
                         (5e-3, 5e-3, 8e-3), {})
    with pytest.raises(ValueError, match="a cylinder needed"):
        run_ucs3(specimen, PB3.material(PB3.Params(**BASE)))


@pytest.fixture(scope="module")
def brazilian():
    disk = get_specimen3(Specimen3Spec(shape="disk3d", diameter_mm=8, installation_gap_ratio=0.1,
                                       seed=1))
    return {name: run_brazilian3(disk, PB3.material(PB3.Params(**dict(BASE, **upd))))
            for name, upd in (("base", {}), ("strong", {"pb_tensile_mpa": 45.0}))}


@pytest.mark.slow
def test_the_brazilian_strength_is_2p_over_pi_d_t_and_scales_with_the_bonds(brazilian):
    r = brazilian["base"]
    disk = r["axial_stress_mpa"]  # P / (D t) [MPa]
    split = first_peak(disk, SPLIT_DROP)[0]  # the load at the split (the maximum: one peak)
    assert r["tensile_strength_mpa"] == pytest.approx(2.0 * split / np.pi, rel=1e-12)
    assert r["tensile_strength_mpa"] > 0 and r["n_cracks"] > 0
    assert disk[-1] < 0.7 * disk.max()  # stopped by the post-peak rule
    # bond strengths x 1.5: TS x 1.5; measured 1.468 / 1.514 on seeds 1 / 2 of this 450-sphere
    # disk (2026-12-25, the 3D loop without 'reassoc'), inside the 6 % the 2D UCS scaling is
    # held to
    ratio = brazilian["strong"]["tensile_strength_mpa"] / r["tensile_strength_mpa"]
    assert ratio == pytest.approx(1.5, rel=0.06)


def test_a_brazilian_needs_a_disk3d():
    empty = np.zeros(0)
    specimen = Specimen3(Specimen3Spec(shape="cylinder", diameter_mm=6), empty, empty, empty,
                         empty, np.zeros((0, 2), dtype=np.int64), (6e-3, 12e-3), {})
    with pytest.raises(ValueError, match="a disk3d needed"):
        run_brazilian3(specimen, PB3.material(PB3.Params(**BASE)))


@pytest.mark.slow
def test_triaxial_peaks_rise_with_confinement_and_the_facets_hold_it(runs):
    specimen = get_specimen3(Specimen3Spec(shape="cylinder", diameter_mm=6, length_mm=12,
                                           installation_gap_ratio=0.1, seed=1))
    r = run_triaxial3(specimen, PB3.material(PB3.Params(**BASE)),
                      Triaxial3Params(confining_mpa=(2.0, 10.0)))
    low, high = r["sigma1_peak_mpa"]
    # measured 71.7 and 97.0 MPa (and 81.5 at 5 MPa: theta 31.2 deg, C 18.5 MPa over the three);
    # the UCS of the same specimen is 53.1 MPa (2026-12-25, the 3D loop without 'reassoc')
    assert high > low > runs["base"]["ucs_mpa"]
    assert 0.0 < r["friction_angle_deg"] < 90.0 and r["cohesion_mpa"] > 0.0
    for sigma3 in (2.0, 10.0):
        stage = {k[len(f"c{sigma3:g}_"):]: v for k, v in r.items()
                 if k.startswith(f"c{sigma3:g}_")}
        k = int(np.argmax(stage["axial_stress_mpa"]))
        # the confinement was held: the facets' stress at the peak within 5 % of sigma_3
        assert stage["lateral_stress_mpa"][k] == pytest.approx(sigma3, rel=0.05)
        assert stage["n_cracks"] > 0


def test_a_triaxial_needs_a_cylinder():
    empty = np.zeros(0)
    specimen = Specimen3(Specimen3Spec(shape="disk3d", diameter_mm=8), empty, empty, empty,
                         empty, np.zeros((0, 2), dtype=np.int64), (8e-3, 4e-3), {})
    with pytest.raises(ValueError, match="a cylinder needed"):
        run_triaxial3(specimen, PB3.material(PB3.Params(**BASE)))
