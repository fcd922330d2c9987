"""Where the engine's time goes (one core). Prints one JSON object per section.

Usage::

    python -m benchmarks.profile_engine [--steps 2000] [--rounds 5] [--sections a,b,c]

Sections (all timings are thread CPU time per step, median and min over ``--rounds``
interleaved rounds, each round on a fresh copy of the same warmed-up model, so background load
on a shared machine affects every case alike):

a. ``loading``: the paper specimen (80 x 40 mm, Table 6 step 6) relaxed and then (1) left
   static, (2) loaded by particle platens as in engine_throughput.py, (3) between two walls
   that do not move, (4) between two walls closing at 0.05 m/s as in ucs_paper_specimen.py;
   with the number of neighbour rebuilds per run.
b. ``rebuild``: cost of one neighbour rebuild (forced rebuild + 1 step minus 1 step) and of the
   candidate search alone (``kernel.candidate_keys``), for the paper specimen and the 10k
   YADE packing.
c. ``python``: Python-side overhead per ``Model.advance`` call (advance(1) x 1000 against
   advance(1000)).
d. ``phases``: where a step's time goes, in ns per contact-update per phase, for the 10k YADE
   packing (Morton order, unbreakable bonds, particle platens at 0.2 % per 2,000 steps, as
   ``engine_throughput.py --packing``) and the paper specimen (real bonds, particle platens):
   the contact-force loop alone (the kernel's ``ball_contacts``, called once per step on a copy
   of the model), the rest of a step without a rebuild (integration, walls, bookkeeping: a
   whole step minus the force loop), the neighbour rebuild (per rebuild, and spread over the
   steps between rebuilds of the loaded run) and the Python overhead of a ``Model.advance``
   call (spread over the benchmark's chunks of 50 steps). Contact-update = one entry of the
   live contact list in one step (the benchmarks' metric).
The section ``variants`` (experimental kernel copies from ``kernel_variants.py``) measured the
proposals of history.md §5-6 against the kernel of 47e978b-e1ddf26. Those proposals are now in
the engine or were rejected (results.md, "Update" section), and the patches no longer applied
to the restructured kernel, so the harness was removed (it is in git history, e1ddf26).
"""
from __future__ import annotations

import argparse
import json
import time

from benchmarks import bench_common as B

import numpy as np

from rocklab.engine import kernel as K


def cpu_time(fn) -> float:
    c0 = time.thread_time()
    fn()
    return time.thread_time() - c0


def interleaved(cases: dict, steps: int, rounds: int, ref: str | None = None) -> dict:
    """cases: name -> (snapshot, stepper(model, n)). Returns per-case stats of ms/step.

    Every round runs every case once, in a shuffled order (fixed seed), each on a fresh copy
    of its snapshot. With ``ref``, the per-round ratio case/ref is also reported (its median
    is robust to slow drifts of the machine's speed).
    """
    rng = np.random.default_rng(1)
    names = list(cases)
    res = {k: [] for k in cases}
    reb = {k: [] for k in cases}
    for name, (snap, stepper) in cases.items():  # compile / warm
        stepper(B.clone(snap), 5)
    for _ in range(rounds):
        for name in rng.permutation(names):
            snap, stepper = cases[name]
            m = B.clone(snap)
            r0 = m.n_rebuilds
            t = cpu_time(lambda: stepper(m, steps))
            res[name].append(1e3 * t / steps)
            reb[name].append(m.n_rebuilds - r0)
    out = {}
    for k, v in res.items():
        out[k] = {"ms_per_step_median": float(np.median(v)), "ms_per_step_min": float(np.min(v)),
                  "n_rebuilds_per_run": sorted(set(reb[k]))}
        if ref is not None:
            ratio = np.array(v) / np.array(res[ref])
            out[k]["paired_ratio_vs_ref_median"] = float(np.median(ratio))
            out[k]["paired_ratio_vs_ref_iqr"] = [float(np.percentile(ratio, 25)),
                                                 float(np.percentile(ratio, 75))]
    return out


def engine_step(m, n):
    m.advance(n)


