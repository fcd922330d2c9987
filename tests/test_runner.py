"""The run's schedule of lab tests on the worker pool (rocklab.runner)."""
from __future__ import annotations

import pytest

from rocklab import plugins
from rocklab.runner import _unit_order, _units


def _jobs(*entries):
    jobs = []
    for name, extra in entries:
        info = plugins.labtests.info(name)
        test = info.obj()
        jobs.append((info, test, test.Params(specimen="s", **extra)))
    return jobs


def test_longest_first_puts_the_highest_confinement_first_and_whole_tests_after():
    jobs = _jobs(("ucs", {}), ("brazilian", {}), ("triaxial", {"confining_mpa": [5, 10, 20]}))
    units = _units(jobs)
    order = [units[u] for u in _unit_order(jobs, units)]
    # the triaxial's stages by descending confinement (its stage_cost), then UCS, Brazilian
    assert order == [(2, 20.0), (2, 10.0), (2, 5.0), (0, None), (1, None)]


class _NoCost:
    """A multi-stage test that declares no stage cost (a third-party plugin, say)."""

    def stages(self, params):
        return ["a", "b", "c"]


def test_stages_without_a_cost_keep_their_order_ahead_of_whole_tests():
    info, ucs, params = _jobs(("ucs", {}))[0]
    jobs = [(info, ucs, params), (None, _NoCost(), None)]
    units = [(0, None), (1, "a"), (1, "b"), (1, "c")]
    assert [units[u] for u in _unit_order(jobs, units)] == [(1, "a"), (1, "b"), (1, "c"),
                                                             (0, None)]


def test_a_worker_without_its_specimen_says_the_code_changed_on_disk():
    """The parent hands each worker its specimens by cache key; a key it did not hand over (the
    genesis code on disk edited while a run went on) is an error that says so, not a bare
    KeyError from the worker."""
    from rocklab.genesis.specimen import SpecimenSpec
    from rocklab.runner import _handed_over

    spec = SpecimenSpec(shape="disk", diameter_mm=10.0)
    with pytest.raises(RuntimeError, match="genesis code changed on disk"):
        _handed_over({"0123456789abcdef": object()}, spec)
    sentinel = object()
    assert _handed_over({spec.key(): sentinel}, spec) is sentinel
