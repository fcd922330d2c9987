"""The diagnosis on the Barun dolomite (issue 11, item 4), with a fake simulator.

``rocklab diagnose rocklab/data/datasets/barun_dolomite --material SPEC`` must judge UCS/TS and
the envelope intercept ratio against what the material's own model family reaches, measured
(``rocklab/data/reach/<model>.csv``), on the default specimen genesis; a spec with another
genesis carries it into every simulated seed, and then only the material's own simulation
decides. The fake simulator (``simulate_seed``, and the calibration's ``_evaluate_seed`` for
the flat-joint fit) returns chosen properties in seconds: UCS/TS, intercept ratio R and friction
angle per model and genesis, strengths proportional to the bond strengths so the exact
re-scaling works as on the engine.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import rocklab.analysis.calibration as calibration
import rocklab.analysis.diagnosis.simulation as simulation
from rocklab.analysis.calibration import family_design
from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
from rocklab.analysis.diagnosis.checks import family_reach
from rocklab.cli import app
from rocklab.mechanics import envelope_intercept_ratio

REPO = Path(__file__).resolve().parents[2]
DATASET = REPO / "rocklab" / "data" / "datasets" / "barun_dolomite"
PB_SPEC = REPO / "specs" / "barun_dolomite_parallel_bond_2026-12-13.yaml"  # a parallel bond
GAP = {"installation_gap_ratio": 0.5}


def _peaks_fitting(ucs: float, intercept: float, slope: float, confining) -> list[float]:
    """Peaks at ``confining`` whose least-squares line together with (0, ``ucs``) is exactly
    sigma_1 = intercept + slope sigma_3 (the rock's fit through the UCS): the residuals at the
    confinements are the smallest that cancel the UCS's residual in both normal equations."""
    x = np.asarray(confining, float)
    r0 = ucs - intercept
    resid, *_ = np.linalg.lstsq(np.vstack([np.ones_like(x), x]), [-r0, 0.0], rcond=None)
    return list(intercept + slope * x + resid)


class FakeLab:
    """Properties by (model, genesis): ``looks[(model, gap)] = (UCS/TS, R, theta)``; records
    the genesis and tests of every call."""

    def __init__(self, looks: dict):
        self.looks = looks
        self.calls: list[tuple[str, dict, tuple]] = []

    def props(self, model, params, seed, tests, confining, genesis) -> dict:
        self.calls.append((model, dict(genesis or {}), tuple(tests)))
        ratio, R, theta = self.looks[(model, (genesis or {}).get("installation_gap_ratio"))]
        bond = params["pb_tensile_mpa"] if model == "parallel_bond" else params["fj_cohesion_mpa"]
        ucs = 0.6 * bond * (1 + 0.01 * seed)
        s = math.sin(math.radians(theta))
        q = (1 + s) / (1 - s)
        out = {"ucs_mpa": ucs, "young_gpa": 1.1 * params["emod_gpa"], "poisson": 0.1 * params["kratio"],
               "tensile_strength_mpa": ucs / ratio}
        if "triaxial" in tests:
            out["triaxial"] = dict(zip(map(float, confining),
                                       _peaks_fitting(ucs, R * ucs, q, confining)))
        return out

    def simulate_seed(self, params, seed, fidelity, tests, confining, velocity=0.05,
                      model="parallel_bond", genesis=None):
        p = self.props(model, params, seed, tests, confining, genesis)
        e = np.linspace(0.0, p["ucs_mpa"] / (p["young_gpa"] * 1e3), 40)
        out = {"seed": seed, "ucs": {"strain": e, "stress": e * p["young_gpa"] * 1e3,
                                     "ucs_mpa": p["ucs_mpa"], "young_gpa": p["young_gpa"],
                                     "poisson": p["poisson"]},
               "tensile_strength_mpa": p["tensile_strength_mpa"]}
        if "triaxial" in p:
            out["triaxial"] = p["triaxial"]
        return out

    def evaluate_seed(self, spec_data, store=None):
        """The calibration's seed (rocklab.analysis.calibration._evaluate_seed): a
        programme's run spec in, its properties out."""
        material = dict(spec_data["material"])
        model = material.pop("model")
        tests = tuple(t["test"] for t in spec_data["tests"])
        confining = next((t["confining_mpa"] for t in spec_data["tests"]
                          if "confining_mpa" in t), ())
        rect = spec_data["specimens"].get("rect") or spec_data["specimens"]["disk"]
        genesis = {k: v for k, v in rect.items()
                   if k not in ("shape", "width_mm", "length_mm", "diameter_mm", "seed")}
        p = self.props(model, material, spec_data["run"]["seed"], tests, confining,
                       genesis or None)
        p.pop("triaxial", None)
        return {k: v for k, v in p.items() if k != "tensile_strength_mpa" or "brazilian" in tests}


@pytest.fixture
def lab(monkeypatch):
    def install(looks):
        fake = FakeLab(looks)
        monkeypatch.setattr(simulation, "simulate_seed", fake.simulate_seed)
        monkeypatch.setattr(calibration, "_evaluate_seed", fake.evaluate_seed)
        return fake
    return install


def _gap_spec(tmp_path) -> Path:
    text = PB_SPEC.read_text().replace("    seed: 1\n", "    seed: 1\n    installation_gap_ratio: 0.5\n")
    text = text.replace("../rocklab/data", str(REPO / "rocklab" / "data"))
    assert text.count("installation_gap_ratio") == 2  # both specimens: one genesis for all
    p = tmp_path / "barun_gap.yaml"
    p.write_text(text)
    return p


def _diagnose_cli(cli, spec: Path, out: Path) -> dict:
    res = cli.invoke(app, ["diagnose", str(DATASET), "--material", str(spec),
                           "--fidelity", "fast", "--seeds", "3", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return json.loads((out / "findings.json").read_text())


def test_pb_material_that_cannot_reach_barun_names_strength_ratio_and_proposes_flat_joint(lab, tmp_path,
                                                                                           cli):
    # a parallel bond on the default genesis that reaches UCS/TS 12 and R 1.1 (rocklab's PB
    # reach table gives 4.7-9.2 and 1.06-1.21; Barun: 20.4 and 0.824)
    fake = lab({("parallel_bond", None): (12.0, 1.1, 52.0)})
    doc = _diagnose_cli(cli, PB_SPEC, tmp_path / "out")
    assert all(g == {} for _, g, _ in fake.calls) and fake.calls
    found = {f["effect"]: f for f in doc["findings"]}
    assert set(found) == {"strength_ratio", "envelope_intercept"}, doc["checks"]
    for f in found.values():
        assert f["extension_contact_model"] == "flat_joint"
        assert "without interlock" in f["cause"] and "Potyondy 2012" in f["cause"]
    # the reach is the PB table's widened by the material's own simulation, not Table 5
    table = family_design("parallel_bond")
    ratios = table["ucs_mpa"] / table["tensile_strength_mpa"]
    ev = found["strength_ratio"]["evidence"]
    assert "parallel_bond.csv" in ev["design"]
    assert ev["ucs_over_ts"]["reachable_range"] == pytest.approx([ratios.min(), 12.0])
    assert ev["ucs_over_ts"]["value"] == pytest.approx(159.65 / 7.84)
    R = found["envelope_intercept"]["evidence"]["intercept_ratio"]
    table_R = envelope_intercept_ratio(table["ucs_mpa"], table["friction_angle_deg"], table["cohesion_mpa"])
    assert R["value"] == pytest.approx(float(envelope_intercept_ratio(159.65, 53.77, 21.52)))
    # the table's reach widened by the simulation's own R (the same fit: through the UCS)
    sim_R = found["envelope_intercept"]["evidence"]["simulated_intercept_ratio"]
    lo, hi = float(table_R.min()), float(table_R.max())
    if sim_R is not None:
        lo, hi = min(lo, sim_R), max(hi, sim_R)
    assert R["reachable_range"] == pytest.approx([lo, hi])
    assert R["value"] < 0.9 * lo  # Barun's 0.824 lies below the reach and its margin
    assert R["direction"] == "below"
    assert doc["dataset"] == "barun-dolomite" or not Path(doc["dataset"]).is_absolute()


@pytest.mark.parametrize("reaches", [True, False])
def test_a_genesis_spec_is_carried_into_every_seed_and_only_its_simulation_decides(lab, tmp_path,
                                                                                   reaches, cli):
    # at installation gap ratio 0.5 a parallel bond reaches UCS/TS ~20 (the lead's runs): the
    # default-genesis reach table is no evidence for it, the simulation is
    look = (20.0, 0.85, 52.0) if reaches else (12.0, 1.1, 52.0)
    fake = lab({("parallel_bond", 0.5): look})
    doc = _diagnose_cli(cli, _gap_spec(tmp_path), tmp_path / "out")
    assert fake.calls and all(g == GAP for _, g, _ in fake.calls)
    assert doc["genesis"] == GAP
    ev = doc["checks"]["strength_ratio"]["evidence"]
    assert ev["design"].startswith("none") and "default specimen genesis" in ev["design"]
    reach = ev["ucs_over_ts"]["reachable_range"]
    assert reach[0] == reach[1] == pytest.approx(look[0], rel=1e-9)
    if reaches:
        assert doc["findings"] == [], [(f["effect"], doc["checks"][f["effect"]]["evidence"]) for f in doc["findings"]]
    else:  # the same spec whose simulation stays at 12 is found: the absence of a table alone
        # does not silence the check
        assert {f["effect"] for f in doc["findings"]} == {"strength_ratio", "envelope_intercept"}


def test_the_reach_is_the_materials_own_family(tmp_path):
    fj = family_design("flat_joint")
    ranges, source = family_reach("flat_joint")
    assert "flat_joint.csv" in source
    r = fj["ucs_mpa"] / fj["tensile_strength_mpa"]
    assert ranges["ucs_over_ts"] == pytest.approx((r.min(), r.max()))
    assert ranges["friction_angle_deg"] == pytest.approx((fj["friction_angle_deg"].min(),
                                                          fj["friction_angle_deg"].max()))
    assert family_reach("parallel_bond", GAP)[0] == {}
    assert family_reach("no_such_model")[0] == {}


def test_a_flat_joint_material_is_not_sent_to_the_flat_joint(lab):
    # a flat joint on the default genesis that reaches UCS/TS 12: Barun's 20.4 is above its own
    # reach table's maximum (plus 10 %) as well, so it is found, but against the flat joint's
    # table, and no further extension is proposed
    lab({("flat_joint", None): (12.0, 0.85, 52.0)})  # R within its own reach
    params = calibration.flat_joint_start({"ucs_mpa": 159.65, "tensile_strength_mpa": 7.84,
                                           "young_gpa": 24.16})
    d = diagnose(DATASET, params, DiagnosisOptions(model="flat_joint", fidelity="fast", seeds=3,
                                                   rescale=False))
    doc = d.to_json()
    fj = family_design("flat_joint")
    top = float((fj["ucs_mpa"] / fj["tensile_strength_mpa"]).max())
    assert 159.65 / 7.84 > 1.1 * top  # the premise, from the packaged table
    assert [f["effect"] for f in doc["findings"]] == ["strength_ratio"]
    assert "flat_joint.csv" in doc["checks"]["strength_ratio"]["evidence"]["design"]
    for f in doc["findings"]:
        assert f["extension_contact_model"] == "none", f


def test_flat_joint_extension_predicts_the_unseen_theta_and_c(lab):
    # the flat joint of the fake lab has Barun's UCS/TS, R and theta; the parallel bond does not
    s = math.sin(math.radians(53.77))
    R = 2 * 21.52 * math.sqrt((1 + s) / (1 - s)) / 159.65
    fake = lab({("parallel_bond", None): (12.0, 1.1, 45.0), ("flat_joint", None): (20.36, R, 53.77)})
    d = diagnose(DATASET, PB_SPEC, DiagnosisOptions(fidelity="fast", seeds=3, extend=True))
    (ext,) = d.extensions
    assert ext["contact_model"] == "flat_joint"
    assert set(ext["findings"]) == {"strength_ratio", "envelope_intercept"}
    # the fit saw UCS, TS, E and nu only: no flat-joint calibration call ran a triaxial test
    assert ext["fit"]["on"] == ["ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson"]
    assert ext["held_out"]["on"] == ["friction_angle_deg", "cohesion_mpa"]
    fj_tests = [t for m, _, t in fake.calls if m == "flat_joint"]
    n_cal = ext["calibration"]["n_simulated_tests"]
    assert n_cal > 0 and sum("triaxial" not in t for t in fj_tests) == n_cal // 2
    assert sum("triaxial" in t for t in fj_tests) == 3  # the prediction, one run per seed
    held = ext["held_out"]
    assert abs(held["errors_after_percent"]["friction_angle_deg"]) < 1.0
    assert abs(held["errors_before_percent"]["friction_angle_deg"]) > 10.0
    assert held["worst_after_percent"] < held["worst_before_percent"]
    assert ext["held_out_gain"] > 0 and ext["verdict"].startswith("the flat joint predicts")
    # every lab test is counted: base (2 x 3 seeds x 5 tests), the fit, the prediction (15)
    assert d.n_simulated_tests == 30 + n_cal + 15 == 30 + ext["n_simulated_tests"]


def test_no_gain_is_reported_as_none(lab):
    # a flat joint that predicts theta and C worse than the parallel bond: the verdict says so
    fake_pb = (12.0, 0.9, 53.0)
    lab({("parallel_bond", None): fake_pb, ("flat_joint", None): (12.0, 1.4, 35.0)})
    d = diagnose(DATASET, PB_SPEC, DiagnosisOptions(fidelity="fast", seeds=3, extend=True))
    (ext,) = d.extensions
    assert ext["held_out_gain"] < 0 and ext["verdict"].startswith("no gain on the unseen")
