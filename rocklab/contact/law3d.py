"""The contact-law seam in 3D: what a 3D law module gives the engine, and what it gets back.

A law module declares its dimension with a module constant ``DIMENSION``: ``3`` makes
:func:`rocklab.engine.kernel.for_law` compose the 3D loop (:mod:`rocklab.engine.kernel3d_template`)
with it; a module without the constant (every 2D law: ``linear``, ``parallel_bond``,
``flat_joint``, third-party plugins) is 2D and gets the 2D loop, unchanged. Everything else is
as in 2D (:mod:`rocklab.contact.law`): one float64 row ``cf[capacity, NF]`` and one int8 row
``cs[capacity, NS]`` per ball-ball contact, a row of zeros is a fresh contact, the law's
functions are ``@njit(inline="always", cache=True)``, allocate nothing (the contact loop runs
without numba's runtime) and read and write only their own contact's row.

The law module's functions in 3D
--------------------------------
``interact(cf, cs, c, pair, prm, log) -> (fn, fsx, fsy, fsz, mx, my, mz, nev)``
    One step of contact ``c`` between spheres ``pair.i < pair.j`` (:class:`Pair3`). Returns the
    force on ``j``, ``fn n + F_s`` with ``fn`` compression-positive [N] and the shear force
    ``F_s = (fsx, fsy, fsz)`` in the contact plane [N] (global components), the couple
    ``(mx, my, mz)`` on ``j`` about the contact point [N m], and the new event count. ``i`` gets
    the opposite force and couple; the engine adds the lever-arm moments ``-l_j n x F_s`` on
    ``j`` and ``-l_i n x F_s`` on ``i`` (the force acts at the contact point).
``persistent(cf, cs, c) -> bool``, ``release(cf, cs, c)``
    As in 2D.
``stiffness(cf, cs, c, ri, rj, prm) -> (k_translation, k_rotation_i, k_rotation_j)``
    The contact's share of the spheres' translational [N/m] and rotational [N m/rad] stiffness
    sums for the critical timestep (PFC manual, "Mechanical timestep determination"; no
    thickness in 3D).

History vectors
---------------
A 3D law keeps vectors in its row (a shear force, a bond moment) in global components. Between
two steps the contact plane turns (the normal rotates, the pair spins about it), so a stored
vector must be carried along before this step's increment is added: :func:`rotate_history`
applies the frame rotation of this step (``pair.q0..q3``, built by the engine from the
contact's previous normal, which the engine keeps per contact, and the pair's mean spin about
the normal):

* the smallest rotation taking the previous normal to the current one: PFC's update of the
  contact-plane coordinate system with the contact normal (Itasca PFC 6 manual, "Contacts and
  Contact Models", the contact plane) and YADE's ``ScGeom::rotate`` (``pkg/dem/ScGeom.cpp``,
  its "orthonormal axis" ``n_prev x n``: the same rotation to first order);
* then the rotation about the current normal by the pair's mean spin,
  ``phi = (w_i + w_j).n dt / 2`` (YADE ``ScGeom::rotate``, "twist axis"), so a pair spinning
  together as a rigid body about its normal carries its shear force with it.

Both are exact rotations (a unit quaternion), so a stored vector keeps its length.

The plugin's material in 3D
---------------------------
A 3D plugin's ``material(params)`` returns the same :class:`rocklab.contact.law.ContactMaterial`;
two fields read differently for spheres: ``wall_emod_pa`` gives the sphere-plane stiffness
``k_n,w = pi R E_w`` (PFC 6 linear model, ``A = pi R^2``, ``L = R``), and
``floor_stiffness_n_m`` is per metre of the sphere's radius (the timestep of a sphere without
contacts uses it times ``R``). The Python-side hooks are the 2D ones, on a
:class:`rocklab.engine.model3d.Model3D` (its ``contact_geometry`` returns the normal's three
components; its contacts carry ``nrm``, each contact's last normal).

The crack log in 3D
-------------------
``log.ev`` holds the columns :data:`EVENT_COLUMNS_3D` (the 2D ones plus ``z_m``, the shear
force's magnitude, and the twisting and bending moments' magnitudes); :func:`log_break3`
appends one event.
"""
from __future__ import annotations

from typing import NamedTuple

from numba import njit

#: the crack log's columns in 3D (one array each, in this order)
EVENT_COLUMNS_3D = ("step", "time_s", "x_m", "y_m", "z_m", "particle_i", "particle_j", "mode",
                    "normal_force_n", "shear_force_n", "twist_moment_nm", "bend_moment_nm")


