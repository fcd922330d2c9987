"""Issue 29 item 3/4: PFC-grade figures and their derived quantities, and the frame sampling."""
import math

import numpy as np
import pytest

from rocklab.labtests.base import Frame, FrameSampler, TestResult
from rocklab.results import derived
from rocklab.results.figures import (plot_brazilian_load, plot_failure_pattern, plot_mohr,
                                     plot_rose, plot_run, plot_ucs_curves)


def _fig_ax(polar=False):
    from matplotlib.figure import Figure

    return Figure().add_subplot(projection="polar" if polar else None)


def test_crack_geometry_is_across_the_bond(make_frame):
    """A bond between horizontal neighbours cracks as a vertical segment through the contact
    point, of width 2 lambda min(R1, R2); so an axial split is a vertical line of cracks."""
    fr = make_frame("end", 100, 0.01)
    # particles 0 and 10 are horizontal neighbours (x differs, y equal) in the fake grid
    i, j = 0, 10
    assert fr.y[i] == fr.y[j] and fr.x[j] > fr.x[i]
    cr = {"particle_i": np.array([i]), "particle_j": np.array([j]), "mode": np.array([1]),
          "step": np.array([50])}
    g = derived.crack_geometry(cr, fr, lam=1.3)
    assert g["orientation_deg"][0] == pytest.approx(90.0)
    assert g["x0"][0] == pytest.approx(g["x1"][0])  # vertical
    assert abs(g["y1"][0] - g["y0"][0]) == pytest.approx(2 * 1.3 * fr.radius[0])
    assert g["cx"][0] == pytest.approx(0.5 * (fr.x[i] + fr.x[j]))
    assert len(derived.crack_geometry(cr, fr, up_to_step=10)["mode"]) == 0
    assert derived.bond_radius_multiplier({"material": {"pb_radius_multiplier": 1.3}}) == 1.3
    assert derived.bond_radius_multiplier({"material": {"fj_radius_multiplier": 0.8}}) == 0.8
    assert derived.bond_radius_multiplier({}) == 1.0


def _ucs_like(n=200):
    eps = np.linspace(0, 0.01, n)
    peak_at = 0.006
    sig = np.where(eps <= peak_at, 60.0 * np.sin(0.5 * math.pi * eps / peak_at),
                   60.0 - 4000.0 * (eps - peak_at))
    # lateral: linear (nu 0.25) then accelerating dilation from 0.003 on
    lat = -0.25 * eps - np.where(eps > 0.003, 300.0 * (eps - 0.003) ** 2, 0.0)
    cracks = np.where(eps > 0.002, np.floor((eps - 0.002) * 1e5), 0.0)
    c = {"axial_strain": eps, "axial_stress_mpa": sig, "lateral_strain": lat,
         "n_cracks_tensile": cracks, "n_cracks_shear": 0 * cracks}
    return TestResult("ucs", {"poisson_from": "side_gauges"}, c, {"ucs_mpa": 60.0,
                                                                   "poisson": 0.25})


def test_thresholds_ci_from_crack_count_cd_from_volumetric_reversal():
    t = _ucs_like()
    eps = t.curves["axial_strain"]
    ev, src = derived.volumetric_strain(t)
    np.testing.assert_allclose(ev, eps + t.curves["lateral_strain"])  # 2D: eps_a + eps_l
    assert src == "side gauges"
    th = derived.stress_thresholds(t)
    # CI: the first point with a crack (count >= max(1, 1 % of the count at the peak))
    k_peak = int(np.argmax(t.curves["axial_stress_mpa"]))
    n = t.curves["n_cracks_tensile"]
    first = int(np.nonzero(n[: k_peak + 1] >= max(1.0, 0.01 * n[k_peak]))[0][0])
    assert th["ci_mpa"] == pytest.approx(t.curves["axial_stress_mpa"][first])
    # CD: where eps_v = 0.75 eps - 300 (eps - 0.003)^2 peaks: eps = 0.003 + 0.75/600
    j = int(np.argmax(ev[: k_peak + 1]))
    assert eps[j] == pytest.approx(0.003 + 0.75 / 600, abs=1e-4)
    assert th["cd_mpa"] == pytest.approx(t.curves["axial_stress_mpa"][j])
    assert th["ci_mpa"] < th["cd_mpa"] < th["peak_mpa"]
    ax = plot_ucs_curves(t, _fig_ax())
    labels = ax.get_legend_handles_labels()[1]
    assert any(lab.startswith("peak: UCS = 60") for lab in labels)
    assert any(lab.startswith("CI (crack count)") for lab in labels)
    assert any(lab.startswith("CD (εv reversal)") for lab in labels)
    assert any(lab.startswith("E = σ50/ε50") for lab in labels)
    assert any(lab.startswith("volumetric strain") for lab in labels)


