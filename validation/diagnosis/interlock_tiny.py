"""What rolling friction (grain interlock) does to the lab programme at tiny fidelity.

Run:  python -m validation.diagnosis.interlock_tiny [--seeds 101-105]
      -> interlock_tiny.json (raw: every seed's UCS, TS, E, peaks, theta), then
         ``sensitivity.py report`` renders its "grain interlock" section of sensitivity.md

The BASE material of tests/analysis/test_diagnosis.py with ``rolling_friction`` mu_r swept;
per packing seed UCS, Brazilian TS and triaxial peaks at 8/16/32/48 MPa (the programme of
tests/analysis/test_diagnosis_interlock.py). Per mu_r: mean and seed sd of UCS, TS, UCS/TS, E,
the friction angle (Mohr-Coulomb fit per seed) and the peaks; a Welch t test of the friction
angle against mu_r = 0; the quadratic coefficient of the mean envelope (negative = concave,
what envelope_curvature looks for in the residual). One process, about 3 minutes.
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy import stats

from validation.materials import BASE

HERE = Path(__file__).parent
MUS = (0.0, 0.1, 0.2, 0.4, 0.8, 1.5, 2.0)
CONF = (8.0, 16.0, 32.0, 48.0)
HEADING = "## grain interlock (rolling friction; engine data, tiny fidelity)"


def sweep(seeds, mus=MUS, conf=CONF):
    from rocklab.analysis.diagnosis import simulate_seed
    from rocklab.mechanics import mohr_coulomb_fit

    rows = {}
    for mu in mus:
        per = []
        for s in seeds:
            r = simulate_seed(dict(BASE, rolling_friction=mu), s, "tiny",
                              ("ucs", "brazilian", "triaxial"), conf)
            s3 = [0.0, *conf]
            s1 = [r["ucs"]["ucs_mpa"], *(r["triaxial"][c] for c in conf)]
            per.append({"ucs": r["ucs"]["ucs_mpa"], "E": r["ucs"]["young_gpa"],
                        "ts": r["tensile_strength_mpa"], "peaks": s1,
                        "theta": mohr_coulomb_fit(s3, s1)["friction_angle_deg"]})
        rows[mu] = per
    return rows


def section(raw: dict) -> str:
    """The "grain interlock" section of sensitivity.md, from the raw file's dict."""
    rows = {float(k): v for k, v in raw["rows"].items()}
    seeds, conf = raw["seeds"], raw["confinements_mpa"]

    def ms(v):
        v = np.asarray(v, float)
        return f"{v.mean():.1f} ± {v.std(ddof=1):.1f}"

    s3 = np.array([0.0, *conf])
    th0 = [r["theta"] for r in rows[0.0]]
    L = [HEADING, "",
         f"From `interlock_tiny.json`, written by `validation/diagnosis/interlock_tiny.py` "
         f"(seeds {seeds[0]}–{seeds[-1]}, {len(seeds)} per value; commit {raw['commit']}, "
         f"{raw['run_time_s']:.0f} s). BASE material of "
         "`tests/analysis/test_diagnosis.py` plus `rolling_friction` mu_r; mean ± seed sd per "
         "specimen; theta from the Mohr–Coulomb fit of each seed's UCS and triaxial peaks; "
         "p: Welch t test of theta against mu_r = 0; curvature: quadratic coefficient of the "
         f"mean envelope over 0–{conf[-1]:g} MPa [1/MPa] (negative = concave).", "",
         "| mu_r | UCS [MPa] | TS [MPa] | UCS/TS per seed | mean UCS / mean TS | E [GPa] | "
         "theta [deg] | p (theta) | "
         + " | ".join(f"sigma1 @ {c:g} [MPa]" for c in conf) + " | curvature |",
         "|---|---|---|---|---|---|---|---|" + "---|" * len(conf) + "---|"]
    for mu, per in rows.items():
        th = [r["theta"] for r in per]
        p = stats.ttest_ind(th, th0, equal_var=False).pvalue if mu else math.nan
        mean_env = np.mean([r["peaks"] for r in per], axis=0)
        q = np.polyfit(s3, mean_env, 2)[0]
        L.append(f"| {mu:g} | {ms([r['ucs'] for r in per])} | {ms([r['ts'] for r in per])} | "
                 f"{ms([r['ucs'] / r['ts'] for r in per])} | "
                 f"{np.mean([r['ucs'] for r in per]) / np.mean([r['ts'] for r in per]):.1f} | "
                 f"{ms([r['E'] for r in per])} | "
                 f"{ms(th)} | {'–' if math.isnan(p) else f'{p:.2g}'} | "
                 + " | ".join(ms([r["peaks"][k + 1] for r in per]) for k in range(len(conf)))
                 + f" | {q:+.4f} |")
    L += ["", "What the diagnosis makes of such data is tested in "
          "`tests/analysis/test_diagnosis_interlock.py`: rolling friction steepens the envelope "
          "(theta above) while UCS/TS and theta stay inside the model family's reachable range, "
          "so no check names it at this fidelity yet; that requirement is a strict xfail there "
          "(issue 14).", ""]
    return "\n".join(L)


def main(seeds) -> dict:
    import json

    from rocklab.results.store import source_commit

    t0 = time.time()
    rows = sweep(seeds)
    commit = source_commit()
    raw = {"seeds": list(seeds), "confinements_mpa": list(CONF),
           "rows": {f"{mu:g}": per for mu, per in rows.items()},
           "run_time_s": time.time() - t0, "commit": commit["short"], "dirty": commit["dirty"]}
    (HERE / "interlock_tiny.json").write_text(json.dumps(raw, indent=1) + "\n")
    return raw


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="101-105", help="first-last packing seed")
    a, b = map(int, ap.parse_args().seeds.split("-"))
    main(list(range(a, b + 1)))
    print("wrote interlock_tiny.json; `python -m validation.diagnosis.sensitivity report` renders it")
