"""Fixtures for the results tests (the fakes live in _fakes.py)."""
import pytest

from _fakes import make_run
from rocklab.results.store import write_run


@pytest.fixture
def run_record():
    return make_run()


@pytest.fixture
def run_file(tmp_path, run_record):
    path = tmp_path / "run.h5"
    write_run(path, run_record)
    return path
