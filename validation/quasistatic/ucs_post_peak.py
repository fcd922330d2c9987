"""How many of a UCS test's steps come after its peak, and what an earlier stop would save
(issue 16, item 3: "stop post-peak as soon as the test's outputs are fixed").

    python -m validation.quasistatic.ucs_post_peak      # prints ucs_post_peak.md's text

Replays stop rules on committed UCS curves of the paper's 80 x 40 mm specimen, measurement by
measurement, as :func:`rocklab.labtests.base.stop_rule_met` applies them: a rule with fraction
``f`` stops at the first measurement where the specimen has cracked and the axial stress is below
``f`` times its running peak. The curves were loaded with the current rule (``f`` = 0.7), so for
each curve and candidate ``f`` it reports whether the peak seen at the stop is the curve's peak
(UCS, and E and nu read at half of it, unchanged) and the share of the curve's steps after the
stop (saved).

Curves (raw files, committed):

* ``validation/calibration/barun_main_job/steps/step*_ucs.csv``: the main job's flat-jointed
  material, calibration steps 1-7, seed 1 (columns ``axial_stress_mpa``, ``n_cracks_tensile``,
  ``n_cracks_shear``; one row per measurement, every ``chunk_steps`` = 250 steps, the UCS
  test's default, which those specs keep);
* ``validation/quasistatic/adaptive_loading/curves/curve_*.npz``: Table 6 step 6 parallel bond
  and the parallel-bond Barun material, constant and adaptive loading, closing speeds 0.0495 to
  0.0505 m/s (``adaptive_loading.md`` names each run).
"""
from __future__ import annotations

import csv
import statistics
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FRACTIONS = (0.7, 0.8, 0.9, 0.95)
CHUNK_STEPS = 250  # LabTestParams.chunk_steps default: the main-job curves' measurement interval
CSV_GLOB = "validation/calibration/barun_main_job/steps/step*_ucs.csv"
NPZ_GLOB = "validation/quasistatic/adaptive_loading/curves/curve_*.npz"


def curves() -> dict[str, dict[str, np.ndarray]]:
    """name -> step, stress (MPa), cracks (cumulative count) of every committed curve."""
    out = {}
    for f in sorted(ROOT.glob(CSV_GLOB)):
        with open(f, newline="") as fh:
            rows = list(csv.DictReader(fh))
        out[f"main job {f.stem.removesuffix('_ucs')}"] = {
            "step": CHUNK_STEPS * np.arange(1.0, len(rows) + 1.0),
            "stress": np.array([float(r["axial_stress_mpa"]) for r in rows]),
            "cracks": np.array([float(r["n_cracks_tensile"]) + float(r["n_cracks_shear"])
                                for r in rows])}
    for f in sorted(ROOT.glob(NPZ_GLOB)):
        with np.load(f) as d:
            out[f"adaptive_loading {f.stem.removeprefix('curve_')}"] = {
                "step": d["step"].astype(float), "stress": d["axial_stress_mpa"].astype(float),
                "cracks": (d["n_cracks_tensile"] + d["n_cracks_shear"]).astype(float)}
    return out


def replay(curve: dict[str, np.ndarray], fraction: float) -> tuple[int, float]:
    """(index of the measurement where the rule stops, the running peak there)."""
    peak = -np.inf
    for k, (s, n) in enumerate(zip(curve["stress"], curve["cracks"])):
        peak = max(peak, s)
        if n > 0 and peak > 0 and s < fraction * peak:
            return k, peak
    return len(curve["stress"]) - 1, peak


def table() -> str:
    cs = curves()
    lines = ["| curve | measurements | steps | peak at (share of steps) | "
             + " | ".join(f"f = {f}: peak kept, steps saved" for f in FRACTIONS) + " |",
             "|---|---|---|---|" + "---|" * len(FRACTIONS)]
    saved = {f: [] for f in FRACTIONS}
    kept = {f: 0 for f in FRACTIONS}
    peak_share = []
    for name, c in cs.items():
        step, stress = c["step"], c["stress"]
        total = step[-1]
        k_peak = int(stress.argmax())
        peak_share.append(step[k_peak] / total)
        cells = []
        for f in FRACTIONS:
            k, seen = replay(c, f)
            ok = seen == stress.max()
            kept[f] += ok
            share = 1.0 - step[k] / total
            saved[f].append(share)
            cells.append(f"{'yes' if ok else 'NO'}, {100 * share:.1f} %")
        lines.append(f"| {name} | {len(stress)} | {int(total):,} | {100 * step[k_peak] / total:.1f} % | "
                     + " | ".join(cells) + " |")
    n = len(cs)
    summary = [f"{n} curves. The peak lies at {100 * min(peak_share):.1f}-{100 * max(peak_share):.1f} % "
               f"of a test's steps (median {100 * statistics.median(peak_share):.1f} %)."]
    for f in FRACTIONS[1:]:
        summary.append(f"f = {f}: peak kept on {kept[f]} of {n} curves; steps saved median "
                       f"{100 * statistics.median(saved[f]):.1f} %, largest {100 * max(saved[f]):.1f} %.")
    return "\n".join(lines) + "\n\n" + "\n".join(summary)


if __name__ == "__main__":
    sys.stdout.write(table() + "\n")
