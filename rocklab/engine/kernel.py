"""The jitted time loop: contact forces, walls, servo, integration and neighbour search.

One call advances the model by many steps without returning to Python (a Python-level step of
10k particles costs ~100 us in numpy alone, 20 % of a jitted step):
Python only orchestrates between chunks. Everything the loop calls is a scalar-in/scalar-out
``@njit`` helper that LLVM inlines; array-taking helpers appear only in the rarely run neighbour
rebuild.

The loop is composed per contact law (the seam of :mod:`rocklab.contact.law`): this module holds
the law-free parts (cell lists, candidate pairs, status codes) and :func:`for_law`, which
generates the law-bound loop of :mod:`rocklab.engine.kernel_template` for one law module, writes
it to the kernel cache and imports it, so numba inlines the law and caches the compiled loop
(one generated module per law, as PySPH generates its kernels). A law module that declares
``DIMENSION = 3`` gets the 3D loop instead (:mod:`rocklab.engine.kernel3d`, spheres with six
degrees of freedom; its template :mod:`rocklab.engine.kernel3d_template`); this module's 2D
template and the loops generated from it are unchanged by it.

Formulation
-----------
* Kinematics of a ball-ball pair ``(i, j)``: ``n = (x_j - x_i)/d``, ``t = (-n_y, n_x)``,
  overlap ``u = R_i + R_j - d``; contact point at the middle of the overlap, lever arms
  ``R_i - u/2`` and ``R_j - u/2``. Relative velocity of ``j`` with respect to ``i`` at the contact:
  ``v_n = (v_j - v_i).n`` (opening positive), ``v_s = (v_j - v_i).t - (l_i w_i + l_j w_j)``;
  increments ``d(delta) = v dt``, ``d(theta) = (w_j - w_i) dt`` (PFC manual, contact
  resolution).
* Forces: the contact law's ``interact`` (:mod:`rocklab.contact.law`) returns the force on ``j``,
  ``F_n n + F_s t`` (``F_n`` compression-positive), and a couple ``M`` about the contact point;
  ``i`` gets the opposite. Moments: ``M - l_j F_s`` on ``j`` and ``-M - l_i F_s`` on ``i``. The
  laws themselves (linear, parallel bond, flat joint, third-party) document their equations.
* Walls: one-sided segments, normal force ``k_n,w * overlap`` with ``k_n,w = 2 t E`` (frictionless).
* Motion: leap-frog (PFC's velocity-Verlet with half-step velocities) with Cundall's local
  non-viscous damping per degree of freedom, ``F_d = -alpha |F| sign(v)`` (P&C 2004 eq. 11).
* Timestep: ``dt = safety * min_p min(sqrt(m_p / k_t,p), sqrt(I_p / k_r,p))`` with the
  translational and rotational stiffness sums of each particle's contacts, as each law states
  them (PFC manual, "Mechanical timestep determination"), re-estimated at every neighbour
  rebuild.
* Neighbour search: cell list by counting sort, Verlet skin; pairs within ``R_i + R_j + skin``
  are candidates; rebuild when a particle or wall has moved more than ``skin/2``. Contacts are
  kept sorted by key ``i N + j``; each contact's state row is carried over by a sorted
  merge-join, and a contact its law calls persistent (an intact bond) is never dropped.
* Threads (``RunControl.threads > 1``, for one large specimen): the force phase runs in two
  ``prange`` loops, each contact's force and moments into per-contact arrays (the law writes
  only its own contact's row), then each particle's sum over its contacts in ascending contact
  order: its contacts as ``j`` through a CSR built at every rebuild, then its contiguous run of
  contacts as ``i`` (the list is sorted by ``i N + j``, ``i < j``); crack events go to per-block
  logs appended in contact order; the integration is a ``prange`` loop over particles. No
  atomics, and the numbers are the same for any thread count, bit for bit. The default
  (``threads = 1``) is the serial loop, unchanged.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.util
import math
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType

import numpy as np
from numba import njit

from rocklab.contact.law import Pair


# no 'nnan'/'ninf': the blow-up check needs isnan to survive (numba issue #2919).
# no 'contract': with it, numba 0.68's in-process compile and the object code it caches fuse
# multiply-adds differently, so the process that compiled a loop and every later one that loads
# it from the cache gave other numbers for one spec and seed (main job Brazilian, packing 1:
# 91,750 steps / TS 8.0036 MPa against 61,000 / 7.9862); tests/engine/test_kernel_cache.py
FASTMATH = {"nsz", "arcp", "afn", "reassoc"}
# the 3D loop (rocklab.engine.kernel3d_template) also without 'reassoc': with it, the process
# that compiled the 3D loop and one that loaded it gave other numbers (a 752-sphere cylinder's
# UCS, parallel bond, seed 1, 2026-12-25: 63.13 MPa compiled, 61.81 MPa loaded; without it
# 53.14 MPa both; 'afn' alone changed nothing); tests/engine/test_kernel_cache.py
FASTMATH_3D = FASTMATH - {"reassoc"}

OK = 0
NEED_GROW = 1
BLOWUP_NAN = 3
BLOWUP_VELOCITY = 4

# indices into the int64 ``counters`` array shared with Python
C_NCONTACTS = 0
C_NWALLCONTACTS = 1
C_NEED_REBUILD = 2
C_NEVENTS = 3
C_REQUIRED_CAPACITY = 4
C_STEP = 5
C_NREBUILDS = 6
C_BAD_PARTICLE = 7
C_REQUIRED_WALL_CAPACITY = 8
N_COUNTERS = 10

# indices into the float64 ``clock`` array
T_TIME = 0
T_DT = 1
T_DT_CRIT = 2
N_CLOCK = 4


# The integer bookkeeping of the neighbour search, shared by the 2D and the 3D cell lists
# (rocklab.engine.kernel3d): inlined at numba's IR level, so each search compiles as if written
# out, and, integers only, gives the same keys in the same order either way.
@njit(inline="always", cache=True)
def cell_order(cell_of, start):
    """The counting sort's second half: ``start`` holds each cell's count at ``start[c + 1]``
    and becomes the cells' offsets (``start[c]:start[c + 1]``); returns ``order``, the particles
    cell by cell (ascending index within a cell)."""
    n = len(cell_of)
    for c in range(len(start) - 1):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for p in range(n):
        c = cell_of[p]
        order[fill[c]] = p
        fill[c] += 1
    return order


@njit(inline="always", cache=True)
def append_key(keys, count, capacity, key):
    """``key`` written at ``keys[count]`` while the list has room (``count < capacity``); the new
    count either way (a count above the capacity asks for a larger list)."""
    if count < capacity:
        keys[count] = key
    return count + 1


@njit(inline="always", cache=True)
def sort_group(keys, first, count, capacity):
    """Sort ``keys[first:count]`` in place (insertion sort: a particle has few candidates), if
    the list held them all (``count <= capacity``). With the groups of ascending particles in
    turn, the whole list is then sorted, without a global sort (which cost a third of the
    search at 10^5)."""
    if count <= capacity:
        for a in range(first + 1, count):
            k = keys[a]
            b = a - 1
            while b >= first and keys[b] > k:
                keys[b + 1] = keys[b]
                b -= 1
            keys[b + 1] = k


@njit(inline="always", cache=True)
def _move_row(c_i, c_j, cf, cs, normals, src, dst):
    """Copy contact ``src`` (its pair, its state row, its previous normal) to row ``dst``."""
    c_i[dst] = c_i[src]
    c_j[dst] = c_j[src]
    for k in range(cf.shape[1]):
        cf[dst, k] = cf[src, k]
    for k in range(cs.shape[1]):
        cs[dst, k] = cs[src, k]
    for k in range(normals.shape[1]):
        normals[dst, k] = normals[src, k]


@njit(cache=True)
def merge_contacts(c_i, c_j, cf, cs, normals, nold, keys, nnew, n, persistent):
    """Merge the old contact rows (sorted by key ``i*N + j``) with the new candidates' sorted
    ``keys`` in place, and return the number of rows: an old row stays when its pair is a
    candidate again or ``persistent[a]`` (the law's call: an intact bond), every new candidate
    gets a row of zeros (a fresh contact, by the law contract). ``normals``: a float row per
    contact carried with it (3D: the previous normal; 2D: none, zero columns).

    In place, with no scratch copy of the state rows (at 10^5 contacts a fresh copy, its
    zeroing and its page faults cost more than the candidate search): first the keys only,
    which old rows stay and how many new ones come in; then the rows that stay are packed to
    the front in order (each moves down or not at all), and finally, from the back, each goes
    to its place among the new rows (each moves up or not at all). The caller has checked the
    capacity (``nnew`` plus the persistent rows).
    """
    top = np.iinfo(np.int64).max  # above every pair's key: the end of a list
    keep = np.zeros(max(nold, 1), dtype=np.bool_)
    a = 0
    b = 0
    nkeep = 0
    ninsert = 0
    while a < nold or b < nnew:
        ko = c_i[a] * n + c_j[a] if a < nold else top
        kn = keys[b] if b < nnew else top
        if ko <= kn:
            if ko == kn or persistent[a]:
                keep[a] = True
                nkeep += 1
            if ko == kn:
                b += 1
            a += 1
        else:
            ninsert += 1
            b += 1
    w = 0
    for a in range(nold):
        if keep[a]:
            if w != a:
                _move_row(c_i, c_j, cf, cs, normals, a, w)
            w += 1
    out = nkeep + ninsert
    a = nkeep - 1
    b = nnew - 1
    for o in range(out - 1, -1, -1):
        ko = c_i[a] * n + c_j[a] if a >= 0 else -1
        kn = keys[b] if b >= 0 else -1
        if ko >= kn:
            if o != a:
                _move_row(c_i, c_j, cf, cs, normals, a, o)
            if ko == kn:
                b -= 1
            a -= 1
        else:
            c_i[o] = kn // n
            c_j[o] = kn % n
            for k in range(cf.shape[1]):
                cf[o, k] = 0.0
            for k in range(cs.shape[1]):
                cs[o, k] = 0
            for k in range(normals.shape[1]):
                normals[o, k] = 0.0
            b -= 1
    return out


@njit(cache=True)
def _cell_list3(x, y, z, lo, cell, nc):
    """Counting sort of the spheres into ``nc = (ncx, ncy, ncz)`` cells of size ``cell`` [m]
    from the corner ``lo = (xmin, ymin, zmin)``: ``(cell_of, start, order)``."""
    n = len(x)
    ncx, ncy, ncz = nc
    cell_of = np.empty(n, dtype=np.int64)
    start = np.zeros(ncx * ncy * ncz + 1, dtype=np.int64)
    for p in range(n):
        cx = min(max(int((x[p] - lo[0]) / cell), 0), ncx - 1)
        cy = min(max(int((y[p] - lo[1]) / cell), 0), ncy - 1)
        cz = min(max(int((z[p] - lo[2]) / cell), 0), ncz - 1)
        c = (cz * ncy + cy) * ncx + cx
        cell_of[p] = c
        start[c + 1] += 1
    return cell_of, start, cell_order(cell_of, start)


@njit(cache=True)
def candidate_keys3(x, y, z, r, skin, capacity):
    """Sorted keys ``i*N + j`` (i < j) of sphere pairs closer than ``R_i + R_j + skin``.

    Returns ``(keys, count)``; if ``count > capacity`` only the count is meaningful. The keys
    come out grouped by i, each group ascending.
    """
    n = len(x)
    keys = np.empty(max(capacity, 1), dtype=np.int64)
    if n < 2:
        return keys, 0
    xmin, xmax, ymin, ymax, zmin, zmax = x[0], x[0], y[0], y[0], z[0], z[0]
    rmax = 0.0
    for p in range(n):
        xmin = min(xmin, x[p])
        xmax = max(xmax, x[p])
        ymin = min(ymin, y[p])
        ymax = max(ymax, y[p])
        zmin = min(zmin, z[p])
        zmax = max(zmax, z[p])
        rmax = max(rmax, r[p])
    cell = 2.0 * rmax + skin
    ncx = int((xmax - xmin) / cell) + 1
    ncy = int((ymax - ymin) / cell) + 1
    ncz = int((zmax - zmin) / cell) + 1
    # spheres flying apart must not make the grid explode in memory
    while ncx * ncy * ncz > 4 * n + 64:
        cell *= 2.0
        ncx = int((xmax - xmin) / cell) + 1
        ncy = int((ymax - ymin) / cell) + 1
        ncz = int((zmax - zmin) / cell) + 1
    cell_of, start, order = _cell_list3(x, y, z, (xmin, ymin, zmin), cell, (ncx, ncy, ncz))
    count = 0
    for p in range(n):
        first = count
        c = cell_of[p]
        cx = c % ncx
        cy = (c // ncx) % ncy
        cz = c // (ncx * ncy)
        # the 27 cells about (cx, cy, cz) that exist, in ascending order
        for qz in range(max(cz - 1, 0), min(cz + 2, ncz)):
            for qy in range(max(cy - 1, 0), min(cy + 2, ncy)):
                for qx in range(max(cx - 1, 0), min(cx + 2, ncx)):
                    qc = (qz * ncy + qy) * ncx + qx
                    for k in range(start[qc], start[qc + 1]):
                        q = order[k]
                        if q <= p:
                            continue
                        dx = x[q] - x[p]
                        dy = y[q] - y[p]
                        dz = z[q] - z[p]
                        reach = r[p] + r[q] + skin
                        if dx * dx + dy * dy + dz * dz < reach * reach:
                            count = append_key(keys, count, capacity, p * n + q)
        sort_group(keys, first, count, capacity)
    return keys, count


@njit(cache=True)
def candidate_keys(x, y, r, skin, capacity):
    """Sorted keys ``i*N + j`` (i < j) of disk pairs closer than ``R_i + R_j + skin``: the
    sphere search (:func:`candidate_keys3`) in the plane ``z = 0``, whose one layer of cells
    and ``dz = 0`` give the 2D search's keys exactly.

    Returns ``(keys, count)``; if ``count > capacity`` only the count is meaningful.
    """
    return candidate_keys3(x, y, np.zeros(len(x)), r, skin, capacity)


@njit(inline="always", cache=True)
def velocity_ok(vx, vy, w, vlim2):
    """Speed within the limit and a finite spin (false for NaN, as ``<=`` and ``==`` are)."""
    return vx * vx + vy * vy <= vlim2 and w == w


# The pair kinematics of both force phases of the template, written once. They take the
# particle arrays, but they are inlined at numba's IR level (inline="always") into contact loops
# compiled without the runtime (_nrt=False), so no reference count is touched per contact;
# measured with benchmarks/seam_ab.sh against the loops written out twice (issue 30).
@njit(inline="always", cache=True)
def pair_separation(P, i, j):
    """``(dx, dy, d^2, R_i + R_j)`` of disks ``i, j`` [m, m, m^2, m]: enough to decide whether
    they touch (``d^2 < (R_i + R_j)^2``) before any square root is taken."""
    dx = P.x[j] - P.x[i]
    dy = P.y[j] - P.y[i]
    return dx, dy, dx * dx + dy * dy, P.r[i] + P.r[j]


@njit(inline="always", cache=True)
def pair_kinematics(P, i, j, dx, dy, d2, rsum, dt, t):
    """The :class:`rocklab.contact.law.Pair` of disks ``i < j`` in a step of ``dt`` [s], from
    their :func:`pair_separation`; ``t`` is the disk thickness [m]. The formulation is the
    module docstring's (PFC manual, contact resolution): contact point at the middle of the
    overlap, increments ``v dt`` of the relative velocity at the contact point."""
    ri = P.r[i]
    rj = P.r[j]
    w = P.w
    d = math.sqrt(d2)
    invd = 1.0 / d
    nx = dx * invd
    ny = dy * invd
    overlap = rsum - d
    li = ri - 0.5 * overlap
    lj = rj - 0.5 * overlap
    dvx = P.vx[j] - P.vx[i]
    dvy = P.vy[j] - P.vy[i]
    vn = dvx * nx + dvy * ny
    vs = -dvx * ny + dvy * nx - (li * w[i] + lj * w[j])
    return Pair(i, j, ri, rj, nx, ny, overlap, li, lj, vn * dt, vs * dt, (w[j] - w[i]) * dt,
                P.x[i] + li * nx, P.y[i] + li * ny, t)


TEMPLATE = Path(__file__).with_name("kernel_template.py")
_LAW_TOKEN = "__LAW_MODULE__"


def _law_sources(law_module: str) -> list[Path]:
    """Files whose code the generated loop inlines: the law module and the contact package."""
    import rocklab.contact

    spec = importlib.util.find_spec(law_module)
    if spec is None or spec.origin is None:
        raise ImportError(f"contact law module {law_module!r} cannot be found")
    files = {Path(spec.origin)} | set(Path(rocklab.contact.__file__).parent.glob("*.py"))
    return sorted(files)


def kernel_cache_dir() -> Path:
    """Where generated loops live: ``$ROCKLAB_KERNEL_DIR`` if set, else
    ``$ROCKLAB_CACHE_DIR/kernels`` (default ``~/.cache/rocklab/kernels``).

    A generated file's name is a hash of everything it is made of, so any number of processes
    and specimen caches can share one folder (the tests keep a private specimen cache per
    session but share the kernels, which numba then compiles once, not once per session)."""
    own = os.environ.get("ROCKLAB_KERNEL_DIR")
    if own:
        return Path(own)
    root = os.environ.get("ROCKLAB_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache",
                                                               "rocklab")
    return Path(root) / "kernels"


def law_dimension(law_module: str) -> int:
    """The dimension a contact-law module declares, its module constant ``DIMENSION`` (3: a
    sphere law, :mod:`rocklab.contact.law3d`); 2 for a module without it (every 2D law)."""
    dim = getattr(importlib.import_module(law_module), "DIMENSION", 2)
    if dim not in (2, 3):
        raise ValueError(f"contact law module {law_module!r}: DIMENSION must be 2 or 3 "
                         f"(got {dim!r})")
    return int(dim)


#: the loops' functions as numba loaded them from its on-disk cache, by (law module, function,
#: variant, template) (:func:`loaded`)
_LOADED: dict[tuple, object] = {}


def loaded(law_module: str, name: str, args: tuple, variant: object = None,
           template: Path | None = None):
    """The jitted function ``name`` of the loop composed with ``law_module``
    (:func:`for_law`), as numba loads it from its on-disk cache for the types of ``args``;
    where the cache lacks it, a child process compiles it and caches it first
    (:func:`_compile_in_child`), so that no process runs a loop it compiled itself.

    Why: the process that compiled a loop and one that loaded the same loop from the cache
    gave other numbers with 'reassoc' among the fastmath flags (numba 0.68): the 2D flat joint's
    UCS, Brazilian and triaxial on an 8 x 16 mm rectangle and a 10 mm disk (installation gap
    0.3, seed 3), 2026-12-25: TS 20.737 MPa compiled, 18.680 MPa loaded; loading it again in
    the process that had compiled it still gave the compiled figure. So a fresh machine's
    first run, every CI run and the first worker after a change printed other figures than the
    records (most of which ran on loaded loops). Loading in every process keeps 'reassoc' (its
    speed) and the records' numbers (tests/engine/test_kernel_cache.py). ``variant``: a key for
    argument types that differ between calls (the 2D loop's thread arrays or None); the types
    of ``args`` are taken once per variant (``numba.typeof`` costs about 0.6 ms a call). Where
    the child cannot cache it (an unwritable cache folder), this process compiles it, with a
    warning. ``template``: as for :func:`for_law` (the tests' frozen loops).
    """
    key = (law_module, name, variant, template)
    fn = _LOADED.get(key)
    if fn is not None:
        return fn
    import numba

    module = for_law(law_module, template)
    fn = getattr(module, name)
    if not hasattr(fn, "stats"):  # NUMBA_DISABLE_JIT: the plain Python function
        return fn
    signature = tuple(numba.typeof(a) for a in args)
    if not _in_cache(fn, signature):
        _compile_in_child(module, name, signature)
    misses = sum(fn.stats.cache_misses.values())
    fn.compile(signature)  # a load from the cache (a compile here only where the child failed)
    if sum(fn.stats.cache_misses.values()) > misses:
        import warnings

        warnings.warn(f"the loop of {law_module} was compiled in this process, not loaded from "
                      f"numba's cache ({fn.stats.cache_path}): its numbers can differ from a "
                      "process that loads it", RuntimeWarning, stacklevel=2)
    _LOADED[key] = fn
    return fn


def _in_cache(fn, signature: tuple) -> bool:
    """Whether numba's on-disk cache holds ``fn`` for ``signature`` (its index, read without
    loading the code)."""
    try:
        cache_file = fn._cache._cache_file
        index = cache_file._load_index()
        target = fn._cache._index_key(signature, fn.targetctx.codegen())
        return target in index
    except Exception:  # another numba's internals: assume it is not there (the child checks)
        return False


def _compile_in_child(module: ModuleType, name: str, signature: tuple) -> None:
    """Compile ``module.name`` for ``signature`` in a child process, which caches it (numba's
    on-disk cache, this process's ``NUMBA_CACHE_DIR``), so that this process loads it."""
    import pickle
    import subprocess

    code = ("import importlib.util, pickle, sys\n"
            "spec = importlib.util.spec_from_file_location(sys.argv[1], sys.argv[2])\n"
            "module = importlib.util.module_from_spec(spec)\n"
            "sys.modules[sys.argv[1]] = module\n"
            "spec.loader.exec_module(module)\n"
            "getattr(module, sys.argv[3]).compile(pickle.loads(sys.stdin.buffer.read()))\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    subprocess.run([sys.executable, "-c", code, module.__name__, module.__file__, name],
                   input=pickle.dumps(signature), env=env, check=False, capture_output=True)


@functools.lru_cache(maxsize=None)
def for_law(law_module: str, template: Path | None = None) -> ModuleType:
    """The time loop composed with the contact law in ``law_module`` (generated, cached).

    The loop is the 2D one (:data:`TEMPLATE`) for a 2D law and the 3D one
    (:data:`rocklab.engine.kernel3d.TEMPLATE3D`) for a law that declares ``DIMENSION = 3``
    (:func:`law_dimension`); the 2D loop's source is the 2D template's, whatever 3D code exists.
    The generated file's name carries a hash of the template, this module (and, for the 3D
    loop, :mod:`rocklab.engine.kernel3d`), the law's sources and the numba version, so a change
    to any of them gives a new file, and numba's on-disk cache (keyed by file) can never serve a
    loop compiled from other code. ``template``: another template file (the tests compose a
    frozen copy of an earlier loop to prove a change kept its numbers).
    """
    import numba

    engine_files = [Path(__file__)]
    if template is None:
        template = TEMPLATE
        if law_dimension(law_module) == 3:
            from rocklab.engine import kernel3d

            template = kernel3d.TEMPLATE3D
            engine_files.append(Path(kernel3d.__file__))
    source = Path(template).read_text().replace(_LAW_TOKEN, law_module)
    h = hashlib.sha256(source.encode())
    for f in engine_files:
        h.update(f.read_bytes())
    for f in _law_sources(law_module):
        h.update(f.read_bytes())
    h.update(numba.__version__.encode())
    tag = law_module.replace(".", "_")
    name = f"rocklab_kernel_{tag}_{h.hexdigest()[:16]}"
    folder = kernel_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.py"
    if not path.exists():
        # write once, atomically, and never over a file another process has written meanwhile
        # (a hard link fails on an existing name; os.replace would not): rewriting would change
        # the mtime numba's cache checks, and a process that compiled from the first file would
        # find its cache stale
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(f"# generated by rocklab.engine.kernel.for_law({law_module!r}); do not edit\n")
                fh.write(source)
            try:
                os.link(tmp, path)
            except FileExistsError:
                pass  # another process wrote the same source first: keep its file
            except OSError:  # a file system without hard links
                if not path.exists():
                    os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
