"""Fixtures of the validation tests: the validation scripts, imported as modules."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _script(relative: str):
    """The script at ``relative`` (repository path) as a module, without running its main."""
    path = ROOT / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def rs():
    """validation/paper/reference_set.py"""
    return _script("validation/paper/reference_set.py")


@pytest.fixture(scope="module")
def gs():
    """validation/paper/genesis_search.py"""
    return _script("validation/paper/genesis_search.py")


@pytest.fixture(scope="module")
def steps():
    """validation/calibration/barun_main_job/steps.py"""
    return _script("validation/calibration/barun_main_job/steps.py")


@pytest.fixture(scope="module")
def stop_rule():
    """validation/quasistatic/stop_rule.py"""
    return _script("validation/quasistatic/stop_rule.py")


@pytest.fixture(scope="module")
def rate_ensemble():
    """validation/quasistatic/rate_ensemble.py"""
    return _script("validation/quasistatic/rate_ensemble.py")
