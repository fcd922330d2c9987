"""Staged-velocity UCS experiments on the paper specimen (step-6 material): raw data for adaptive_loading.md.

The platens close at multiples of 0.05 m/s chosen by the stress as a fraction of a KNOWN peak
(an oracle, for the experiment only): BANDS = [[fraction_upto, multiple], ...]; POST = multiple
once the load fell below 0.9 of the running peak after cracking.

Usage: python -m validation.quasistatic.adaptive_loading.staged_ucs TAG PEAK_MPA BANDS_JSON [POST]
"""
import sys, json, time
from pathlib import Path
import numpy as np

OUT = Path(__file__).resolve().parent / 'curves'
OUT.mkdir(exist_ok=True)
import rocklab.labtests.base as B
from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.labtests.base import TestContext
from rocklab.labtests.ucs import UCSTest
from rocklab.engine.state import RunControl
STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
             strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0, pb_radius_multiplier=1.3)
tag = sys.argv[1]; peak_ref = float(sys.argv[2]); bands = json.loads(sys.argv[3])  # [[frac_upto, mult],...], last applies beyond
post = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0  # multiplier once stress < 0.9 running peak
class Sched:
    def __init__(self): self.peak = 0
    def factor(self, row):
        if row is None: return bands[0][1]
        s = row['axial_stress_mpa']; self.peak = max(self.peak, s)
        if s < 0.9 * self.peak and row['n_cracks_shear'] + row['n_cracks_tensile'] > 0: return post
        if s < self.peak: return bands[-1][1]
        for f, m in bands:
            if s < f * peak_ref: return m
        return bands[-1][1]
B.velocity_schedule = lambda params, off=0.0: Sched()
ctx = TestContext({"rect": SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, r_min_mm=0.3, r_ratio=1.66, density_kg_m3=2950, seed=1)},
                  MODEL.material(ParallelBondParams(**STEP6)), RunControl(damping=0.7), 1)
r = UCSTest().run(ctx, UCSTest.Params(specimen="rect", platen_velocity_m_s=0.05, frames=0))
out = dict(tag=tag, bands=bands, post=post, steps=r.steps, wall_s=r.wall_s, **{k: r.summary[k] for k in ('ucs_mpa','young_gpa','poisson','peak_axial_strain','n_cracks_tensile','n_cracks_shear')})
print(json.dumps(out), flush=True)
np.savez(str(OUT / f'curve_{tag}.npz'), **r.curves)
