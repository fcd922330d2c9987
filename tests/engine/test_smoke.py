"""A bonded pair pulled apart: the engine runs end to end and breaks the bond in tension."""
import numpy as np

from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.engine.model import Model
from rocklab.engine.state import Particles, RunControl, Walls


def test_bonded_pair_breaks_in_tension_at_capacity():
    prm = ParallelBondParams(emod_gpa=17.5, kratio=2.5, pb_emod_gpa=10.5, pb_kratio=2.5,
                             pb_tensile_mpa=85, strength_ratio=0.8, friction=0.5,
                             pb_friction_angle_deg=30, pb_radius_multiplier=1.0)
    radius = 0.4e-3
    p = Particles.create([0, 2 * radius], [0, 0], [radius, radius], 2950)
    p.fixed[:] = 7
    p.vx[1] = 1e-2
    m = Model(p, Walls.empty(), MODEL.material(prm), RunControl(damping=0.0))
    assert m.install_bonds(1e-9, np.random.default_rng(0)) == 1
    peak = 0.0
    for _ in range(400):
        m.advance(20)
        peak = max(peak, m.contacts.bond_normal_force[0])
        if len(m.cracks):
            break
    # closed form: tensile capacity 2 R_bar sigma_c (t = 1 m); the last increment overshoots
    # by at most one step's force kn_bar A_bar v dt
    capacity = 2 * radius * 85e6
    step_force = 10.5e9 / (2 * radius) * 2 * radius * 1e-2 * m.timestep_s
    assert len(m.cracks) == 1 and m.cracks.mode[0] == 1
    assert capacity <= m.cracks.normal_force_n[0] <= capacity + step_force


def test_the_loop_a_model_runs_was_loaded_from_numbas_cache_not_compiled_here():
    """rocklab.engine.kernel.loaded: a process never runs a time loop it compiled itself (with
    'reassoc', the compiled and the loaded loop can differ in the last bits; a child process
    compiles what the cache lacks). After a model has stepped, the loop it ran is the one numba
    loaded from the cache: a hit, no miss, for this process's dispatcher."""
    from rocklab.engine import kernel as K

    prm = ParallelBondParams(emod_gpa=17.5, kratio=2.5, pb_emod_gpa=10.5, pb_kratio=2.5,
                             pb_tensile_mpa=85, strength_ratio=0.8, friction=0.5,
                             pb_friction_angle_deg=30, pb_radius_multiplier=1.0)
    p = Particles.create([0, 0.8e-3], [0, 0], [0.4e-3, 0.4e-3], 2950)
    m = Model(p, Walls.empty(), MODEL.material(prm), RunControl(damping=0.0))
    m.advance(5)
    ran = [fn for (law, name, _, template), fn in K._LOADED.items()
           if law == "rocklab.contact.parallel_bond" and name == "advance" and template is None]
    assert ran
    for fn in ran:
        assert sum(fn.stats.cache_hits.values()) >= 1
        assert sum(fn.stats.cache_misses.values()) == 0