class Pair3(NamedTuple):
    """One ball-ball pair's kinematics in one step, as the 3D engine hands it to ``interact``.

    The engine's formulation (:mod:`rocklab.engine.kernel3d`; Itasca PFC 6 manual, "Contact
    Resolution"): ``n = (x_j - x_i)/d``, contact point at the middle of the overlap, relative
    velocity of ``j`` with respect to ``i`` at the contact point
    ``v_c = (v_j - v_i) - (l_i w_i + l_j w_j) x n``.
    """

    i: int
    """first sphere (``i < j``)"""
    j: int
    """second sphere; the returned force and couple act on it"""
    ri: float
    """radius of ``i`` [m]"""
    rj: float
    """radius of ``j`` [m]"""
    nx: float
    """unit normal from ``i`` to ``j``, x [-]"""
    ny: float
    """unit normal, y [-]"""
    nz: float
    """unit normal, z [-]"""
    overlap: float
    """``ri + rj - d`` [m] (negative: a gap)"""
    li: float
    """lever arm from the centre of ``i`` to the contact point, ``ri - overlap/2`` [m]"""
    lj: float
    """lever arm from the centre of ``j`` to the contact point, ``rj - overlap/2`` [m]"""
    dun: float
    """this step's relative normal displacement increment ``v_c.n dt``, opening positive [m]"""
    dusx: float
    """this step's relative shear displacement increment ``(v_c - (v_c.n) n) dt``, x [m]"""
    dusy: float
    """shear displacement increment, y [m]"""
    dusz: float
    """shear displacement increment, z [m]"""
    dthx: float
    """this step's relative rotation increment ``(w_j - w_i) dt``, x [rad] (the law splits it
    into the twist ``(dtheta.n) n`` and the bend ``dtheta - (dtheta.n) n``)"""
    dthy: float
    """relative rotation increment, y [rad]"""
    dthz: float
    """relative rotation increment, z [rad]"""
    px: float
    """contact point, x [m]"""
    py: float
    """contact point, y [m]"""
    pz: float
    """contact point, z [m]"""
    q0: float
    """the contact frame's rotation this step, unit quaternion, scalar part [-]"""
    q1: float
    """quaternion, x part [-]"""
    q2: float
    """quaternion, y part [-]"""
    q3: float
    """quaternion, z part [-]"""


@njit(inline="always", cache=True)
def rotate_history(pair, vx, vy, vz):
    """A history vector ``v`` of the previous step carried into this step's contact frame:
    ``v' = q v q*`` with the frame rotation ``q`` of ``pair`` (module docstring), computed as
    ``t = 2 u x v``, ``v' = v + q0 t + u x t`` (``u = (q1, q2, q3)``). Returns ``v'``."""
    ux = pair.q1
    uy = pair.q2
    uz = pair.q3
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    return (vx + pair.q0 * tx + (uy * tz - uz * ty),
            vy + pair.q0 * ty + (uz * tx - ux * tz),
            vz + pair.q0 * tz + (ux * ty - uy * tx))


@njit(inline="always", cache=True)
def shear_update(pair, hx, hy, hz, k):
    """A shear force ``h`` [N] of the previous step carried into this step's frame
    (:func:`rotate_history`), incremented, ``h <- h - k d(delta_s)`` (``k`` the shear stiffness
    [N/m]), and kept in the contact plane (the rotation keeps it there up to round-off: the
    normal component left is taken off). Returns the new vector."""
    nx = pair.nx
    ny = pair.ny
    nz = pair.nz
    fx, fy, fz = rotate_history(pair, hx, hy, hz)
    fx -= k * pair.dusx
    fy -= k * pair.dusy
    fz -= k * pair.dusz
    s = fx * nx + fy * ny + fz * nz
    fx -= s * nx
    fy -= s * ny
    fz -= s * nz
    return fx, fy, fz


@njit(inline="always", cache=True)
def log_break3(log, nev, pair, x, y, z, mode, normal_force_n, shear_force_n, twist_moment_nm,
               bend_moment_nm):
    """Append one break of ``pair`` at ``(x, y, z)`` [m] to the 3D crack log as event ``nev``
    (forces [N] and moment magnitudes [N m] as the law carries them, normal force
    tension-positive); returns ``nev + 1`` (an event beyond the buffers is counted, not
    written)."""
    ev = log.ev
    if nev < len(ev[0]):
        ev[0][nev] = log.step
        ev[1][nev] = log.time
        ev[2][nev] = x
        ev[3][nev] = y
        ev[4][nev] = z
        ev[5][nev] = pair.i
        ev[6][nev] = pair.j
        ev[7][nev] = mode
        ev[8][nev] = normal_force_n
        ev[9][nev] = shear_force_n
        ev[10][nev] = twist_moment_nm
        ev[11][nev] = bend_moment_nm
    return nev + 1
