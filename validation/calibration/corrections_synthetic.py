"""The multi-fidelity corrections on five synthetic twins (the figures in
rocklab.analysis.calibration's TRUST_RADIUS comment).

    python -m validation.calibration.corrections_synthetic

Each twin is rocklab.analysis.calibration_twin's closed-form parallel-bond twin with a size
effect that depends on the installation gap at the 16 mm verification geometry (nu +a x gap,
UCS/TS x(1 + b x gap); (a, b) = (0.1, 0.5), (0.2, 1), (0.3, 2), (-0.1, -0.3), (0, 0)); the
calibrator searches at tiny fidelity on seeds 1-2 and makes four corrections at fast fidelity
with a 0.5 % tolerance (so that all four run). It prints one JSON line per twin: the worst error
of each verification and the best. No engine run: seconds. To compare with another commit, run
it in a worktree of that commit (the figure "3.24 % with the rule before" is commit 52893c4's).
"""
from __future__ import annotations

import json

import numpy as np

CASES = ((0.1, 0.5), (0.2, 1.0), (0.3, 2.0), (-0.1, -0.3), (0.0, 0.0))


def main() -> list[dict]:
    import rocklab.analysis.calibration as calmod
    from rocklab.analysis.calibration import CalibrationOptions, Calibrator
    from rocklab.analysis.calibration_twin import gap_graded_twin, graded_targets

    rows = []
    saved = calmod._evaluate_seed
    try:
        for a, b in CASES:
            seed = gap_graded_twin(a, b)
            calmod._evaluate_seed = seed
            res = Calibrator(graded_targets(seed), CalibrationOptions(
                seeds=(1, 2), fidelity="tiny", verify_fidelity="fast", verify_iterations=4,
                tolerance_percent=0.5, max_seeds=2), log=lambda line: None).run()
            scores = [round(e.score, 2) for e in res.history if e.stage == "verify"]
            rows.append({"nu_per_gap": a, "ratio_per_gap": b, "verifications": scores,
                         "best": min(scores)})
            print(json.dumps(rows[-1]), flush=True)
    finally:
        calmod._evaluate_seed = saved
    print(json.dumps({"mean_best": round(float(np.mean([r["best"] for r in rows])), 2)}))
    return rows


if __name__ == "__main__":
    main()
