"""validation.calibration.brazilian_first_peak: the splitting load of a Brazilian curve whose
split halves load again to a higher maximum (what 9 of the Barun store's paper-geometry tests
did), and a curve with one peak."""
from __future__ import annotations

import numpy as np
import pytest

from validation.calibration.brazilian_first_peak import first_peak


def test_the_first_peak_is_the_split_not_the_halves_loaded_again():
    # elastic rise to 5.6 MPa, the split (a fall to 5.2, -7 %), the halves loaded to 11 MPa
    rise = np.linspace(0.0, 5.6, 40)
    split = np.linspace(5.6, 5.2, 5)[1:]
    reload = np.linspace(5.2, 11.0, 60)[1:]
    after = np.linspace(11.0, 7.0, 10)[1:]
    ts = np.concatenate([rise, split, reload, after])
    assert first_peak(ts, 0.05) == (pytest.approx(5.6), 39)
    # a fall smaller than the threshold is not a failure: the maximum is taken
    assert first_peak(ts, 0.10)[0] == pytest.approx(11.0)


def test_one_peak_gives_the_maximum_and_early_noise_is_ignored():
    ts = np.concatenate([[0.0, 0.5, 0.4], np.linspace(0.4, 7.0, 50), np.linspace(7.0, 4.0, 8)])
    # the fall after 0.5 MPa lies below 30 % of the maximum: not a failure
    value, at = first_peak(ts, 0.05)
    assert value == pytest.approx(7.0) and ts[at] == pytest.approx(7.0)
