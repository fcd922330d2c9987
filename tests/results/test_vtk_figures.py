import pytest
"""VTK export (files parse, counts and values match) and figures (non-empty PNG and SVG)."""
import os
import struct
from pathlib import Path
import xml.etree.ElementTree as ET

import numpy as np

from rocklab.results.figures import envelope_points, plot_run, stages
from rocklab.results.store import write_run
from rocklab.results.vtk import export_vtk

_NP = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "Int8": "<i1",
       "UInt8": "<u1", "UInt64": "<u8"}


def read_vtu(path):
    """Parse a pyevtk .vtu (XML header + raw appended data, UInt64 block headers)."""
    blob = path.read_bytes()
    head, _, tail = blob.partition(b'<AppendedData encoding="raw">')
    assert tail, f"{path}: no appended data"
    root = ET.fromstring(head + b"</VTKFile>")
    assert root.tag == "VTKFile" and root.attrib["type"] == "UnstructuredGrid"
    raw = tail[tail.index(b"_") + 1:]
    piece = root.find("UnstructuredGrid/Piece")
    arrays = {}
    for da in root.iter("DataArray"):
        off = int(da.attrib["offset"])
        (nbytes,) = struct.unpack("<Q", raw[off:off + 8])
        a = np.frombuffer(raw[off + 8: off + 8 + nbytes], dtype=_NP[da.attrib["type"]])
        ncomp = int(da.attrib.get("NumberOfComponents", 1))
        arrays[da.attrib["Name"]] = a.reshape(-1, ncomp) if ncomp > 1 else a
    return piece, arrays


def test_vtk_export(tmp_path, make_run):
    run = make_run()
    h5 = write_run(tmp_path / "run.h5", run)
    files = export_vtk(h5, tmp_path / "vtk")
    assert all(p.exists() and p.stat().st_size > 0 for p in files)
    pvds = sorted(p.name for p in files if p.suffix == ".pvd")
    assert pvds == sorted(f"{t}{k}.pvd" for t in ("0_ucs", "1_triaxial")
                          for k in ("", "_spheres", "_bonds", "_cracks"))

    ucs = run.tests[0]
    regular = [f for f in ucs.frames if f.label != "peak"]  # the peak frame is written apart
    assert (tmp_path / "vtk" / "0_ucs" / "0_ucs-spheres-peak.vtu").exists()
    for j, frame in enumerate(regular):
        piece, arr = read_vtu(tmp_path / "vtk" / "0_ucs" / f"0_ucs-spheres-{j:04d}.vtu")
        n = len(frame.x)
        assert int(piece.attrib["NumberOfPoints"]) == n
        np.testing.assert_array_equal(arr["points"][:, 0], frame.x)
        np.testing.assert_array_equal(arr["points"][:, 2], 0.0)  # 2D: z = 0
        np.testing.assert_array_equal(arr["radius"], frame.radius)
        np.testing.assert_array_equal(arr["velocity"][:, 1], frame.vy)
        np.testing.assert_array_equal(arr["omega"], frame.omega)

        piece, arr = read_vtu(tmp_path / "vtk" / "0_ucs" / f"0_ucs-bonds-{j:04d}.vtu")
        m = len(frame.bond_i)
        assert int(piece.attrib["NumberOfPoints"]) == n
        assert int(piece.attrib["NumberOfCells"]) == m
        assert (arr["types"] == 3).all()  # VTK_LINE
        np.testing.assert_array_equal(arr["connectivity"].reshape(-1, 2)[:, 0], frame.bond_i)
        np.testing.assert_array_equal(arr["bond_state"], frame.bond_state)
        np.testing.assert_array_equal(arr["normal_force_n"], frame.bond_normal_force_n)
    # cracks up to each frame's step, as oriented segments across the bond (VTK_LINE cells)
    piece, arr = read_vtu(tmp_path / "vtk" / "0_ucs" / "0_ucs-cracks-0002.vtu")
    m = int((ucs.cracks["step"] <= 7000).sum())
    assert int(piece.attrib["NumberOfCells"]) == m
    assert int(piece.attrib["NumberOfPoints"]) == 2 * m
    assert (arr["types"] == 3).all() and set(arr["mode"]) <= {1, 2}
    frame = regular[2]
    i, j = ucs.cracks["particle_i"], ucs.cracks["particle_j"]
    np.testing.assert_allclose(arr["width_m"], 2 * np.minimum(frame.radius[i], frame.radius[j]))
    seg = arr["points"].reshape(m, 2, 3)
    np.testing.assert_allclose(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1), arr["width_m"])
    centres = np.column_stack([frame.x[j] - frame.x[i], frame.y[j] - frame.y[i]])
    along = seg[:, 1, :2] - seg[:, 0, :2]
    np.testing.assert_allclose(np.einsum("ij,ij->i", along, centres), 0.0, atol=1e-12)
    mid = 0.5 * (seg[:, 0, :2] + seg[:, 1, :2])  # equal disks: the contact point is midway
    np.testing.assert_allclose(mid, 0.5 * np.column_stack([frame.x[i] + frame.x[j],
                                                           frame.y[i] + frame.y[j]]), atol=1e-12)
    # before any crack: one zero-length placeholder of mode 0 keeps the series complete
    piece, arr = read_vtu(tmp_path / "vtk" / "0_ucs" / "0_ucs-cracks-0000.vtu")
    assert (arr["mode"] == 0).all() or (arr["step"] <= 0).all()

    pvd = ET.parse(tmp_path / "vtk" / "0_ucs.pvd").getroot()
    ds = pvd.findall("Collection/DataSet")
    assert {d.attrib["part"] for d in ds} == {"0", "1", "2"}
    assert sorted({float(d.attrib["timestep"]) for d in ds}) == [0.0, 1.0, 2.0]
    for d in ds:  # paths relative to the .pvd
        assert (tmp_path / "vtk" / d.attrib["file"]).exists()


