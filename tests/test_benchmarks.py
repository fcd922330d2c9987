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


@pytest.mark.slow
def test_engine_throughput_json_contract(tmp_path):
    pack = tmp_path / "hex.txt"
    n = _hex_packing(pack)
    out = subprocess.run(
        [sys.executable, "-m", "benchmarks.engine_throughput", "--packing", str(pack),
         "--steps", "50", "--repeats", "1", "--order", "file", "--json"],
        capture_output=True, text=True, check=True, timeout=600, cwd=ROOT)
    doc = json.loads(out.stdout)
    for key in ("contact_updates_per_s", "n_particles", "n_contacts", "steps", "wall_s",
                "threads"):
        assert key in doc, key
    assert doc["n_particles"] == n
    assert doc["steps"] == 50 and doc["threads"] == 1
    # every touching pair of the lattice is bonded: 3 per interior disk
    assert 2.5 * n < doc["n_contacts"] < 3 * n
    assert doc["contact_updates_per_s"] == doc["n_contacts"] * 50 / doc["wall_s"]
