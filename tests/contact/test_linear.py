"""The 2D linear contact's Python-side observables agree with the force its law applies.

PFC's reference gap g_r (``reference_gap_m``; genesis sets ``g_r = -(1 - E_pack/E) u0`` to keep
the locked-in forces, :func:`rocklab.contact.linear.keep_locked_in_forces`) shifts the overlap the
spring sees: the law pushes with ``k_n (u + g_r)``. ``normal_forces`` and ``strain_energy_j``
must report that spring, not ``k_n u`` (as the 3D law's hooks do, ``rocklab.contact.linear3d``).
"""
from __future__ import annotations

import numpy as np
import pytest

from rocklab.contact import linear
from rocklab.engine.model import Model
from rocklab.engine.state import Particles, RunControl, Walls

EMOD = 17.5e9
KRATIO = 2.5
R = 0.4e-3
U = 2e-3 * R  # overlap [m]
FIX_ALL = 7  # x, y and rotation prescribed (rocklab.engine.state.Particles.fixed)


def pressed(reference_gap_m: float):
    p = Particles.create([0.0, 2 * R - U], [0.0, 0.0], [R, R], 2950.0)
    p.fixed[:] = FIX_ALL
    m = Model(p, Walls.empty(), linear.material_si(EMOD, KRATIO, 0.5),
              RunControl(damping=0.0, fixed_timestep_s=1e-8))
    m.advance(1)  # the contact is found and carries its force
    assert m.contacts.count == 1
    m.contacts.reference_gap_m[0] = reference_gap_m
    m.advance(1)
    return m


@pytest.mark.parametrize("gap_fraction", [0.0, -0.4, -1.5])
def test_normal_force_and_energy_are_the_springs_the_law_pushes_with(gap_fraction):
    m = pressed(gap_fraction * U)
    kn = 2.0 * 1.0 * EMOD * R / (2 * R)  # k_n = 2 t E min(R1, R2) / (R1 + R2), t = 1 m
    # the force the engine applied to disk 1 (along +x: the pair pushes it away from disk 0)
    applied = float(m.particles.fx[1])
    expected = kn * max(U + gap_fraction * U, 0.0)
    assert applied == pytest.approx(expected, rel=1e-9, abs=1e-12 * kn * U)
    fn = linear.normal_forces(m)
    assert fn.shape == (1,) and fn[0] == pytest.approx(expected, rel=1e-9, abs=1e-12 * kn * U)
    # head-on and fixed: no shear force, so the stored energy is F_n^2 / (2 k_n)
    assert m.strain_energy_j() == pytest.approx(expected**2 / (2 * kn), rel=1e-9,
                                                abs=1e-24 * kn * U**2)
