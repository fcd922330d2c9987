"""Fixtures for the results tests (the fake-run builders are fixtures of tests/conftest.py)."""
import pytest

from rocklab.results.store import write_run


@pytest.fixture
def run_record(make_run):
    return make_run()


@pytest.fixture
def run_file(tmp_path, run_record):
    path = tmp_path / "run.h5"
    write_run(path, run_record)
    return path