def test_vtk_every(tmp_path, make_run):
    run = make_run()
    files = export_vtk(run, tmp_path, every=2)
    spheres = sorted(p for p in files if "0_ucs-spheres" in p.name and "peak" not in p.name)
    assert len(spheres) == 2  # start and end of start/f1/end (the peak is written apart)
    piece, arr = read_vtu(spheres[-1])
    np.testing.assert_array_equal(arr["omega"], run.tests[0].frames[-1].omega)  # last kept
    assert len([p for p in files if "1_triaxial-spheres" in p.name]) == 2  # 2 frames: all


def _is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_figures(tmp_path, make_run):
    h5 = write_run(tmp_path / "run.h5", make_run())
    files = plot_run(h5, tmp_path / "fig")
    names = {p.name for p in files}
    for stem in ("0_ucs_stress_strain", "0_ucs_cracks", "0_ucs_failure",
                 "1_triaxial_stress_strain", "1_triaxial_cracks", "1_triaxial_failure",
                 "1_triaxial_envelope"):
        assert f"{stem}.png" in names and f"{stem}.svg" in names
    assert "0_ucs_envelope.png" not in names  # no Mohr–Coulomb fit in a UCS test
    for p in files:
        assert p.exists() and p.stat().st_size > 1000
        if p.suffix == ".png":
            assert _is_png(p)
        else:
            assert b"<svg" in p.read_bytes()[:2000]


def test_stage_detection_and_envelope_points(make_run):
    run = make_run()
    tri = run.tests[1]
    assert stages(tri.curves) == ["c5_", "c10_", "c20_"]
    assert stages(run.tests[0].curves) == [""]
    s3, s1 = envelope_points(tri)
    np.testing.assert_array_equal(s3, [5, 10, 20])
    # without the envelope curves: sigma_3 from the stage keys, sigma_1 from the peaks
    for k in ("envelope_sigma3_mpa", "envelope_sigma1_mpa"):
        del tri.curves[k]
    s3, s1 = envelope_points(tri)
    np.testing.assert_array_equal(s3, [5, 10, 20])
    np.testing.assert_allclose(s1, [max(tri.curves[f"c{s}_axial_stress_mpa"]) for s in (5, 10, 20)])


@pytest.mark.slow
def test_figures_from_record_without_frames(tmp_path, make_run):
    run = make_run()
    for t in run.tests:
        t.frames = []
    files = plot_run(run, tmp_path)
    assert not any("failure" in p.name for p in files)
    assert any("stress_strain" in p.name for p in files)
    assert not export_vtk(run, tmp_path / "vtk")  # nothing to export


