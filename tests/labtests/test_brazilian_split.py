"""The Brazilian's split (rocklab.labtests.brazilian.first_peak): TS is the load at which the disk
split, not the maximum its halves carry when pressed on after it (what 11 of the Barun
calibration's 26 paper-geometry Brazilians did; validation/calibration/barun_auto/
brazilian_first_peak.json); the test says so in its warnings, the helper finds the splitting
load on closed-form curves, and stored results of the earlier revision are not read."""
from __future__ import annotations

import numpy as np
import pytest

from rocklab.labtests.brazilian import SPLIT_DROP, first_peak


def test_the_first_peak_is_the_split_not_the_halves_loaded_again():
    # elastic rise to 5.6 MPa, the split (a fall to 4.9, -12.5 %), the halves loaded to 11 MPa
    rise = np.linspace(0.0, 5.6, 40)
    split = np.linspace(5.6, 4.9, 5)[1:]
    reload = np.linspace(4.9, 11.0, 60)[1:]
    after = np.linspace(11.0, 7.0, 10)[1:]
    ts = np.concatenate([rise, split, reload, after])
    assert first_peak(ts, SPLIT_DROP) == (pytest.approx(5.6), 39)
    # a fall smaller than the threshold is not a split: the maximum is taken
    assert first_peak(ts, 0.2)[0] == pytest.approx(11.0)


def test_one_peak_gives_the_maximum_and_early_noise_is_ignored():
    ts = np.concatenate([[0.0, 0.5, 0.4], np.linspace(0.4, 7.0, 50), np.linspace(7.0, 4.0, 8)])
    # the fall after 0.5 MPa lies below 30 % of the maximum: not a split
    value, at = first_peak(ts, SPLIT_DROP)
    assert value == pytest.approx(7.0) and ts[at] == pytest.approx(7.0)


@pytest.mark.slow
def test_a_disk_loaded_again_past_its_split_reports_the_split(tmp_path):
    """Packing seed 6 of the Barun calibration's verification 3 (barun_auto store): TS 11.06
    MPa as the curve's maximum (revision 1), the split at 5.876 MPa (brazilian_first_peak.json,
    this host)."""
    import yaml

    from rocklab.runner import run_spec
    from rocklab.spec.models import load_run_spec

    spec = {"schema_version": 1, "name": "split", "run": {"seed": 6},
            "specimens": {"disk": {"shape": "disk", "diameter_mm": 40.0, "seed": 6,
                                   "installation_gap_ratio": 0.48405326973711693}},
            "material": {"model": "flat_joint", "emod_gpa": 21.0315282934772,
                         "kratio": 1.7679478320413848, "fj_tensile_mpa": 9.019830841531421,
                         "fj_cohesion_mpa": 69.70198089971515, "friction": 1.0438960520120015,
                         "fj_friction_angle_deg": 30.0, "fj_radius_multiplier": 1.0,
                         "fj_elements": 2, "slit_fraction": 0.0},
            "tests": [{"test": "brazilian", "specimen": "disk", "frames": 0,
                       "platen_velocity_m_s": 0.05}]}
    path = tmp_path / "split.yaml"
    path.write_text(yaml.safe_dump(spec))
    outcome = run_spec(load_run_spec(path), workers=1)
    (result,) = outcome.tests
    # the split, before which the run is one smooth loading: 5.876 MPa here; the CI host's
    # build of the kernel rounds differently, hence 0.2 % (its maximum after the split, where
    # the halves' reloading amplifies rounding, read 11.053 against 11.058 here)
    assert result.summary["tensile_strength_mpa"] == pytest.approx(5.876, rel=2e-3)
    assert result.summary["tensile_strength_at_maximum_mpa"] > 1.5 * 5.876
    assert result.params["plugin"]["revision"] == 2
    (warning,) = [w for w in result.warnings if "split" in w]
    assert "5.8" in warning and "carried up to 11." in warning


def test_a_stored_brazilian_of_revision_1_is_run_again_and_other_tests_are_read(monkeypatch):
    """The store's key (rocklab.programme.store_identity) carries a test's revision where it is
    not 1: the Brazilian's key changed with revision 2, a UCS record keeps its key."""
    from rocklab import __version__
    from rocklab.jsonio import spec_sha256
    from rocklab.labtests.brazilian import BrazilianTest
    from rocklab.programme import revision_of, store_identity

    brazilian = {"tests": [{"test": "brazilian", "specimen": "disk"}]}
    ucs = {"tests": [{"test": "ucs", "specimen": "rect"}]}
    assert revision_of("brazilian") == BrazilianTest.revision == 2 and revision_of("ucs") == 1
    assert spec_sha256(store_identity(ucs)) == spec_sha256({"rocklab": __version__, "spec": ucs})
    revision_1 = spec_sha256({"rocklab": __version__, "spec": brazilian})
    assert spec_sha256(store_identity(brazilian)) != revision_1
    monkeypatch.setattr(BrazilianTest, "revision", 1)
    assert spec_sha256(store_identity(brazilian)) == revision_1
