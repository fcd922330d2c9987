"""The UCS failure pattern: crack localization of all cracks and of those after the peak."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rocklab.labtests.base import LOCALIZED_INDEX, crack_localization, failure_pattern

WIDTH, HEIGHT = 0.04, 0.08


def _grid_particles(r=0.001):
    xs, ys = np.meshgrid(np.arange(r, WIDTH, 2 * r), np.arange(r, HEIGHT, 2 * r))
    return xs.ravel(), ys.ravel(), np.full(xs.size, r)


def test_uniform_damage_is_not_localized_and_a_band_is():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, WIDTH, 4000), rng.uniform(0, HEIGHT, 4000)
    uniform = crack_localization(x, y, WIDTH, HEIGHT, 0.0, 0.0, 0.004)
    assert uniform["crack_localization"] < 0.1
    # a band 2 mm wide at 60 deg from the horizontal through the centre
    t = rng.uniform(-0.04, 0.04, 4000)
    a = math.radians(60.0)
    bx = 0.02 + t * math.cos(a) + rng.normal(0, 0.001, 4000)
    by = 0.04 + t * math.sin(a)
    keep = (bx > 0) & (bx < WIDTH) & (by > 0) & (by < HEIGHT)
    band = crack_localization(bx[keep], by[keep], WIDTH, HEIGHT, 0.0, 0.0, 0.004)
    assert band["crack_localization"] > LOCALIZED_INDEX
    assert band["crack_band_angle_deg"] == pytest.approx(60.0, abs=5.0)


def test_too_few_cracks_give_nan():
    out = crack_localization([0.01] * 5, [0.02] * 5, WIDTH, HEIGHT, 0.0, 0.0, 0.004)
    assert math.isnan(out["crack_localization"]) and math.isnan(out["crack_band_angle_deg"])


def test_failure_pattern_splits_the_cracks_at_the_peak_step():
    # diffuse tensile cracks before the peak (step <= 100), an axial split of shear cracks after
    rng = np.random.default_rng(2)
    n_pre, n_post = 3000, 1500
    pre_x, pre_y = rng.uniform(0, WIDTH, n_pre), rng.uniform(0, HEIGHT, n_pre)
    post_x, post_y = 0.02 + rng.normal(0, 0.0008, n_post), rng.uniform(0, HEIGHT, n_post)
    cracks = {"x_m": np.r_[pre_x, post_x], "y_m": np.r_[pre_y, post_y],
              "mode": np.r_[np.ones(n_pre, int), 2 * np.ones(n_post, int)],
              "step": np.r_[rng.integers(0, 101, n_pre), rng.integers(101, 200, n_post)]}
    px, py, pr = _grid_particles()
    out = failure_pattern(cracks, px, py, pr, peak_step=100)
    assert out["n_cracks_tensile"] == n_pre and out["n_cracks_shear"] == n_post
    assert out["n_cracks_post_peak"] == n_post
    assert out["crack_localization_post_peak"] > LOCALIZED_INDEX > out["crack_localization"]
    assert out["crack_band_angle_deg_post_peak"] == pytest.approx(90.0, abs=5.0)
