"""Engine-based diagnosis at tiny fidelity: the engine itself is the "lab" (notes §3.7).

The measured data sets come from the engine at other packing seeds than the diagnosis uses;
one with nothing switched on (null), one with open microcracks switched on at a known
crack_closure_strain (hidden crack closure). About 2 minutes on two cores.
"""
from __future__ import annotations

import json

import pytest
import typer

from rocklab.analysis.diagnosis import DiagnosisOptions, diagnose
from rocklab.analysis.diagnosis.extension_fits import search
from rocklab.analysis.diagnosis.report import write_diagnosis
from rocklab.analysis.synthetic import EngineLab, engine_dataset
from rocklab.cli.diagnose import diagnose as diagnose_cmd
from rocklab.spec.loader import dump_yaml
from validation.materials import BASE
HIDDEN_CCS = 0.004  # crack_closure_strain of the hidden effect (crack_fraction 0.1)


@pytest.fixture(scope="module")
def null_set(tmp_path_factory):
    folder = tmp_path_factory.mktemp("null")
    return engine_dataset(folder, BASE, EngineLab(seeds=range(101, 106), fidelity="tiny",
                                                  tests=("ucs", "brazilian", "triaxial"),
                                                  confining_mpa=(8.0, 16.0, 32.0)))


@pytest.fixture(scope="module")
def toe_set(tmp_path_factory):
    folder = tmp_path_factory.mktemp("toe")
    return engine_dataset(folder, dict(BASE, crack_fraction=0.1, crack_closure_strain=HIDDEN_CCS),
                          EngineLab(seeds=range(101, 107), fidelity="tiny", tests=("ucs",)))


@pytest.mark.slow
def test_null_engine_data_gives_no_finding(null_set, tmp_path):
    d = diagnose(null_set, BASE, DiagnosisOptions(fidelity="tiny", seeds=5, rescale=False))
    status = {r.effect: r.detected for r in d.results}
    assert d.findings == [], [r.reason for r in d.findings]
    # every check could be run on these data (curves, 4 confinements up to ~0.5 UCS, replicates)
    assert status == {"crack_closure": False, "envelope_curvature": False,
                      "envelope_convexity": False, "strength_scatter": False,
                      "strength_ratio": False, "envelope_intercept": False}, \
        [r.reason for r in d.results]
    write_diagnosis(d, tmp_path)
    doc = json.loads((tmp_path / "findings.json").read_text())
    assert doc["findings"] == [] and doc["fidelity"] == "tiny"
    assert sorted(doc["checked"]) == sorted(status)
    # 5 seeds x (UCS + Brazilian + 3 triaxial confinements), no calibration
    assert doc["n_simulated_tests"] == d.n_simulated_tests == 25
    report = (tmp_path / "report.md").read_text()
    assert "**tiny** fidelity" in report and "25 simulated lab tests" in report
    for fig in ("curves.png", "envelope.png", "replicate_spread.png"):
        assert (tmp_path / fig).stat().st_size > 0


@pytest.mark.slow
def test_hidden_crack_closure_is_found_and_its_extension_recovered(toe_set, tmp_path):
    d = diagnose(toe_set, BASE, DiagnosisOptions(fidelity="tiny", seeds=6, extend=True))
    assert [r.effect for r in d.findings] == ["crack_closure"]
    ev = d.findings[0].evidence
    assert ev["n_detected"] >= 5 and ev["median_delta_bic"] > 10
    (ext,) = d.extensions
    ccs = ext["parameters"]["crack_closure_strain"]
    # stated tolerance: within a factor 2 of the hidden value (the curve misfit is flat around
    # the optimum at tiny fidelity with three fitted curves; see validation/diagnosis)
    assert HIDDEN_CCS / 2 <= ccs <= HIDDEN_CCS * 2
    assert ext["fit"]["rms_after"] < ext["fit"]["rms_before"]
    assert ext["held_out_gain"] > 0 and ext["held_out"]["delta_bic"] > 10
    assert "survives" in ext["verdict"]


@pytest.mark.slow
def test_cli_diagnose_writes_findings_and_exits_0(toe_set, tmp_path, cli):
    spec = tmp_path / "material.yaml"
    spec.write_text(dump_yaml({"material": {"model": "parallel_bond", **BASE}}))
    app = typer.Typer()
    app.command()(diagnose_cmd)
    app.command("noop")(lambda: None)
    out = tmp_path / "out"
    res = cli.invoke(app, ["diagnose", str(toe_set.manifest_path.parent), "--material", str(spec),
                           "--fidelity", "tiny", "--seeds", "4", "--out", str(out)])
    assert res.exit_code == 0, res.output
    doc = json.loads((out / "findings.json").read_text())
    assert [f["effect"] for f in doc["findings"]] == ["crack_closure"]
    f = doc["findings"][0]
    assert {"effect", "evidence", "where", "cause", "extension"} <= set(f)
    # an existing output is not overwritten; bad input exits 2
    res = cli.invoke(app, ["diagnose", str(toe_set.manifest_path.parent), "--material", str(spec),
                           "--fidelity", "tiny", "--out", str(out)])
    assert res.exit_code == 2
    res = cli.invoke(app, ["diagnose", str(tmp_path / "nowhere"), "--fidelity", "tiny"])
    assert res.exit_code == 2
    res = cli.invoke(app, ["diagnose", str(toe_set.manifest_path.parent), "--fidelity", "huge"])
    assert res.exit_code == 2


def test_grid_search_refines_to_the_parabola_vertex():
    # a quadratic is its own parabola: the refinement lands on its minimum exactly
    best, trail = search(lambda x: (x - 0.3) ** 2 + 1.0, 0.0, 1.0, False, 4,
                          grid=(0.0, 0.15, 0.4, 0.8))
    assert [t["x"] for t in trail[:4]] == [0.0, 0.15, 0.4, 0.8] and len(trail) == 5
    assert best == pytest.approx(0.3, abs=1e-12)
    # a minimum at the end of the grid: one step to the midpoint towards its neighbour
    best, trail = search(lambda x: x, 0.0, 1.0, False, 4, grid=(0.0, 0.15, 0.4, 0.8))
    assert trail[-1]["x"] == pytest.approx(0.075) and best == 0.0
