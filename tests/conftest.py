"""Shared fixtures: an isolated specimen cache per test session."""
import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def _rocklab_cache(tmp_path_factory):
    os.environ.setdefault("ROCKLAB_CACHE_DIR", str(tmp_path_factory.mktemp("rocklab-cache")))
    yield
