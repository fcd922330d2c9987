"""The unattended calibrator's surrogate search (issue 28) on a synthetic twin: a simulator
whose responses are known closed forms of the micro-parameters and the installation gap, with
packing-seed scatter and a size effect between the search and the verification geometry. No
engine run: the real-engine twins are validation/calibration/twins (the lab tests they cost
are benchmarks, not tests)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rocklab.analysis.calibration as calmod
from rocklab.analysis.calibration import CalibrationOptions, Calibrator, errors_percent
from rocklab.analysis.calibration_twin import (HIDDEN, fake_seed, gap_graded_twin,
                                               graded_targets, hidden_material, twin_properties)
from rocklab.analysis.surrogate import responses_of, strength_factor, worst_error

def test_the_worst_error_is_the_balanced_strength_error_and_the_shape_errors():
    targets = {"ucs_mpa": 100.0, "tensile_strength_mpa": 10.0, "poisson": 0.25,
               "friction_angle_deg": 40.0}
    # UCS/TS 12.5 where 10 is measured: q = (1, 0.8) -> balanced error 0.2 / 1.8
    r = {"poisson": np.array(0.25), "friction_angle_deg": np.array(45.0),
         "log_ucs_over_ts": np.array(math.log(12.5))}
    assert float(worst_error(r, targets, list(targets))) == pytest.approx(0.125)  # theta
    assert float(worst_error(dict(r, friction_angle_deg=np.array(40.0)), targets,
                             list(targets))) == pytest.approx(0.2 / 1.8)
    # the balanced UCS: 2 / (1 + 0.8) of the target, TS then 0.8 x that of its target
    assert strength_factor({k: float(v) for k, v in r.items()}, targets, list(targets)) == \
        pytest.approx(2 / 1.8)
    resp = responses_of({"ucs_mpa": 120.0, "young_gpa": 30.0}, {"emod_gpa": 20.0,
                                                                 "pb_tensile_mpa": 60.0},
                        "emod_gpa", "pb_tensile_mpa")
    assert resp == {"log_e_per_modulus": pytest.approx(math.log(1.5)),
                    "log_ucs_per_strength": pytest.approx(math.log(2.0))}


@pytest.mark.slow
def test_the_surrogate_finds_a_hidden_twin_at_the_verification_geometry(monkeypatch):
    monkeypatch.setattr(calmod, "_evaluate_seed", fake_seed)
    hidden = hidden_material()
    # the measured rock: the twin at the verification geometry (20 mm), on seeds 101-103 the
    # calibrator never uses
    runs = [twin_properties(hidden, HIDDEN["gap"], 16.0, s) for s in (101, 102, 103)]
    targets = {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
    log = []
    opts = CalibrationOptions(seeds=(1, 2), fidelity="tiny", verify_fidelity="fast",
                              verify_iterations=3, tolerance_percent=5.0)
    res = Calibrator(targets, opts, log=log.append).run()
    ver = res.verified
    assert ver is not None and ver.fidelity == "fast"
    errors = errors_percent(ver.mean, targets)
    assert max(abs(e) for e in errors.values()) <= 5.0, (errors, log)
    assert res.converged and res.unreachable == ()
    # the installation gap was searched like a micro-parameter (the properties, not the
    # parameters, are what a calibration can promise: within 5 % several points qualify)
    gaps = {round(e.genesis["installation_gap_ratio"], 6) for e in res.history}
    assert len(gaps) > 10 and 0.001 <= ver.genesis["installation_gap_ratio"] <= 0.6
    # the design (4 points per searched parameter: 16), 3 batches of 4, the optimum, then the
    # verifications: all counted
    search = [e for e in res.history if e.stage == "search"]
    assert len(search) == 16 + 12 + 1
    assert res.n_simulated_tests == sum(e.n_tests for e in res.history)


@pytest.mark.slow
def test_a_target_outside_the_designs_reach_is_named_and_does_not_decide(monkeypatch):
    monkeypatch.setattr(calmod, "_evaluate_seed", fake_seed)
    # nu 0.6: above anything the twin gives over the searched box (at most ~0.33)
    targets = {"ucs_mpa": 150.0, "young_gpa": 25.0, "poisson": 0.6,
               "tensile_strength_mpa": 12.0}
    opts = CalibrationOptions(seeds=(1,), fidelity="tiny", max_iterations=12,
                              verify_fidelity=None)
    res = Calibrator(targets, opts, log=lambda m: None).run()
    note = {n["target"]: n for n in res.reachability}["poisson"]
    assert not note["reachable"] and note["reach_range"][1] < 0.6
    assert res.unreachable == ("poisson",)
    # the others are still met (E exactly, the strengths balanced)
    err = errors_percent(res.final.mean, targets)
    assert abs(err["young_gpa"]) < 5.0 and abs(err["ucs_mpa"]) < 5.0


def test_a_missed_target_comes_with_its_trade_off_front(monkeypatch):
    """Where a target is out of reach the answer is a front, not one point (issue 28 item 4):
    nu 0.6 cannot be met; the front trades nu's error against the worst of the others."""
    monkeypatch.setattr(calmod, "_evaluate_seed", fake_seed)
    targets = {"ucs_mpa": 150.0, "young_gpa": 25.0, "poisson": 0.6, "tensile_strength_mpa": 12.0}
    opts = CalibrationOptions(seeds=(1,), fidelity="tiny", max_iterations=12,
                              verify_fidelity=None)
    res = Calibrator(targets, opts, log=lambda m: None).run()
    front = res.tradeoff["poisson"]
    assert 2 <= len(front) <= 12
    own = [p["target_error_percent"] for p in front]
    rest = [p["others_worst_percent"] for p in front]
    # along the front one error falls as the other rises
    assert own == sorted(own) and rest == sorted(rest, reverse=True)
    assert set(front[0]["point"]) == {"kratio", "strength_ratio", "pb_friction_angle_deg",
                                      "installation_gap_ratio"}


