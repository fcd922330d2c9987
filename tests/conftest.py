"""Shared fixtures: an isolated specimen cache per test session."""
import os

# One numba thread for the whole test process, set before numba starts its threading layer:
# the runner and the CLI set NUMBA_NUM_THREADS=1 around their worker pools (one single-threaded
# worker per core), and numba refuses to compile once the variable differs from the thread
# count it launched with (a later test's new kernel then failed: "Cannot set
# NUMBA_NUM_THREADS to a different value once the threads have been launched").
os.environ["NUMBA_NUM_THREADS"] = "1"

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

# Property-based tests (tests/test_fuzz_inputs.py) draw from a profile, never from the machine:
# - "ci" (the default, what the README's test command and .ci/run use): derandomized (the same
#   examples on every machine for the pinned hypothesis version, pyproject.toml), no example
#   database, FUZZ_EXAMPLES examples per property;
# - "explore" (``pytest --hypothesis-profile explore tests/test_fuzz_inputs.py``): ten times the
#   examples, a random seed, the database in .hypothesis/; run before each stop, and pin what it
#   finds as an @example of the property (issue 33).
FUZZ_EXAMPLES = 40
_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("ci", max_examples=FUZZ_EXAMPLES, derandomize=True, database=None,
                          **_COMMON)
settings.register_profile("explore", max_examples=10 * FUZZ_EXAMPLES, derandomize=False,
                          **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session", autouse=True)
def _rocklab_cache(tmp_path_factory):
    os.environ.setdefault("ROCKLAB_CACHE_DIR", str(tmp_path_factory.mktemp("rocklab-cache")))
    yield
