"""The threaded force phase (``RunControl.threads > 1``) and the serial default beside it.

* The threaded phase gives the same numbers, bit for bit, for 1, 2 and 4 threads: each thread
  count runs in its own process (numba sizes its thread pool from ``NUMBA_NUM_THREADS`` when
  it starts, and this test process runs with 1, see ``tests/conftest.py``), 500 steps of a
  bonded lattice of 3,000 disks loaded by a fast platen, with bonds breaking (parallel bond),
  and every state array and the crack log are compared with ``np.array_equal``. The flat
  joint, whose interfaces have several elements (several breaks of one contact in one step),
  runs the same comparison on a smaller lattice. 500 steps already hold what the comparison
  needs (measured: parallel bond 3,848 breaks in 427 distinct steps and 9 rebuilds of the
  contact list, flat joint 2,853 breaks and 4 rebuilds); the test had run 2,000, and a
  threaded step's cost on a loaded 2-core machine is mostly waiting for the pool's threads
  (12 s for 500 steps on 4 threads, 40 s for 2,000, in a fresh process each).
* The serial default is the loop as it was before the threaded phase existed: the same run
  through a kernel composed from a frozen copy of that template
  (``reference/serial_kernel_template_b53dc3e.py``, the template of commit b53dc3e) gives the
  same arrays bit for bit. If the serial loop is ever changed on purpose, this copy must be
  replaced, in the same commit, by the new template, with the reason.
* The threaded phase against the serial loop: the same sums in the same order, so the
  numbers are expected to agree; the test says how far they are apart (see its docstring).
"""
from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rocklab.engine import kernel as K
from rocklab.engine.model import Model, ParameterError
from rocklab.engine.state import Particles, RunControl, Walls

HERE = Path(__file__).resolve().parent
import threads_case as case  # this folder's case script, on the path under pytest (rootdir mode)

REFERENCE_TEMPLATE = HERE / "reference" / "serial_kernel_template_b53dc3e.py"
STEPS = 500  # of the runs in a fresh process per thread count (see the module docstring)


def _run_in_process(tmp_path, model: str, numba_threads: int, nx: int, ny: int) -> dict:
    """The case run in a fresh process whose numba pool has ``numba_threads`` threads; the
    model asks for 4 (so it gets min(4, pool) threads, one contact block per thread)."""
    out = tmp_path / f"{model}_{numba_threads}.npz"
    env = dict(os.environ, NUMBA_NUM_THREADS=str(numba_threads))
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join([src, str(HERE), env.get("PYTHONPATH", "")])
    res = subprocess.run([sys.executable, str(HERE / "threads_case.py"), model, "4", str(STEPS),
                          str(nx), str(ny), str(out)], env=env, capture_output=True, text=True,
                         timeout=1800)
    assert res.returncode == 0, res.stderr[-3000:]
    with np.load(out) as f:
        return {k: f[k] for k in f.files}


def _assert_identical(a: dict, b: dict, what: str) -> None:
    assert a.keys() == b.keys()
    differ = [k for k in a if k != "blocks" and not np.array_equal(a[k], b[k])]
    assert not differ, f"{what}: arrays differ: {differ}"


@pytest.mark.slow
@pytest.mark.parametrize("model,nx,ny", [("parallel_bond", 50, 60), ("flat_joint", 30, 30)])
def test_threaded_phase_is_bit_identical_for_1_2_and_4_threads(tmp_path, model, nx, ny):
    runs = {n: _run_in_process(tmp_path, model, n, nx, ny) for n in (1, 2, 4)}
    for n, res in runs.items():
        assert int(res["blocks"]) == n  # the run really used n threads (one block each)
    one = runs[1]
    # the run is not trivial: bonds broke, the contact list was rebuilt
    assert len(one["ev_step"]) >= 20
    assert one["counters"][K.C_NREBUILDS] >= 2
    assert len(np.unique(one["ev_step"])) > 1
    for n in (2, 4):
        _assert_identical(one, runs[n], f"{model}: 1 thread vs {n}")


class _ReferenceModel(Model):
    """A model stepped by the kernel composed from the frozen pre-threads template."""

    def _advance_kernel(self, nsteps, p, w, c, wc, ev, hist, th):
        # the frozen template's advance takes no thread state, and the wall history, counters
        # and clock one by one (not as a KernelBook)
        P, W, C, WC, REF, EV, book, eprm, lprm = self._kernel_args(p, w, c, wc, ev, hist)
        # loaded from numba's cache, as the current loop is (rocklab.engine.kernel.loaded)
        args = (nsteps, P, W, C, WC, REF, EV, book.wall_hist, book.counters, book.clock, eprm,
                lprm)
        return K.loaded(self.material.law_module, "advance", args,
                        template=REFERENCE_TEMPLATE)(*args)


def _as_reference(m: Model) -> Model:
    ref = copy.deepcopy(m)
    ref.__class__ = _ReferenceModel
    return ref


@pytest.mark.slow
def test_serial_default_is_bit_identical_to_the_loop_before_threads():
    m = case.build("parallel_bond", nx=40, ny=40)
    assert m.control.threads == 1
    ref = _as_reference(m)
    for chunk in (700, 1, 1299):  # several calls: the state carried between them counts too
        m.advance(chunk)
        ref.advance(chunk)
    a, b = case.state(m), case.state(ref)
    assert len(a["ev_step"]) >= 20 and a["counters"][K.C_NREBUILDS] >= 2
    _assert_identical(a, b, "serial default vs the pre-threads kernel")


@pytest.mark.slow
def test_threaded_phase_on_one_thread_against_the_serial_loop():
    """The threaded phase (on this process' single numba thread) against the serial loop.

    Both form the same per-particle sums in the same order (body force, then the contacts in
    ascending contact order, then the walls); what may differ is how LLVM compiles them under
    ``fastmath`` (the serial loop adds each contact's force straight into ``fx``, the threaded
    one stores it per contact first). On this machine (x86-64, numba 0.68) they are identical
    bit for bit; the assertion is that.
    """
    serial = case.build("parallel_bond", nx=40, ny=40)
    threaded = copy.deepcopy(serial)
    threaded.control.threads = 2  # the pool has one thread here: one block on one thread
    for chunk in (700, 1300):
        serial.advance(chunk)
        threaded.advance(chunk)
    assert len(threaded._threads.block_nev) == 1
    a, b = case.state(serial), case.state(threaded)
    assert len(a["ev_step"]) >= 20
    _assert_identical(a, b, "threaded phase on 1 thread vs the serial loop")


@pytest.mark.parametrize("bad", [0, -2, 1.5, "2", True, None])
def test_model_refuses_a_thread_count_that_is_not_a_positive_integer(bad):
    p = Particles.create([0.0, 1e-3], [0.0, 0.0], [0.5e-3, 0.5e-3], 2950.0)
    with pytest.raises(ParameterError, match=r"threads: must be an integer >= 1"):
        Model(p, Walls.empty(), case.material("parallel_bond"), RunControl(threads=bad))
