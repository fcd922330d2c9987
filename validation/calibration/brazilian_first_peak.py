"""The Brazilian tests of a calibration's store, run again with their curves: is the reported
TS the splitting load, or a later peak of the split halves loaded again?

    python -m validation.calibration.brazilian_first_peak STORE [--diameter-mm 40] [--json FILE]

For every Brazilian record in ``STORE`` (a ``rocklab calibrate`` folder's ``labtests/``) on a
disk of ``--diameter-mm``, the record's one-test spec is run again (``rocklab run``, one worker,
into a temporary folder; the same spec and seed give the same numbers, which the row shows:
``max_ts_mpa`` against ``stored_ts_mpa``, equal up to the rounding of the 2/pi below), and its
curve ``TS(t) = 2 P / (pi D t)`` (the
plugin's ``axial_stress_mpa`` x 2/pi, Dang et al. 2021 eq. 4) is read for:

* ``max_ts_mpa``: the curve's maximum, what the Brazilian plugin reports as TS;
* ``first_peak_5pct_mpa`` / ``first_peak_10pct_mpa``: the first local maximum above 30 % of
  the curve's maximum after which TS falls by 5 % (10 %) before it exceeds that maximum again:
  the load at which the disk split (ISRM 1978: the tensile strength is the load at failure).

A row per test (its material as a short hash ``point``, the packing seed, the crack counts at
both peaks, the steps) goes to ``--json``; a table per point to stdout: the mean and sample sd
of TS by either rule over the point's seeds.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from rocklab.labtests.brazilian import first_peak


def point_of(spec: dict) -> str:
    """A short name of the record's material and installation gap (the calibration's point)."""
    key = json.dumps({"material": spec["material"],
                      "gap": spec["specimens"]["disk"].get("installation_gap_ratio")},
                     sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:8]


def rerun(spec: dict, work: Path) -> dict:
    """Run the one-test spec again in ``work``; its Brazilian curves (numpy arrays)."""
    import h5py
    import yaml

    path = work / "spec.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    subprocess.run(["rocklab", "run", str(path), "--out", str(work / "out"), "--workers", "1",
                    "--quiet", "--force"], check=True, capture_output=True)
    with h5py.File(work / "out" / "result.h5") as f:
        (name,) = [k for k in f["tests"] if k.endswith("brazilian")]
        c = f["tests"][name]["curves"]
        return {k: np.asarray(c[k][:]) for k in ("axial_stress_mpa", "n_cracks_tensile",
                                                   "n_cracks_shear", "step")}


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store", type=Path)
    ap.add_argument("--diameter-mm", type=float, default=40.0)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    rows = []
    for f in sorted(args.store.glob("*.json")):
        record = json.loads(f.read_text())
        spec = record["spec"]
        if spec["tests"][0]["test"] != "brazilian" or \
                spec["specimens"].get("disk", {}).get("diameter_mm") != args.diameter_mm:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            c = rerun(spec, Path(tmp))
        ts = c["axial_stress_mpa"] * 2.0 / np.pi
        cracks = c["n_cracks_tensile"] + c["n_cracks_shear"]
        p5, i5 = first_peak(ts, 0.05)
        p10, _ = first_peak(ts, 0.10)
        imax = int(np.argmax(ts))
        rows.append({"point": point_of(spec), "seed": int(spec["run"]["seed"]),
                     "stored_ts_mpa": record["result"]["summary"]["tensile_strength_mpa"],
                     "max_ts_mpa": float(ts[imax]), "first_peak_5pct_mpa": p5,
                     "first_peak_10pct_mpa": p10, "cracks_at_first_peak": int(cracks[i5]),
                     "cracks_at_max": int(cracks[imax]), "steps": int(c["step"][-1])})
        print(json.dumps(rows[-1]), flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    for point in dict.fromkeys(r["point"] for r in rows):
        mine = [r for r in rows if r["point"] == point]
        a = np.array([r["max_ts_mpa"] for r in mine])
        b = np.array([r["first_peak_5pct_mpa"] for r in mine])
        sd = (lambda x: float(np.std(x, ddof=1)) if len(x) > 1 else float("nan"))
        print(f"{point}: {len(mine)} seeds, {int(np.sum(b < a - 1e-9))} loaded again past the "
              f"split; TS by the maximum {a.mean():.3f} +- {sd(a):.3f} MPa, by the first peak "
              f"{b.mean():.3f} +- {sd(b):.3f} MPa")
    return rows


if __name__ == "__main__":
    main()
