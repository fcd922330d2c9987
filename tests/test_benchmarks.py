"""The benchmark scripts' command-line contract (issue 2): flags and JSON keys others script
against. No timing is asserted here: figures come from running the scripts, not from tests."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _hex_packing(path: Path, nx: int = 30, ny: int = 20, r: float = 0.5e-3) -> int:
    rows = []
    for j in range(ny):
        for i in range(nx):
            rows.append((2 * r * i + (r if j % 2 else 0.0), np.sqrt(3) * r * j, r))
    np.savetxt(path, np.array(rows))
    return len(rows)


def _throughput_json(pack: Path, *flags: str) -> dict:
    """``benchmarks.engine_throughput --packing PACK --steps 50 --repeats 1 --json`` in a fresh
    process, its JSON."""
    out = subprocess.run(
        [sys.executable, "-m", "benchmarks.engine_throughput", "--packing", str(pack),
         "--steps", "50", "--repeats", "1", *flags, "--json"],
        capture_output=True, text=True, check=True, timeout=600, cwd=ROOT)
    return json.loads(out.stdout)


@pytest.mark.slow
def test_engine_throughput_json_contract(tmp_path):
    pack = tmp_path / "hex.txt"
    n = _hex_packing(pack)
    doc = _throughput_json(pack, "--order", "file")
    for key in ("contact_updates_per_s", "n_particles", "n_contacts", "steps", "wall_s",
                "threads"):
        assert key in doc, key
    assert doc["n_particles"] == n
    assert doc["steps"] == 50 and doc["threads"] == 1
    # every touching pair of the lattice is bonded: 3 per interior disk
    assert 2.5 * n < doc["n_contacts"] < 3 * n
    assert doc["contact_updates_per_s"] == doc["n_contacts"] * 50 / doc["wall_s"]


def _cubic_packing(path: Path, n: int = 6, r: float = 0.5e-3) -> int:
    """A simple-cubic lattice of touching spheres, ``x y z r`` rows: 3 n^2 (n - 1) bonds."""
    g = np.arange(n) * 2 * r
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, g, indexing="ij"))
    np.savetxt(path, np.column_stack([x, y, z, np.full(x.size, r)]))
    return x.size


@pytest.mark.slow
def test_engine_throughput3d_json_contract(tmp_path):
    pack = tmp_path / "cubic.txt"
    n = _cubic_packing(pack)
    # the 2D command reads a 4-column packing as the 3D loop (issue 31 item 5)
    doc = _throughput_json(pack)
    for key in ("active_contact_updates_per_s", "ns_per_active_contact_update", "n_particles",
                "n_active_contacts", "steps", "wall_s", "setup"):
        assert key in doc, key
    assert doc["n_particles"] == n and doc["steps"] == 50
    # every touching pair of the lattice is bonded, and nothing breaks
    assert doc["setup"]["n_bonds_installed"] == 3 * 6 * 6 * 5
    assert doc["n_active_contacts"] == doc["setup"]["n_bonds_intact"] == 3 * 6 * 6 * 5
    assert doc["active_contact_updates_per_s"] == pytest.approx(
        doc["n_active_contacts"] * 50 / doc["wall_s"])
    # platens: whole layers at the bottom and the top (centres within 2 mean radii)
    bottom, top = doc["setup"]["n_platen_bottom"], doc["setup"]["n_platen_top"]
    assert bottom > 0 and top > 0 and bottom % 36 == 0 and top % 36 == 0


@pytest.mark.slow
def test_ucs3d_cylinder_json_contract(tmp_path):
    """``benchmarks.ucs3d_cylinder`` (issue 31 item 5's 20,000-sphere UCS timing) on a 5 mm
    cylinder: the JSON keys, the file it writes, and a UCS that reached a peak."""
    path = tmp_path / "ucs3d.json"
    out = subprocess.run(
        [sys.executable, "-m", "benchmarks.ucs3d_cylinder", "--diameter-mm", "5", "--json",
         str(path)], capture_output=True, text=True, check=True, timeout=1200, cwd=ROOT)
    doc = json.loads(out.stdout)
    assert json.loads(path.read_text()) == doc
    for key in ("n_spheres", "genesis_wall_s", "genesis_cpu_s", "ucs_wall_s", "ucs_cpu_s",
                "steps", "ucs_mpa", "young_gpa", "poisson", "machine", "engine"):
        assert key in doc, key
    assert doc["length_mm"] == 10.0 and doc["n_spheres"] > 300 and doc["steps"] > 0
    assert doc["ucs_mpa"] > 0 and 0.0 < doc["poisson"] < 0.25