def test_failure_pattern_completed_from_crack_log(make_frame):
    """Broken bonds whose contact vanished from the frame are drawn from the crack log."""
    from matplotlib.figure import Figure

    from rocklab.results.figures import _missing_cracks, plot_failure_pattern

    frame = make_frame("end", 5000, 0.01, broken=2)  # bonds 0,1 tensile; 2,3 shear
    gone = slice(0, 1)  # drop the first tensile bond from the frame
    cracks = {"particle_i": frame.bond_j[gone].copy(), "particle_j": frame.bond_i[gone].copy(),
              "mode": np.array([1], dtype=np.int8), "step": np.array([4000])}
    cracks_late = dict(cracks, step=np.array([6000]))  # after the frame: not drawn
    for name in ("bond_i", "bond_j", "bond_state", "bond_normal_force_n"):
        setattr(frame, name, getattr(frame, name)[1:])
    i, j, mode = _missing_cracks(frame, cracks)
    assert len(i) == 1 and mode[0] == 1 and i[0] < j[0]
    assert _missing_cracks(frame, cracks_late) is None
    ax = plot_failure_pattern(frame, Figure().add_subplot(), cracks=cracks)
    labels = ax.get_legend_handles_labels()[1] or [t.get_text() for t in ax.get_legend().texts]
    assert "tensile crack (2)" in labels and "shear crack (2)" in labels


def test_envelope_figure_shows_the_ucs_and_the_measured_points(make_run):
    """Issue 11: the envelope figure carries the UCS point (part of the rock's fit) and the
    measured UCS, peaks and line beside the simulated ones."""
    import matplotlib

    matplotlib.use("Agg")
    from rocklab.results.figures import plot_envelope

    tri = make_run().tests[1]
    measured = {"ucs_mpa": 159.65, "friction_angle_deg": 53.77, "cohesion_mpa": 21.52,
                "peaks": [(5.0, 170.0), (10.0, 220.0)]}
    ax = plot_envelope(tri, summary={"friction_angle_deg": 40.0, "cohesion_mpa": 20.0},
                       ucs_mpa=90.0, measured=measured)
    labels = ax.get_legend_handles_labels()[1]
    assert "simulated UCS 90 MPa" in labels and "measured UCS 159.7 MPa" in labels
    assert "measured peak strength" in labels
    assert any(lab.startswith("measured Mohr–Coulomb: θ = 53.8°") for lab in labels)
    assert any(lab.startswith("simulated Mohr–Coulomb: θ = 40.0°") for lab in labels)
    bare = plot_envelope(tri)
    assert not any("UCS" in lab or "measured" in lab
                   for lab in bare.get_legend_handles_labels()[1])


def test_paraview_state_file(tmp_path, make_run):
    """rocklab.pvsm is well-formed XML, opens each test's spheres, bonds and cracks series and
    names only files that were written."""
    files = export_vtk(make_run(), tmp_path / "vtk")
    state = tmp_path / "vtk" / "rocklab.pvsm"
    assert state in files
    root = ET.parse(state).getroot()
    assert root.tag == "ParaView" and root.find("ServerManagerState") is not None
    readers = root.findall(".//Proxy[@group='sources']")
    names = [el.attrib["value"] for r in readers for el in r.iter("Element")]
    assert sorted(os.path.basename(n) for n in names) == sorted(
        f"{t}_{k}.pvd" for t in ("0_ucs", "1_triaxial") for k in ("spheres", "bonds", "cracks"))
    for n in names:
        assert os.path.isabs(n) and os.path.exists(n)
        pvd = ET.parse(n).getroot()
        for d in pvd.findall("Collection/DataSet"):
            assert (Path(n).parent / d.attrib["file"]).exists()
    reps = root.findall(".//Proxy[@group='representations']")
    assert len(reps) == len(readers)
    ids = {r.attrib["id"] for r in readers}
    assert {p.attrib["value"] for r in reps for p in r.findall("Property/Proxy")} == ids
    view = root.find(".//Proxy[@group='views']")
    assert {p.attrib["value"] for p in view.findall("Property/Proxy")} == {r.attrib["id"] for r in reps}
    # the per-part series has every regular frame (3 of the ucs fake: start, f1, end)
    ucs_cracks = ET.parse(tmp_path / "vtk" / "0_ucs_cracks.pvd").getroot()
    assert len(ucs_cracks.findall("Collection/DataSet")) == 3