def _two_families(spec_data: dict, store=None) -> dict:
    """The parallel bond is the twin; a flat joint whose nu stays at 0.12 whatever its
    parameters (the twin's is about 0.2) cannot reach it."""
    material = dict(spec_data["material"])
    if material["model"] == "parallel_bond":
        return fake_seed(spec_data)
    rect = spec_data["specimens"]["rect"]
    as_pb = {"kratio": material["kratio"], "emod_gpa": material["emod_gpa"],
             "strength_ratio": material["fj_cohesion_mpa"] / material["fj_tensile_mpa"] / 5.0,
             "pb_friction_angle_deg": 40.0 * material["friction"],
             "pb_tensile_mpa": material["fj_tensile_mpa"]}
    props = twin_properties(as_pb, rect.get("installation_gap_ratio", 1e-3), rect["width_mm"],
                            spec_data["run"]["seed"])
    return dict(props, poisson=0.12)


def test_model_auto_compares_the_families_designs_and_goes_on_with_one(monkeypatch):
    """--model auto on one budget (issue 28): both families get the same design, the one whose
    surrogate predicts the lower worst error continues alone (batches, optimum); the other
    spends its design only."""
    from rocklab.analysis.calibration import choose_family

    monkeypatch.setattr(calmod, "_evaluate_seed", _two_families)
    hidden = hidden_material()
    targets = twin_properties(hidden, HIDDEN["gap"], 16.0, 101)
    opts = CalibrationOptions(seeds=(1,), fidelity="tiny", max_iterations=24,
                              verify_fidelity=None)
    cals = {m: Calibrator(targets, opts.model_copy(update={"model": m}), log=lambda m: None)
            for m in ("parallel_bond", "flat_joint")}
    log = []
    chosen, rows = choose_family(cals, log=log.append)
    assert chosen == "parallel_bond"
    by = {r["model"]: r for r in rows}
    assert by["parallel_bond"]["chosen"] and not by["flat_joint"]["chosen"]
    # one budget: the same design size for both (4 per searched parameter, 4 parameters)
    assert by["parallel_bond"]["design_points"] == by["flat_joint"]["design_points"] == 16
    # UCS, Brazilian and three triaxial stages on one seed per design point
    assert by["flat_joint"]["n_tests"] == 16 * 5
    assert "poisson" in by["flat_joint"]["unreachable"]
    assert by["flat_joint"]["predicted_worst_percent"] > 20.0 > \
        by["parallel_bond"]["predicted_worst_percent"]
    assert "parallel_bond goes on alone" in log[0]
    res = cals[chosen].finish()
    assert len([e for e in res.history if e.stage == "search"]) > 16  # batches and optimum
    assert len(cals["flat_joint"]._state.history) == 16
    assert max(abs(v) for v in errors_percent(res.final.mean, targets).values()) < 5.0


