"""One UCS test of the paper specimen (80 x 40 mm, seed 1, damping 0.7): raw data for adaptive_loading.md.

Usage: python -m validation.quasistatic.adaptive_loading.one_ucs {step6|barun} VELOCITY_M_S TAG ['{"loading": "adaptive"}']
Prints one JSON line (steps, wall_s, UCS, E, nu, ...); writes the curves to curves/curve_TAG.npz.
"""
import sys, json, time
import pickle  # noqa: F401
from pathlib import Path
import numpy as np

OUT = Path(__file__).resolve().parent / 'curves'
OUT.mkdir(exist_ok=True)
from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.labtests.base import TestContext
from rocklab.labtests.ucs import UCSTest
STEP6 = dict(emod_gpa=17.5, kratio=2.1, pb_emod_gpa=10.5, pb_kratio=2.1, pb_tensile_mpa=85.0,
             strength_ratio=0.8, friction=0.5, pb_friction_angle_deg=85.0, pb_radius_multiplier=1.3)
BARUN = dict(emod_gpa=22.3195, kratio=1.25, pb_emod_gpa=13.3917, pb_kratio=1.25, pb_tensile_mpa=270.498,
             strength_ratio=4, friction=0.5, pb_friction_angle_deg=89, pb_radius_multiplier=1)
mat = {'step6': STEP6, 'barun': BARUN}[sys.argv[1]]
v = float(sys.argv[2]); tag = sys.argv[3]
extra = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
ctx = TestContext({"rect": SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, r_min_mm=0.3, r_ratio=1.66, density_kg_m3=2950, seed=1)},
                  MODEL.material(ParallelBondParams(**mat)))
from rocklab.engine.state import RunControl
ctx.control = RunControl(damping=0.7)
ctx.seed = 1
t0 = time.perf_counter()
r = UCSTest().run(ctx, UCSTest.Params(specimen="rect", platen_velocity_m_s=v, frames=0, **extra))
out = dict(tag=tag, mat=sys.argv[1], v=v, extra=extra, steps=r.steps, wall_s=r.wall_s, **{k: r.summary[k] for k in ('ucs_mpa','young_gpa','poisson','tangent_young_gpa','peak_axial_strain','n_cracks_tensile','n_cracks_shear')}, checks=r.checks)
print(json.dumps(out), flush=True)
np.savez(str(OUT / f'curve_{tag}.npz'), **r.curves)
