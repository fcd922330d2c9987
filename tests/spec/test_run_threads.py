"""``run.threads``: an integer >= 1 (default 1, the serial kernel), plumbed to the engine, and
out of the spec hash at its default (a spec keeps the hash it had before the field existed)."""
from __future__ import annotations

import pytest

from rocklab.jsonio import spec_sha256
from rocklab.runner import control_from_spec, default_workers
from rocklab.spec.loader import SpecError
from rocklab.spec.models import load_run_spec, spec_hash


def test_default_is_one_thread_and_keeps_the_old_hash(tmp_path, base_spec, write_spec):
    spec = load_run_spec(write_spec(base_spec))
    assert spec.run.threads == 1
    assert control_from_spec(spec).threads == 1
    old = spec.model_dump(mode="json")
    del old["run"]["threads"]  # the resolved spec as it was before the field existed
    assert spec_hash(spec) == spec_sha256(old)


def test_threads_reach_the_engine_and_change_the_hash(tmp_path, base_spec, write_spec):
    one = load_run_spec(write_spec(base_spec))
    four = load_run_spec(write_spec(base_spec + "run: {threads: 4}\n"))
    assert four.run.threads == 4 and control_from_spec(four).threads == 4
    assert spec_hash(four) != spec_hash(one)


@pytest.mark.parametrize("value,message", [
    ("0", "run.threads: must be >= 1 (got 0)"),
    ("-1", "run.threads: must be >= 1 (got -1)"),
    ("1.5", "run.threads: must be an integer (got 1.5)"),
    ("2.0", "run.threads: must be an integer (got 2.0)"),
    ("'2'", "run.threads: must be an integer (got '2')"),
    ("true", "run.threads: must be an integer"),
    ("5000", "run.threads: must be <= 1024 (got 5000)"),
])
def test_bad_thread_counts_are_refused_with_file_line_and_field(tmp_path, value, message, base_spec,
                                                                write_spec):
    p = write_spec(base_spec + f"run:\n  threads: {value}\n")
    with pytest.raises(SpecError) as exc:
        load_run_spec(p)
    assert f"{p}:23: {message}" in str(exc.value)


def test_default_workers_share_the_cores_between_threaded_tests(monkeypatch):
    import os

    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(8)), raising=False)
    assert default_workers() == 8
    assert default_workers(2) == 4
    assert default_workers(3) == 2
    assert default_workers(16) == 1