class _FlatSurrogate:
    """A surrogate whose mean is one value everywhere with a given predictive sd (the fitted
    white noise of one evaluation included, as scikit-learn's ``return_std`` gives it)."""

    def __init__(self, mean: dict, sd: dict):
        self.mean, self.sd = mean, sd

    def predict(self, z):
        n = len(z)
        return ({k: np.full(n, v) for k, v in self.mean.items()},
                {k: np.full(n, self.sd[k]) for k in self.mean})


def _design_point(poisson: float) -> calmod.Evaluation:
    return calmod.Evaluation(params={}, mean={"poisson": poisson, "ucs_mpa": 100.0,
                                              "tensile_strength_mpa": 10.0, "young_gpa": 20.0},
                             spread={}, per_seed=[{}], n_tests=1, wall_s=0.0)


@pytest.mark.parametrize("sd, reachable", [(0.02, True), (0.001, False)])
def test_the_reach_has_a_noise_margin_of_the_surrogates_predictive_band(sd, reachable):
    """One-seed design points scatter: a target outside the range of the surrogate's mean but
    inside its 95 % predictive band is reachable (1.96 sd); with a tight band it is not. Design
    points at nu 0.20-0.22 and the surrogate's mean 0.21: nu 0.25 lies beyond 0.22 x 1.05 =
    0.231 (the tolerance), and within 0.21 + 1.96 x 0.02 = 0.249 widened by 5 % (0.262)."""
    cal = Calibrator({"poisson": 0.25, "ucs_mpa": 100.0}, CalibrationOptions(
        seeds=(1,), fidelity="tiny", verify_fidelity=None), log=lambda m: None)
    cal.unreachable = set()  # as explore() sets it before the reach is measured
    space = [("kratio", 1.0, 3.0)] * 2
    history = [_design_point(0.20 + 0.02 * i / 7) for i in range(8)]
    notes = cal._reach(_FlatSurrogate({"poisson": 0.21}, {"poisson": sd}), history, space)
    note = {n["target"]: n for n in notes}["poisson"]
    assert note["reach_range"] == [pytest.approx(0.20), pytest.approx(0.22)]
    assert note["reach_band"][1] == pytest.approx(max(0.22, 0.21 + calmod.REACH_Z * sd))
    assert note["reachable"] is reachable
    assert ("poisson" in cal.unreachable) is (not reachable)


def test_a_measured_point_better_than_the_optimum_is_the_one_verified(monkeypatch):
    """Where the surrogate's optimum, once evaluated, does worse than a point the search
    measured (same seeds, same fidelity), the verification starts at that point with its
    exact scalings. The surrogate is made wrong here: its 'optimum' is a corner of the box."""
    monkeypatch.setattr(calmod, "_evaluate_seed", fake_seed)
    hidden = hidden_material()
    targets = twin_properties(hidden, HIDDEN["gap"], 8.0, 101)
    real = Calibrator._best_point

    def corner(self, sur, keys):
        u, _, _ = real(self, sur, keys)
        u = np.zeros_like(u)  # the lower corner: far from the twin
        mean, _ = sur.predict(u[None, :])
        return u, {k: float(v[0]) for k, v in mean.items()}, 1.0

    monkeypatch.setattr(Calibrator, "_best_point", corner)
    log = []
    opts = CalibrationOptions(seeds=(1,), fidelity="tiny", verify_fidelity="tiny",
                              max_iterations=16, verify_iterations=0)
    res = Calibrator(targets, opts, log=log.append).run()
    search = [e for e in res.history if e.phase in ("design", "batch")]
    optimum = next(e for e in res.history if e.phase == "optimum")
    best = min(search, key=lambda e: e.score)
    assert best.score < optimum.score
    assert any("the verification starts at point" in m for m in log), log
    ver = res.verified
    # the verified point is the best measured one's shape and genesis, at its scalings
    assert ver.genesis == best.genesis
    for k in ("kratio", "strength_ratio", "pb_friction_angle_deg"):
        assert ver.params[k] == pytest.approx(best.params[k])
    assert ver.score < optimum.score


