"""Orchestration: build every case, run YADE in the background and rocklab meanwhile, compare,
write the raw file and the tables (:func:`run_all`); check a committed raw file against a fresh
run (:func:`check`).
"""
from __future__ import annotations

import concurrent.futures as cf
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

from rocklab.genesis.specimen import bondable_pairs

from .cases import (GHOST_GAP, N_CHAOS_REPLICAS, SHRINK, SIZES, TP_LOADS, _asm_dt, _bonded_dt,
                    _default_gauges, _material, assembly_rocklab, assembly_spec, assembly_specimen,
                    bonded_rocklab, bonded_spec, bonded_specimen, hex_lattice, perturbed_spec,
                    two_particle_rocklab, two_particle_spec)
from .compare import _asm_compare, _bonded_compare, _tp_compare
from .execute import YadeJobs, find_yade
from .report import check_against, load_results, make_figures, write_results


def run_all(sizes: str = "ci", out_dir: str | Path = "runs/validate-yade", *, keep_raw: bool = False,
            yade_workers: int | None = None, figures: bool = True, log: Callable[[str], None] | None = None
            ) -> list[dict]:
    """Run cases 1-3 in both codes, compare, write ``results.json`` (the raw file), the tables
    rendered from it (``results.md``, ``results.csv``) and the figures into ``out_dir``.

    Returns the rows (see :mod:`.compare`).
    """
    if sizes not in SIZES:
        raise ValueError(f"sizes must be one of {sorted(SIZES)} (got {sizes!r})")
    size = SIZES[sizes]
    find_yade()
    log = log or (lambda s: print(s, flush=True))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    raw = out_dir / "raw" if keep_raw else Path(tempfile.mkdtemp(prefix="rocklab_yade_"))
    if yade_workers is None:
        yade_workers = max(1, min(2, os.cpu_count() or 1))
    jobs = YadeJobs(raw, workers=yade_workers)
    t_all = time.time()
    timings: dict[str, float] = {}
    try:
        # ---------------- build every specimen and submit every YADE job first
        fut: dict[str, cf.Future] = {}
        specs: dict[str, dict] = {}
        for name in TP_LOADS:
            specs[f"tp_{name}"] = two_particle_spec(name)

        # bonded specimens (genesis is rocklab's)
        bsp = bonded_specimen(size)
        x0, y0, r0, pairs0 = bsp.x, bsp.y, bsp.radius, bsp.bond_pairs
        delta = SHRINK * float(r0.min())
        r_bo = r0 - delta
        mat_bo = _material(friction=0.5)
        dt_bo = _bonded_dt(x0, y0, r_bo, pairs0, mat_bo)
        g_rand = _default_gauges(x0, y0, r_bo)
        w_bo = float(np.max(x0 + r_bo) - np.min(x0 - r_bo))
        specs["bond_only"] = bonded_spec(x0, y0, r_bo, pairs0, mapping="bond_only", dt=dt_bo, mu=0.5,
                                         gauges=g_rand, width=w_bo, relax_steps=0,
                                         label="genesis specimen, radii - delta, bond_only")
        hx, hy, hr, hpairs, hg, hw = hex_lattice(size["hex_ncol"], size["hex_nrow"])
        hr = hr - SHRINK * hr
        dt_hex = _bonded_dt(hx, hy, hr, hpairs, mat_bo)
        specs["hex"] = bonded_spec(hx, hy, hr, hpairs, mapping="bond_only", dt=dt_hex, mu=0.5, gauges=hg,
                                   width=hw, relax_steps=0, label="hexagonal lattice, bond_only")
        # full PBM on the genesis state (real overlaps, locked-in forces)
        mat_bl = _material(friction=0.0)
        dt_bl = _bonded_dt(x0, y0, r0, pairs0, mat_bl)
        near = bondable_pairs(x0, y0, r0, GHOST_GAP * float(np.mean(r0)))
        bonded_keys = set(map(tuple, pairs0.tolist()))
        ghosts = np.array([q for q in near.tolist() if tuple(q) not in bonded_keys], dtype=np.int64)
        g0 = _default_gauges(x0, y0, r0)
        w0 = float(np.max(x0 + r0) - np.min(x0 - r0))
        relax = 2000
        specs["bilinear"] = bonded_spec(x0, y0, r0, pairs0, mapping="bilinear", dt=dt_bl, mu=0.0, gauges=g0,
                                        width=w0, relax_steps=relax, ghosts=ghosts,
                                        label="genesis specimen, bilinear (exact PBM normal law, mu=0)")
        specs["mu"] = bonded_spec(x0, y0, r0, pairs0, mapping="bilinear_mu", dt=dt_bl, mu=0.5,
                                  gauges=g0, width=w0, relax_steps=relax, ghosts=ghosts,
                                  label="genesis specimen, bilinear normal law + the PBM's slipping "
                                        "linear shear part (mu = 0.5)")
        specs["bond_only_yadedamp"] = dict(specs["bond_only"], damping_mode="yade",
                                           label="bond_only with YADE's native (2nd-order) damping")

        # assemblies
        asm = []
        for k in range(size["assembly_n_packings"]):
            sp = assembly_specimen(size, seed=k + 1)
            dt = _asm_dt(sp.x, sp.y, sp.radius)
            for mode in ("confined", "biaxial"):
                key = f"asm_{mode}_{k + 1}"
                specs[key] = assembly_spec(sp, mode, dt)
            for c in range(1, size["biaxial_yade_runs"]):
                # the same perturbation as rocklab's replica c - 1 (seed 1000 (c - 1) + k)
                specs[f"asm_biaxial_{k + 1}_y{c}"] = perturbed_spec(specs[f"asm_biaxial_{k + 1}"],
                                                                    1000 * (c - 1) + k + 1)
            asm.append(k + 1)
        # longest jobs first (biaxial, then the Python-heavy bonded mappings)
        order = ([f"asm_biaxial_{k}" for k in asm]
                 + [f"asm_biaxial_{k}_y{c}" for c in range(1, size["biaxial_yade_runs"]) for k in asm]
                 + ["mu", "bilinear", "bond_only", "hex",
                 "bond_only_yadedamp"] + [f"asm_confined_{k}" for k in asm] + [f"tp_{n}" for n in TP_LOADS])
        assert sorted(order) == sorted(specs)
        for key in order:
            fut[key] = jobs.submit(key, specs[key])
        log(f"[yade] submitted {len(order)} jobs to {jobs.workers} worker(s) ({time.time() - t_all:.0f} s)")

        # ---------------- rocklab runs (main process), then collect YADE
        rk: dict[str, dict] = {}
        t = time.time()
        for name in TP_LOADS:
            rk[f"tp_{name}"] = two_particle_rocklab(specs[f"tp_{name}"], moment_factor=0.0)
        rk["tp_bending_beta1"] = two_particle_rocklab(specs["tp_bending"], moment_factor=1.0)
        timings["rocklab two_particle"] = time.time() - t
        log(f"[rocklab] two-particle done ({timings['rocklab two_particle']:.0f} s)")
        t = time.time()
        rk["bond_only"] = bonded_rocklab(specs["bond_only"], pairs0, mat_bo)
        rk["hex"] = bonded_rocklab(specs["hex"], hpairs, mat_bo)
        rk["bilinear"] = bonded_rocklab(specs["bilinear"], pairs0, mat_bl)
        rk["mu05"] = bonded_rocklab(specs["mu"], pairs0, _material(friction=0.5))
        timings["rocklab bonded"] = time.time() - t
        log(f"[rocklab] bonded done ({timings['rocklab bonded']:.0f} s)")
        t = time.time()
        for k in asm:
            for mode in ("confined", "biaxial"):
                key = f"asm_{mode}_{k}"
                rk[key] = assembly_rocklab(specs[key])
        for m in range(N_CHAOS_REPLICAS):
            for k in asm:
                rk[f"asm_biaxial_{k}_rep{m}"] = assembly_rocklab(specs[f"asm_biaxial_{k}"],
                                                                 perturb_seed=1000 * m + k)
        timings["rocklab assembly"] = time.time() - t
        log(f"[rocklab] assemblies done ({timings['rocklab assembly']:.0f} s)")
        t = time.time()
        yo = {}
        for key, f in fut.items():
            yo[key] = f.result()
            timings[f"yade {key}"] = yo[key].get("yade_process_wall_s", float("nan"))
        log(f"[yade] all jobs collected (waited {time.time() - t:.0f} s)")
    finally:
        jobs.close()

    # ---------------- compare
    rows: list[dict] = []
    for name in TP_LOADS:
        rows += _tp_compare(name, specs[f"tp_{name}"], yo[f"tp_{name}"], rk[f"tp_{name}"],
                            rk["tp_bending_beta1"] if name == "bending" else None)
    confined = [(k, rk[f"asm_confined_{k}"], yo[f"asm_confined_{k}"]) for k in asm]
    # biaxial[k] = (packing, [rocklab histories: as given + N_CHAOS_REPLICAS perturbed copies],
    #               [YADE histories: as given + biaxial_yade_runs - 1 perturbed copies])
    biaxial = [(k, [rk[f"asm_biaxial_{k}"]["history"]]
                + [rk[f"asm_biaxial_{k}_rep{m}"]["history"] for m in range(N_CHAOS_REPLICAS)],
                [yo[f"asm_biaxial_{k}"]["history"]]
                + [yo[f"asm_biaxial_{k}_y{c}"]["history"] for c in range(1, size["biaxial_yade_runs"])])
               for k in asm]
    r2, curves = _asm_compare(confined, biaxial)
    rows += r2
    brows, bnotes = _bonded_compare(rk, yo, specs, size, ghosts)
    rows += brows
    git = _git_info()
    meta = {"sizes": sizes, "wall_s": time.time() - t_all, "timings_s": timings, "bonded": bnotes,
            "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t_all)),
            "rocklab_git": git["short"] + (" + local changes to rocklab/" if git["dirty"] else ""),
            "rocklab_commit": git["commit"], "rocklab_dirty": git["dirty"],
            "biaxial": curves["summary"],
            "yade_version": yo["tp_tension"].get("yade_version"), "n_rows": len(rows),
            "n_failed": sum(not r["passed"] for r in rows)}
    write_results(rows, out_dir, meta)
    if figures:
        try:
            make_figures(out_dir, specs, rk, yo, curves, asm)
        except Exception as exc:  # figures are a by-product: never fail the check on them
            log(f"[figures] skipped: {exc!r}")
    if not keep_raw:
        shutil.rmtree(raw, ignore_errors=True)
    log(f"[done] {len(rows)} rows, {meta['n_failed']} failed, {meta['wall_s']:.0f} s")
    return rows


def _git_info() -> dict:
    """The commit the run was made on (:func:`rocklab.results.store.source_commit`)."""
    from rocklab.results.store import source_commit

    return dict(source_commit())


def check(committed_json: str | Path, sizes: str | None = None, out_dir: str | Path | None = None, **kw
          ) -> tuple[list[dict], list[str]]:
    """Run afresh at the committed file's size and compare (:func:`report.check_against`).

    Returns ``(fresh rows, messages)``; no message = every committed figure reproduced within its
    tolerance (and every row passes or fails as committed).
    """
    committed = load_results(committed_json)
    size = committed["meta"]["sizes"]
    if sizes is not None and sizes != size:
        raise ValueError(f"{committed_json} was written at size {size!r}, not {sizes!r}")
    if out_dir is None:
        out_dir = Path(tempfile.mkdtemp(prefix="rocklab_yade_check_"))
    rows = run_all(size, out_dir, **kw)
    fresh = load_results(Path(out_dir) / "results.json")
    return rows, check_against(committed, fresh)
