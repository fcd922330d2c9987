"""VTK/ParaView export of a run file's frames (after the run, never inside the loop).

For each test ``<k>_<test>`` and each regular frame ``j`` (``frames: N`` in the spec gives N
frames at regular axial-strain intervals; YADE ``VTKRecorder`` naming)::

    OUT/<k>_<test>.pvd                         the time series (one DataSet per frame and part)
    OUT/<k>_<test>_spheres.pvd, _bonds, _cracks  the same series, one part each (what the state
                                               file opens)
    OUT/<k>_<test>/<k>_<test>-spheres-<j>.vtu  particles: vertex cloud, point data radius [m],
                                               velocity [m/s] (vector, z = 0), omega [rad/s], id
    OUT/<k>_<test>/<k>_<test>-bonds-<j>.vtu    bonds: line cells between particle centres, cell
                                               data bond_state (3 intact, 1 broken in tension,
                                               2 broken in shear), broken (0/1), normal_force_n [N]
    OUT/<k>_<test>/<k>_<test>-cracks-<j>.vtu   crack events up to the frame's step (if any), as
                                               PFC draws them: one line cell per crack across the
                                               bond (through the contact point, perpendicular to
                                               the line of centres, at the frame's positions),
                                               cell data mode (1 tensile, 2 shear), width_m (the
                                               bond's width 2 lambda min(R1, R2)),
                                               orientation_deg (0 horizontal, 90 axial), step,
                                               time_s, normal_force_n, shear_force_n (a frame
                                               before the first crack: one zero-length cell of
                                               mode 0, so the series keeps every frame)
    OUT/<k>_<test>/<k>_<test>-*-<label>.vtu    the extra frame at the peak stress (label peak, or
                                               c5_peak ... per triaxial stage; not in the series)
    OUT/rocklab.pvsm                           ParaView state: every test's particles, bonds and
                                               cracks in one render view (File > Load State)

In the ``.pvd`` the particles are part 0, the bonds part 1 and the cracks part 2, so ParaView
opens one multiblock per test and steps through the frames (timestep = frame index; each file
carries the frame's ``step`` and ``axial_strain`` as field data). 2D runs use z = 0. Render the
spheres with "Point Gaussian" scaled by ``radius`` (the state file does).
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from pyevtk.hl import pointsToVTK, unstructuredGridToVTK
from pyevtk.vtk import VtkGroup, VtkLine

from rocklab.labtests.base import Frame, TestResult
from rocklab.results.derived import bond_radius_multiplier, crack_geometry
from rocklab.results.store import RunRecord, _as_run, _safe_name

__all__ = ["export_vtk", "write_frame_vtk"]


def _c(a, dtype=np.float64) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=dtype))


def _field_data(frame: Frame) -> dict:
    return {"step": np.array([int(frame.step)], dtype=np.int64),
            "axial_strain": np.array([float(frame.axial_strain)], dtype=np.float64)}


def write_frame_vtk(frame: Frame, out_dir: str | os.PathLike, name: str, index: int | str = 0,
                    cracks: dict[str, np.ndarray] | None = None,
                    lam: float = 1.0) -> dict[str, Path]:
    """Write one frame as ``<name>-spheres-<index>.vtu``, ``-bonds-`` and (if any) ``-cracks-``.

    Returns ``{"spheres": path, "bonds": path, "cracks": path}`` for the files written.
    """
    base = os.path.join(os.fspath(out_dir), name)
    tag = index if isinstance(index, str) else f"{int(index):04d}"
    n = len(frame.x)
    x, y, z = _c(frame.x), _c(frame.y), np.zeros(n)
    out: dict[str, Path] = {}
    if n:
        data = {"radius": _c(frame.radius),
                "velocity": (_c(frame.vx), _c(frame.vy), np.zeros(n)),
                "omega": _c(frame.omega),
                "id": np.arange(n, dtype=np.int64)}
        out["spheres"] = Path(pointsToVTK(f"{base}-spheres-{tag}", x.copy(), y.copy(), z.copy(),
                                          data=data, fieldData=_field_data(frame)))
        bi = _c(frame.bond_i, np.int64)
        bj = _c(frame.bond_j, np.int64)
        m = len(bi)
        conn = np.empty(2 * m, dtype=np.int64)
        conn[0::2] = bi
        conn[1::2] = bj
        state = _c(frame.bond_state, np.int8)
        cell = {"bond_state": state,
                "broken": _c(state != 3, np.int8),
                "normal_force_n": _c(frame.bond_normal_force_n)}
        out["bonds"] = Path(unstructuredGridToVTK(
            f"{base}-bonds-{tag}", x.copy(), y.copy(), z.copy(), connectivity=conn,
            offsets=_c(2 * np.arange(1, m + 1), np.int64),
            cell_types=np.full(m, VtkLine.tid, dtype=np.uint8), cellData=cell,
            pointData={"radius": _c(frame.radius)}, fieldData=_field_data(frame)))
    if cracks is not None and n:
        geo = crack_geometry(cracks, frame, lam, up_to_step=frame.step)
        if not len(geo["mode"]):
            # no crack yet: one zero-length placeholder cell (mode 0) keeps the cracks series
            # in step with the frames (VTK cannot hold an empty piece)
            cx, cy = float(np.mean(frame.x)), float(np.mean(frame.y))
            geo = {"x0": np.array([cx]), "x1": np.array([cx]), "y0": np.array([cy]),
                   "y1": np.array([cy]), "mode": np.zeros(1, np.int8),
                   "step": np.array([frame.step], np.int64), "width_m": np.zeros(1),
                   "orientation_deg": np.zeros(1), "index": np.zeros(0, np.int64)}
        m = len(geo["mode"])
        if m:
            # one VTK_LINE per crack: across the bond, through the contact point, of its width
            px = _c(np.column_stack([geo["x0"], geo["x1"]]).ravel())
            py = _c(np.column_stack([geo["y0"], geo["y1"]]).ravel())
            keep = geo["index"]
            cdata = {"mode": _c(geo["mode"], np.int8), "step": _c(geo["step"], np.int64),
                     "width_m": _c(geo["width_m"]),
                     "orientation_deg": _c(geo["orientation_deg"])}
            for col in ("time_s", "normal_force_n", "shear_force_n"):
                if col in cracks:
                    vals = np.asarray(cracks[col], dtype=np.float64)[keep]
                    cdata[col] = _c(vals if len(vals) == m else np.zeros(m))
            out["cracks"] = Path(unstructuredGridToVTK(
                f"{base}-cracks-{tag}", px, py, np.zeros(2 * m), connectivity=_c(
                    np.arange(2 * m), np.int64), offsets=_c(2 * np.arange(1, m + 1), np.int64),
                cell_types=np.full(m, VtkLine.tid, dtype=np.uint8), cellData=cdata,
                fieldData=_field_data(frame)))
    return out


_PARTS = {"spheres": "0", "bonds": "1", "cracks": "2"}


def _is_peak(frame: Frame) -> bool:
    return frame.label == "peak" or frame.label.endswith("_peak")


def _frames_of(test: TestResult, every: int) -> list[Frame]:
    """The regular frames (the extra ``peak`` frame is written apart), every N-th."""
    frames = [f for f in test.frames if not _is_peak(f)]
    if every <= 1 or len(frames) <= 2:
        return frames
    keep = frames[::every]
    if keep[-1] is not frames[-1]:  # always keep the last state (the failure pattern)
        keep.append(frames[-1])
    return keep


def export_vtk(run_path: str | os.PathLike | RunRecord, out_dir: str | os.PathLike, *,
               every: int = 1, state: bool = True) -> list[Path]:
    """Export every test's frames of a run file to VTK; returns the paths written.

    Parameters
    ----------
    run_path : path-like or RunRecord
        A run file (any status) or a record already read.
    out_dir : path-like
        Created if needed; existing files of the same names are replaced.
    every : int
        Keep every N-th frame (the last frame is always kept).
    state : bool
        Also write ``OUT/rocklab.pvsm``, a ParaView state that opens every test's particles,
        bonds and cracks (File > Load State).

    Returns
    -------
    list[Path]
        The ``.vtu`` files, one ``.pvd`` collection per test that has frames (all parts), one
        per part (``<k>_<test>_spheres.pvd`` ...), the peak frame's files and the state file.
    """
    from rocklab.results.derived import cracks_for_frame

    run = _as_run(run_path)
    lam = bond_radius_multiplier(run.spec_resolved)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    series: list[dict] = []
    for k, test in enumerate(run.tests):
        frames = _frames_of(test, max(1, int(every)))
        if not frames:
            continue
        name = f"{k}_{_safe_name(test.test)}"
        sub = out_dir / name
        sub.mkdir(exist_ok=True)
        group = VtkGroup(os.fspath(out_dir / name))
        parts = {kind: VtkGroup(os.fspath(out_dir / f"{name}_{kind}")) for kind in _PARTS}
        used = set()
        for j, frame in enumerate(frames):
            # every frame gets a cracks file (a placeholder before the first crack, and for
            # the stages of a triaxial test other than the last, whose crack log is not kept)
            files = write_frame_vtk(frame, sub, name, j, cracks_for_frame(test, frame) or {},
                                    lam)
            for kind, path in files.items():
                group.addFile(os.fspath(path), sim_time=j, group=frame.label,
                              part=_PARTS[kind], name=kind)
                # the per-part series live beside the .pvd too: paths relative to out_dir
                parts[kind].addFile(os.fspath(path), sim_time=j)
                used.add(kind)
            written += files.values()
        group.save()
        written.append(out_dir / f"{name}.pvd")
        for kind in _PARTS:
            if kind in used:
                parts[kind].save()
                written.append(out_dir / f"{name}_{kind}.pvd")
        for frame in (f for f in test.frames if _is_peak(f)):
            written += write_frame_vtk(frame, sub, name, _safe_name(frame.label),
                                       cracks_for_frame(test, frame) or {}, lam).values()
        series.append({"name": name, "test": test.test, "frames": len(frames),
                       "parts": {kind: (out_dir / f"{name}_{kind}.pvd").resolve()
                                 for kind in _PARTS if kind in used}})
    if state and series:
        written.append(write_state(out_dir / "rocklab.pvsm", series))
    return written


def write_state(path: str | os.PathLike, series: list[dict]) -> Path:
    """A ParaView state file (XML, ``.pvsm``; Jinja2 template ``templates/rocklab.pvsm.j2``)
    opening each series' parts: spheres as Point Gaussian scaled by ``radius``, bonds coloured
    by ``bond_state``, cracks (oriented segments) coloured by ``mode`` in one render view.
    File names are absolute (the state opens in place); to open a moved folder, ParaView's
    Load State dialog offers "Search files under specified directory"."""
    from jinja2 import Environment, PackageLoader, select_autoescape

    env = Environment(loader=PackageLoader("rocklab.results", "templates"),
                      autoescape=select_autoescape(["pvsm", "j2", "html"]),
                      trim_blocks=True, lstrip_blocks=True)
    sources = []
    pid = 1000
    for s in series:
        for kind, file in s["parts"].items():
            sources.append({"id": pid, "rep": pid + 1, "name": f"{s['name']}_{kind}",
                            "kind": kind, "file": os.fspath(file)})
            pid += 10
    text = env.get_template("rocklab.pvsm.j2").render(sources=sources, view_id=10)
    path = Path(path)
    path.write_text(text, encoding="utf-8")
    return path