def graded_seed(spec_data: dict, store=None) -> dict:
    """The twin with a size effect that grows with the specimen: none at tiny (8 mm wide), 5/8
    of it at fast (16 mm), all of it at the paper's 40 mm (nu +0.04, UCS/TS x1.15, theta +4
    deg), so a fast rung sits between the search and the target geometry."""
    rect = spec_data["specimens"]["rect"]
    grade = (1.0 - 8.0 / rect["width_mm"]) / (1.0 - 8.0 / 40.0)
    props = fake_seed(dict(spec_data, specimens=dict(spec_data["specimens"],
                                                      rect=dict(rect, width_mm=8.0))))
    theta = props["friction_angle_deg"] + 4.0 * grade
    sq = lambda t: math.sqrt((1 + math.sin(math.radians(t))) / (1 - math.sin(math.radians(t))))
    return dict(props, poisson=props["poisson"] + 0.04 * grade,
                tensile_strength_mpa=props["tensile_strength_mpa"] / (1.0 + 0.15 * grade),
                friction_angle_deg=theta,
                cohesion_mpa=props["cohesion_mpa"] * sq(props["friction_angle_deg"]) / sq(theta))


@pytest.mark.slow
def test_the_corrections_iterate_at_the_bridge_rung_before_the_target_geometry(monkeypatch):
    """--bridge auto (issue 28 item 1, the cost of the multi-fidelity correction): a search at
    tiny verified at a 40 mm data set first corrects at fast, where a seed is cheap, and the
    answer is the target geometry's, within the tolerance."""
    monkeypatch.setattr(calmod, "_evaluate_seed", graded_seed)
    hidden = hidden_material()
    sizes = (40.0, 80.0, 40.0)

    def at_target(seed):
        return graded_seed({"specimens": {"rect": {"width_mm": sizes[0],
                                                   "installation_gap_ratio": HIDDEN["gap"]}},
                            "material": hidden, "run": {"seed": seed}})

    runs = [at_target(s) for s in (101, 102, 103)]
    targets = {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
    opts = CalibrationOptions(seeds=(1, 2), fidelity="tiny", verify_fidelity="dataset",
                              verify_sizes_mm=sizes, verify_iterations=3,
                              tolerance_percent=5.0)
    assert opts.bridge_geometry().name == "fast"
    log = []
    cal = Calibrator(targets, opts, log=log.append)
    res = cal.run()
    stages = [(e.stage, e.fidelity) for e in res.history if e.stage != "search"]
    bridge = [s for s in stages if s[0] == "bridge"]
    verify = [s for s in stages if s[0] == "verify"]
    # the bridge ran at fast before any verification, and the verification at the data set's
    assert bridge and all(f == "fast" for _, f in bridge) and len(bridge) <= 3
    assert verify and all(f == "dataset" for _, f in verify)
    assert stages.index(verify[0]) > stages.index(bridge[-1])
    # the bridge only steers: it keeps the first verification's (worker-full) seeds, and stops
    # once its means are within the tolerance
    bridges = [e for e in res.history if e.stage == "bridge"]
    assert all(e.seeds == (1, 2) for e in bridges)
    assert all(max(abs(x) for x in errors_percent(e.mean, targets).values()) > 5.0
               for e in bridges[:-1])
    ver = res.verified
    assert ver is not None and ver.fidelity == "dataset"
    errors = errors_percent(ver.mean, targets)
    assert max(abs(e) for e in errors.values()) <= 5.0, (errors, log)
    assert any(line.startswith("bridge 1 (fast)") or "bridge 1 (fast)" in line for line in log)
    # the bridge's two-seed points give its offset a gradient only once one of them has not
    # improved on the rung's best (after the exact scalings)
    scaled = [cal._scaled_score(e) for e in bridges]
    corrections = [line for line in log if "bridge correction" in line]
    for k, line in enumerate(corrections):
        if "the offset's gradient" in line:
            assert any(scaled[j] >= min(scaled[:j]) for j in range(1, k + 1)), (scaled, line)
    # the cost record counts the bridge apart
    cost = calmod.cost_record(res)
    assert cost["by_stage"].get("bridge", 0) > 0 and cost["by_fidelity"]["fast"] > 0


def test_the_bridge_rung_resolves_from_the_search_and_the_target_geometry():
    from pydantic import ValidationError

    big = dict(verify_fidelity="dataset", verify_sizes_mm=(40.0, 80.0, 40.0))
    assert CalibrationOptions(fidelity="tiny", **big).bridge_geometry().name == "fast"
    # no rung between: a search at fast, a verification at fast, or none asked for
    assert CalibrationOptions(fidelity="fast", **big).bridge_geometry() is None
    assert CalibrationOptions(fidelity="tiny", verify_fidelity="fast").bridge_geometry() is None
    assert CalibrationOptions(fidelity="tiny", bridge_fidelity=None, **big) \
        .bridge_geometry() is None
    assert CalibrationOptions(fidelity="tiny", verify_fidelity=None).bridge_geometry() is None
    assert CalibrationOptions(fidelity="tiny", bridge_fidelity="standard", **big) \
        .bridge_geometry().name == "standard"
    with pytest.raises(ValidationError, match="must be auto, none or one of"):
        CalibrationOptions(bridge_fidelity="huge")


def noisy_nu_seed(spec_data: dict, store=None) -> dict:
    """The twin with nu 8 % above and below its value on odd and even packing seeds (the seed sd
    of a flat joint's nu at the paper's geometry is ~8 %), the rest as fake_seed."""
    props = fake_seed(spec_data)
    sign = 1.0 if spec_data["run"]["seed"] % 2 else -1.0
    return dict(props, poisson=props["poisson"] * (1.0 + 0.08 * sign))


@pytest.mark.slow
def test_no_correction_is_made_that_the_seed_scatter_could_not_tell_apart(monkeypatch):
    """A verification within the tolerance on every mean, at max_seeds, whose interval the seed
    scatter keeps wider than the tolerance: the calibrator stops there (and says so) instead of
    spending its remaining corrections on noise; it does not call that converged."""
    monkeypatch.setattr(calmod, "_evaluate_seed", noisy_nu_seed)
    hidden = hidden_material()
    runs = [twin_properties(hidden, HIDDEN["gap"], 16.0, s) for s in (101, 102, 103)]
    targets = {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
    log = []
    opts = CalibrationOptions(seeds=(1, 2), fidelity="tiny", verify_fidelity="fast",
                              verify_iterations=3, tolerance_percent=5.0, max_seeds=4)
    res = Calibrator(targets, opts, log=log.append).run()
    verify = [e for e in res.history if e.stage == "verify"]
    stops = [line for line in log if "could not be told from that noise" in line]
    # nu's seed sd is ~9 % of its mean over 4 seeds, so its 95 % half-width is ~9 %: the
    # tolerance cannot hold on it; the calibrator stops at the first verification whose means
    # are all within 5 %, with the seeds at max_seeds, and does not call it converged
    assert len(stops) == 1 and not res.converged, log
    assert len(verify) < 4 and len(verify[-1].seeds) == 4
    assert res.history[-1] is verify[-1]
    errors = errors_percent(verify[-1].mean, targets)
    assert max(abs(e) for e in errors.values()) <= 5.0


@pytest.mark.slow
def test_the_corrections_move_in_a_trust_region_exact_at_its_centre(monkeypatch):
    """Each correction (issue 28 item 1, the multi-fidelity step): the surrogate corrected by
    the offset of the geometry's best evaluation so far (after the exact scalings) reproduces
    that evaluation's responses at its point (the centre), and the next point lies within the
    trust region about it, whose half-width is kept after a verification that improved on the
    best and halved after one that did not. The answer is the best verification as measured."""
    # a twin whose corrections miss twice (corrections_synthetic's first: 21.1, 1.41, 1.41,
    # 2.99, 0.95 %), so that the half-width is seen halved
    seed = gap_graded_twin(0.1, 0.5)
    monkeypatch.setattr(calmod, "_evaluate_seed", seed)
    targets = graded_targets(seed)
    calls = []
    best_point = Calibrator._best_point

    def spy(self, sur, keys, center=None, radius=1.0):
        u, r, w = best_point(self, sur, keys, center, radius)
        if center is not None:
            verified = [e for e in self._state.history if e.stage == "verify"]
            best = min(verified, key=self._scaled_score)
            mean, _ = sur.predict(center[None, :])
            calls.append({"radius": radius, "u": u, "center": center, "best": best,
                          "latest": verified[-1],
                          "scores": [self._scaled_score(e) for e in verified],
                          "at_center": {k: float(v[0]) for k, v in mean.items()},
                          "measured": self._responses(best),
                          # the corrected surrogate now, where the correction before proposed
                          "at_previous": {k: float(v[0]) for k, v in sur.predict(
                              calls[-1]["u"][None, :])[0].items()} if calls else {},
                          "secant": bool(sur.offset_slope),
                          "latest_measured": self._responses(verified[-1])})
        return u, r, w

    monkeypatch.setattr(Calibrator, "_best_point", spy)
    opts = CalibrationOptions(seeds=(1, 2), fidelity="tiny", verify_fidelity="fast",
                              verify_iterations=4, tolerance_percent=0.5, max_seeds=2)
    res = Calibrator(targets, opts).run()
    # a verification that did not improve, at another point than the centre's: the case where
    # the centre's offset and the latest's differ
    assert any(c["latest"] is not c["best"]
               and c["latest"].params["kratio"] != pytest.approx(c["best"].params["kratio"],
                                                                 rel=0.02)
               for c in calls)
    for c in calls:
        for name, value in c["measured"].items():
            assert c["at_center"][name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
        assert np.all(np.abs(c["u"] - c["center"]) <= c["radius"] + 1e-12)
    # the half-width: TRUST_RADIUS at the first correction, kept after an improvement, halved
    # after a verification that did not improve; halved again, without a lab test, while the
    # proposal is a point already measured
    groups: dict[int, list[dict]] = {}
    for c in calls:
        groups.setdefault(len(c["scores"]), []).append(c)
    runs_of = sorted(groups)
    assert len(runs_of) >= 3 and groups[runs_of[0]][0]["radius"] == pytest.approx(
        calmod.TRUST_RADIUS)
    for n in runs_of:
        radii = [c["radius"] for c in groups[n]]
        assert all(b == pytest.approx(0.5 * a) for a, b in zip(radii, radii[1:]))
    for n0, n1 in zip(runs_of, runs_of[1:]):
        last, first = groups[n0][-1], groups[n1][0]
        improved = first["scores"][-1] < min(first["scores"][:-1])
        expected = last["radius"] if improved else 0.5 * last["radius"]
        assert first["radius"] == pytest.approx(expected)
    assert res.verified is min((e for e in res.history if e.stage == "verify"),
                               key=lambda e: e.score)
    # at the verification geometry the offset has its gradient (the secant) once a second
    # point is measured, and the corrected surrogate is exact at the latest verification's
    # point too (the last proposal of the correction before it, unless that was the centre on
    # its exact scalings)
    checked = 0
    for n0, n1 in zip(runs_of, runs_of[1:]):
        c, proposal = groups[n1][0], groups[n0][-1]["u"]
        if not np.allclose(proposal, c["center"]):
            assert c["secant"]
        if c["latest"] is not c["best"] and not np.allclose(proposal, c["center"]):
            for name, value in c["latest_measured"].items():
                assert c["at_previous"][name] == pytest.approx(value, rel=1e-6, abs=1e-9), name
            checked += 1
    assert checked >= 1


@pytest.mark.slow
def test_after_a_miss_the_best_point_is_taken_onto_its_exact_scalings(monkeypatch):
    """Once a correction has mispredicted at the verification geometry, a new best point whose
    measured worst error exceeds its scaled one by more than half the tolerance is verified
    next on its exact scalings alone (its shape parameters kept), and measures the scaled
    error (what the flat-joint twin fj_gap04 needed: 15.8 % measured, 5.5 % scaled, 5.0 % on
    its scalings)."""
    # the strengths, too, gain with the gap: a shape step lands off the strength scale, which
    # the exact scalings alone put right
    seed = gap_graded_twin(0.4, 0.5, strength_per_gap=1.5)
    monkeypatch.setattr(calmod, "_evaluate_seed", seed)
    targets = graded_targets(seed)
    log = []
    cal = Calibrator(targets, CalibrationOptions(seeds=(1, 2), fidelity="tiny",
                                                 verify_fidelity="fast", verify_iterations=4,
                                                 tolerance_percent=1.0, max_seeds=2),
                     log=log.append)
    res = cal.run()
    verify = [e for e in res.history if e.stage == "verify"]
    steps = [i for i, line in enumerate(log) if "on its exact scalings" in line]
    assert len(steps) == 1, log
    # the verification before the step: the best so far after the scalings, a miss before it
    k = sum(1 for line in log[:steps[0]] if line.startswith("verification "))
    scaled = [cal._scaled_score(e) for e in verify]
    centre, after = verify[k - 1], verify[k]
    assert scaled[k - 1] == min(scaled[:k])
    assert any(scaled[j] >= min(scaled[:j]) for j in range(1, k - 1))
    assert centre.score - scaled[k - 1] > 0.5
    shape = ("kratio", "strength_ratio", "pb_friction_angle_deg")
    assert {n: after.params[n] for n in shape} == {n: centre.params[n] for n in shape}
    assert after.genesis == centre.genesis
    assert after.score == pytest.approx(scaled[k - 1], abs=0.1)
    assert after.params["pb_tensile_mpa"] != pytest.approx(centre.params["pb_tensile_mpa"])


def _fitted_surrogate(d: int = 3):
    """A surrogate of two responses fitted to 24 points of a smooth function of [0, 1]^d."""
    from rocklab.analysis.surrogate import Surrogate

    z = np.random.default_rng(3).random((24, d))
    y = {"poisson": 0.2 + 0.1 * z[:, 0] - 0.05 * z[:, 1] ** 2,
         "friction_angle_deg": 40.0 + 8.0 * z[:, 2] + 2.0 * z[:, 0] * z[:, 1]}
    return Surrogate(seed=0).fit(z, y)


def test_the_correction_is_exact_at_the_centre_and_at_the_points_measured_beside_it():
    """Surrogate.correct: the offset alone makes the corrected mean exact at the centre; with
    other points of the same geometry, the minimum-norm secant makes it exact at each of them
    too (independent steps), changes it only along the steps (one step: the rank-one Broyden
    update, orthogonal to it nothing moves) and keeps the centre exact."""
    sur = _fitted_surrogate()
    centre = np.array([0.5, 0.5, 0.5])
    # 'measured' at the target geometry: the cheap prediction plus a discrepancy that varies
    # with the point (linear in z_0, quadratic in z_2), as a size effect that depends on it
    def target(u):
        cheap = sur.uncorrected(u[None, :])
        return {"poisson": float(cheap["poisson"][0]) + 0.03 + 0.08 * u[0],
                "friction_angle_deg": float(cheap["friction_angle_deg"][0]) - 3.0
                + 6.0 * u[2] ** 2}

    def corrected(u):
        return {k: float(v[0]) for k, v in sur.predict(u[None, :])[0].items()}

    sur.correct(centre, target(centre))
    assert sur.offset_slope == {}
    assert corrected(centre) == pytest.approx(target(centre), rel=1e-12)
    far = np.array([0.9, 0.2, 0.8])
    assert corrected(far)["poisson"] != pytest.approx(target(far)["poisson"], abs=1e-3)
    # one step: exact at both ends, and nothing moves orthogonally to the step
    sur.correct(centre, target(centre), [(far, target(far))])
    assert corrected(centre) == pytest.approx(target(centre), rel=1e-12)
    assert corrected(far) == pytest.approx(target(far), rel=1e-9)
    step = far - centre
    for slope in sur.offset_slope.values():
        assert np.allclose(np.cross(slope, step), 0.0, atol=1e-12)
    # two independent steps in 3 dimensions: exact at all three points
    other = np.array([0.3, 0.8, 0.4])
    sur.correct(centre, target(centre), [(far, target(far)), (other, target(other))])
    for u in (centre, far, other):
        assert corrected(u) == pytest.approx(target(u), rel=1e-9)
    # a response a point did not measure keeps the offset alone from that point
    sur.correct(centre, target(centre), [(far, {"poisson": target(far)["poisson"]})])
    assert set(sur.offset_slope) == {"poisson"}