def section_loading(steps, rounds):
    from benchmarks import ucs_paper_specimen as U

    base, _ = B.paper_model(strong=False)
    base.advance(100)
    static = B.clone(base)
    plat = B.clone(base)
    B.set_particle_platens(plat, 1.6 * float(np.mean(plat.particles.radius)), steps)
    plat.advance(100)
    ucs, _ = U.build(0.05)
    ucs.advance(100)
    ucs_still = B.clone(ucs)
    ucs_still.walls.vy[:] = 0.0
    cases = {"static_no_walls": (static, engine_step),
             "particle_platens_0.2pct_per_run": (plat, engine_step),
             "two_walls_static": (ucs_still, engine_step),
             "two_walls_0.05m_s": (ucs, engine_step)}
    out = interleaved(cases, steps, rounds, ref="static_no_walls")
    for k, (snap, _) in cases.items():
        out[k]["n_contacts"] = snap.contacts.count
        out[k]["n_wall_contacts"] = snap.wall_contacts.count
        out[k]["ns_per_contact_update"] = 1e6 * out[k]["ms_per_step_median"] / snap.contacts.count
    return {"section": "loading", "case": "paper specimen 80x40 mm, 5273 disks", "steps": steps,
            "rounds": rounds, "results": out}


def rebuild_cost(model, reps=7):
    m = B.clone(model)
    m.advance(1)
    t_re, t_pl, t_ck = [], [], []
    p = m.particles
    skin = m.engine_params().skin_m
    for _ in range(reps):
        m.request_rebuild()
        t_re.append(cpu_time(lambda: m.advance(1)))
        t_pl.append(cpu_time(lambda: m.advance(1)))
        t_ck.append(cpu_time(lambda: K.candidate_keys(p.x, p.y, p.radius, skin, m.contacts.capacity)))
    return {"ms_per_rebuild": 1e3 * (float(np.median(t_re)) - float(np.median(t_pl))),
            "ms_one_step": 1e3 * float(np.median(t_pl)),
            "ms_candidate_keys": 1e3 * float(np.median(t_ck)),
            "rebuild_in_steps": float((np.median(t_re) - np.median(t_pl)) / np.median(t_pl)),
            "n_particles": len(p), "n_contacts": m.contacts.count}


def packing(order):
    x, y, r = B.read_packing(B.YADE_PACKING)
    if order == "morton":
        x, y, r = B.morton_sorted(x, y, r)
    m, _ = B.packing_model(x, y, r, B.material(strong=True))
    return m


def section_rebuild():
    paper, _ = B.paper_model(strong=False)
    out = {"paper_specimen": rebuild_cost(paper)}
    for order in ("file", "morton"):
        m = packing(order)
        m.advance(100)
        out[f"yade_packing_{order}"] = rebuild_cost(m)
    return {"section": "rebuild", "results": out}


def section_python():
    paper, _ = B.paper_model(strong=False)
    paper.advance(100)
    n = 1000
    res = {"one_call_1000_steps": [], "1000_calls_1_step": [], "10_calls_100_steps": []}
    for _ in range(3):
        m = B.clone(paper)
        res["one_call_1000_steps"].append(cpu_time(lambda: m.advance(n)))
        m = B.clone(paper)
        res["1000_calls_1_step"].append(cpu_time(lambda: [m.advance(1) for _ in range(n)]))
        m = B.clone(paper)
        res["10_calls_100_steps"].append(cpu_time(lambda: [m.advance(100) for _ in range(10)]))
    med = {k: float(np.median(v)) for k, v in res.items()}
    return {"section": "python", "case": "paper specimen, static",
            "ms_total_median": {k: 1e3 * v for k, v in med.items()},
            "us_overhead_per_advance_call":
                1e6 * (med["1000_calls_1_step"] - med["one_call_1000_steps"]) / (n - 1)}


