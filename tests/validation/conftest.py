"""Fixtures of the validation tests: the validation scripts, imported as modules of the
``validation`` package (their ``main`` does not run on import)."""
from __future__ import annotations

import importlib

import pytest


@pytest.fixture(scope="module")
def rs():
    return importlib.import_module("validation.paper.reference_set")


@pytest.fixture(scope="module")
def gs():
    return importlib.import_module("validation.paper.genesis_search")


@pytest.fixture(scope="module")
def steps():
    return importlib.import_module("validation.calibration.barun_main_job.steps")


@pytest.fixture(scope="module")
def stop_rule():
    return importlib.import_module("validation.quasistatic.stop_rule")


@pytest.fixture(scope="module")
def rate_ensemble():
    return importlib.import_module("validation.quasistatic.rate_ensemble")