def test_no_reversal_no_cd():
    t = _ucs_like()
    t.curves["lateral_strain"] = -0.1 * t.curves["axial_strain"]
    assert math.isnan(derived.stress_thresholds(t)["cd_mpa"])


def test_brazilian_load_matches_the_reported_ts():
    """P [kN/m] = sigma D 1e3, sigma_t = 2 P/(pi D t): the TS brazilian.py reports."""
    d, t_m = 0.02, 1.0
    eps = np.linspace(0, 0.005, 50)
    sig = 10.7 * np.sin(np.linspace(0, 0.9 * math.pi, 50))  # P/(D t) [MPa], as the test records
    k = int(np.argmax(sig))
    p_n = sig[k] * 1e6 * d * t_m
    summ = {"tensile_strength_mpa": 2 * p_n / (math.pi * d * t_m) / 1e6,
            "peak_load_kn_per_m": p_n / t_m / 1e3}
    res = TestResult("brazilian", {}, {"axial_strain": eps, "axial_stress_mpa": sig}, summ)
    b = derived.brazilian_load(res)
    assert b["diameter_mm"] == pytest.approx(20.0)
    assert b["peak_load_kn_per_m"] == pytest.approx(summ["peak_load_kn_per_m"])
    assert b["tensile_strength_from_curve_mpa"] == pytest.approx(summ["tensile_strength_mpa"])
    assert summ["tensile_strength_mpa"] == pytest.approx(2 * 10.7 * np.max(np.sin(
        np.linspace(0, 0.9 * math.pi, 50))) / math.pi)  # 6.8, not the curve's 10.7
    np.testing.assert_allclose(b["displacement_mm"], eps * 20.0)
    ax = plot_brazilian_load(res, _fig_ax())
    assert ax.get_xlabel().startswith("diametral displacement [mm]")
    assert ax.get_ylabel() == "load P per unit thickness [kN/m]"
    assert any(f"σt = 2P/(πDt) = {summ['tensile_strength_mpa']:.4g} MPa" in lab
               for lab in ax.get_legend_handles_labels()[1])


def test_rose_and_mohr(make_run):
    run = make_run()
    ax = plot_rose(run.tests[0], _fig_ax(polar=True))
    assert "12 cracks" in ax.get_title()
    tri = run.tests[1]
    ax = plot_mohr(tri, _fig_ax(), summary={"friction_angle_deg": 30.0, "cohesion_mpa": 10.0},
                   ucs_mpa=50.0)
    labels = ax.get_legend_handles_labels()[1]
    assert sum("σ₃ =" in lab for lab in labels) == 4  # 3 confinements + the UCS circle
    assert any(lab.startswith("Mohr–Coulomb τ = C + σ tan θ: θ = 30.0°") for lab in labels)


@pytest.mark.slow
def test_plot_run_writes_the_new_figures(tmp_path, make_run):
    run = make_run()
    names = {p.name for p in plot_run(run, tmp_path, formats=("svg",))}
    for stem in ("0_ucs_stress_strain", "0_ucs_failure_frames", "0_ucs_rose",
                 "1_triaxial_mohr", "1_triaxial_envelope"):
        assert f"{stem}.svg" in names


def test_frames_around_peak(make_run):
    ucs = make_run().tests[0]
    labels = [f.label for f in derived.frames_around_peak(ucs)]
    assert labels == ["f1", "peak", "end"]


class _FakeModel:
    step = 0


def test_frame_sampler_gives_n_frames_at_regular_strain(monkeypatch):
    def capture(cls, model, label, strain):
        z = np.zeros(1)
        return Frame(label, model.step, float(strain), z, z, z, z, z, z, z.astype(int),
                     z.astype(int), z.astype(np.int8), z)

    monkeypatch.setattr(Frame, "capture", classmethod(capture))
    for n, end in ((4, 0.0061), (7, 0.0123), (2, 0.004), (1, 0.004), (0, 0.004)):
        model = _FakeModel()
        s = FrameSampler(n, model)
        for k, eps in enumerate(np.arange(1, 400) * end / 400):  # 400 measurements
            model.step = k
            s.offer(model, float(eps))
        frames = s.finish(model, end)
        assert len(frames) == n
        if n >= 2:
            assert frames[0].label == "start" and frames[-1].label == "end"
            strains = np.array([f.axial_strain for f in frames])
            target = np.arange(n) * end / (n - 1)
            # within a quarter interval of regular (the candidate spacing)
            assert np.max(np.abs(strains - target)) <= 0.25 * end / (n - 1) + 1e-12
            assert len(s.pool) <= 4 * n + 2