def _force_loop_ms(model, steps: int) -> float:
    """Thread CPU time of the kernel's serial contact-force loop alone, ``steps`` calls on a copy
    of ``model`` [ms per call] (forces accumulate into the copy's arrays, which is harmless:
    nothing reads them)."""
    m = B.clone(model)
    m.prepare()
    mod = K.for_law(m.material.law_module)
    ev = m._event_buffers()
    P, W, C, WC, REF, EV, book, eprm, lprm = m._kernel_args(
        m.particles, m.walls, m.contacts, m.wall_contacts, ev, np.zeros((0, len(m.walls), 4)))
    nc = m.contacts.count
    dt = float(book.clock[K.T_DT])
    mod.ball_contacts(nc, 0, 0, 0.0, dt, P, C, EV, eprm, lprm)
    return 1e3 * cpu_time(lambda: [mod.ball_contacts(nc, 0, 0, 0.0, dt, P, C, EV, eprm, lprm)
                                   for _ in range(steps)]) / steps


def phases_of(model, steps: int, rounds: int, chunk: int = 50) -> dict:
    """Per-phase cost of ``model`` (see section d of the module docstring)."""
    whole, force, n_reb = [], [], []
    for _ in range(rounds):
        m = B.clone(model)
        r0 = m.n_rebuilds
        whole.append(1e3 * cpu_time(lambda: [m.advance(chunk) for _ in range(steps // chunk)])
                     / (chunk * (steps // chunk)))
        n_reb.append(m.n_rebuilds - r0)
        force.append(_force_loop_ms(model, steps))
    reb = rebuild_cost(model)
    py = section_python_overhead(model)
    nc = model.contacts.count
    steps_run = chunk * (steps // chunk)
    rebuilds_per_step = float(np.median(n_reb)) / steps_run
    ms_whole = float(np.median(whole))
    ms_force = float(np.median(force))
    ms_rebuild_per_step = reb["ms_per_rebuild"] * rebuilds_per_step
    ms_python_per_step = 1e-3 * py / chunk
    ms_rest = ms_whole - ms_force - ms_rebuild_per_step - ms_python_per_step
    per = 1e6 / nc  # ms per step -> ns per contact-update
    return {"n_particles": len(model.particles), "n_contacts": nc, "steps": steps_run,
            "rounds": rounds, "ms_per_step_whole": ms_whole,
            "rebuilds_per_step": rebuilds_per_step, "ms_per_rebuild": reb["ms_per_rebuild"],
            "ms_candidate_keys": reb["ms_candidate_keys"],
            "ns_per_contact_update": {
                "whole_step": ms_whole * per,
                "contact_forces": ms_force * per,
                "integration_walls_bookkeeping": ms_rest * per,
                "neighbour_rebuild_spread": ms_rebuild_per_step * per,
                "python_per_advance_call_spread": ms_python_per_step * per}}


def section_python_overhead(model) -> float:
    """Python overhead of one ``Model.advance`` call on ``model`` [us]."""
    m1, m2 = B.clone(model), B.clone(model)
    n = 300
    a = cpu_time(lambda: m1.advance(n))
    b = cpu_time(lambda: [m2.advance(1) for _ in range(n)])
    return 1e6 * (b - a) / (n - 1)


def section_phases(steps, rounds):
    pack = packing("morton")
    B.set_particle_platens(pack, 2.0e-3, 2000)
    pack.advance(100)
    paper, _ = B.paper_model(strong=False)
    B.set_particle_platens(paper, 1.6 * float(np.mean(paper.particles.radius)), steps)
    paper.advance(100)
    return {"section": "phases",
            "results": {"yade_packing_morton": phases_of(pack, steps, rounds),
                        "paper_specimen": phases_of(paper, steps, rounds)}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--sections", default="a,b,c")
    a = ap.parse_args(argv)
    secs = a.sections.split(",")
    print(json.dumps({"machine": B.machine_info()}), flush=True)
    if "a" in secs:
        print(json.dumps(section_loading(a.steps, a.rounds)), flush=True)
    if "b" in secs:
        print(json.dumps(section_rebuild()), flush=True)
    if "c" in secs:
        print(json.dumps(section_python()), flush=True)
    if "d" in secs:
        print(json.dumps(section_phases(a.steps, a.rounds)), flush=True)


if __name__ == "__main__":
    main()
