"""The bonded specimen of the threaded-kernel tests, and a runner for one process.

A jittered triangular lattice of disks with random radii (fixed seed; no genesis, so it is
ready in milliseconds), every pair within a small gap bonded, a fixed bottom wall, the top row
a particle platen pushed down fast enough that bonds break within the run, and small random
initial velocities so that the contact list changes (rebuilds) while it runs.

``python threads_case.py MODEL THREADS STEPS NX NY OUT.npz`` runs it in a fresh process (the
numba thread pool is sized by ``NUMBA_NUM_THREADS`` at its start) and saves every state array
and the crack log, plus the number of blocks (threads) the threaded phase used.
"""
from __future__ import annotations

import sys

import numpy as np

from rocklab.engine.model import Model
from rocklab.engine.state import Particles, RunControl, Walls

#: the arrays compared bit for bit
PARTICLE_FIELDS = ("x", "y", "vx", "vy", "omega", "rotation", "fx", "fy", "moment")
WALL_FIELDS = ("x0", "y0", "x1", "y1", "fx", "fy", "n_contacts")


def material(model: str):
    """A weak parallel-bond or flat-joint material (bonds break at the platen within ~10^3
    steps)."""
    if model == "flat_joint":
        from rocklab.contact.flat_joint import MODEL as FJ

        return FJ.material(FJ.Params(emod_gpa=17.5, kratio=2.1, fj_tensile_mpa=4.0,
                                     fj_cohesion_mpa=4.0, fj_friction_angle_deg=30.0,
                                     friction=0.5, fj_radius_multiplier=1.0, fj_elements=3))
    from rocklab.contact.parallel_bond import MODEL as PB, ParallelBondParams

    return PB.material(ParallelBondParams(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5,
                                          pb_kratio=2.1, pb_tensile_mpa=4.0, strength_ratio=1.0,
                                          friction=0.5, pb_friction_angle_deg=30.0,
                                          pb_radius_multiplier=1.0))


def build(model: str = "parallel_bond", nx: int = 50, ny: int = 60, threads: int = 1,
          seed: int = 3) -> Model:
    """The bonded lattice specimen (``nx`` x ``ny`` disks, spacing 1 mm, radii 0.44-0.5 mm,
    positions jittered by up to 0.02 mm), bonded at every gap <= 0.1 mm, platen at 2 m/s."""
    rng = np.random.default_rng(seed)
    a = 1.0e-3
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny))
    x = (ix + 0.5 * (iy % 2)) * a
    y = iy * a * np.sqrt(3.0) / 2.0
    x = x.ravel() + rng.uniform(-2e-5, 2e-5, ix.size)
    y = y.ravel() + rng.uniform(-2e-5, 2e-5, ix.size)
    r = rng.uniform(0.44e-3, 0.5e-3, ix.size)
    p = Particles.create(x, y, r, 2950.0)
    p.vx[:] = rng.normal(0.0, 0.05, len(x))
    p.vy[:] = rng.normal(0.0, 0.05, len(x))
    bottom = float(y.min() - r[np.argmin(y)])
    walls = Walls.create([[-1.0, bottom]], [[1.0, bottom]], [[0.0, 1.0]])
    control = RunControl(damping=0.7, skin_m=0.15e-3, threads=threads)
    m = Model(p, walls, material(model), control)
    assert m.install_bonds(0.1e-3, np.random.default_rng(seed)) > len(x)
    top = y > y.max() - 0.5 * a
    p.fixed[top] = 7
    p.vx[top] = 0.0
    p.vy[top] = -2.0
    p.omega[top] = 0.0
    return m


def state(m: Model) -> dict[str, np.ndarray]:
    """Every array of the model's state that a step changes, and the crack log."""
    out = {f"p_{k}": getattr(m.particles, k).copy() for k in PARTICLE_FIELDS}
    out.update({f"w_{k}": getattr(m.walls, k).copy() for k in WALL_FIELDS})
    c = m.contacts
    out.update(c_i=c.i[: c.count].copy(), c_j=c.j[: c.count].copy(),
               c_cf=c.cf[: c.count].copy(), c_cs=c.cs[: c.count].copy(),
               counters=m.counters.copy(), clock=m.clock.copy())
    out.update({f"ev_{k}": v for k, v in m.cracks.as_arrays().items()})
    return out


def main(argv: list[str]) -> None:
    model, threads, steps, nx, ny, out = argv[0], *map(int, argv[1:5]), argv[5]
    m = build(model, nx=nx, ny=ny, threads=threads)
    m.advance(steps)
    res = state(m)
    res["blocks"] = np.array(len(m._threads.block_nev) if m._threads is not None else 0)
    np.savez(out, **res)


if __name__ == "__main__":
    main(sys.argv[1:])
