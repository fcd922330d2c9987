"""UCS of the paper's specimen (Table 3 geometry, seed 1) with the paper's step-6 material, for
several bond installation gaps g_i / R_mean (the table in engine_vs_pfc.md).

    python validation/paper/installation_gap.py 0.001 0.05 0.1 0.2 0.3
"""
import sys
import time
from pathlib import Path

from rocklab.contact.parallel_bond import MODEL, ParallelBondParams
from rocklab.genesis.specimen import SpecimenSpec, get_specimen
from rocklab.labtests.base import TestContext
from rocklab.labtests.ucs import UCSTest
from rocklab.spec.loader import load_yaml

ROOT = Path(__file__).resolve().parents[2]


def main(gaps):
    spec, _ = load_yaml(ROOT / "specs" / "barun_dolomite_paper_step6.yaml")
    mat = {k: v for k, v in spec["material"].items() if k != "model"}
    for g in gaps:
        t0 = time.time()
        rect = SpecimenSpec(shape="rectangle", length_mm=80, width_mm=40, r_min_mm=0.3,
                            r_ratio=1.66, density_kg_m3=2950, seed=1, installation_gap_ratio=g)
        sp = get_specimen(rect)
        ctx = TestContext({"rect": rect}, MODEL.material(ParallelBondParams(**mat)))
        res = UCSTest().run(ctx, UCSTest.Params(specimen="rect"))
        print(f"gap {g:.3g}  bonds/particle {sp.info['mean_coordination']:.2f}  floaters "
              f"{sp.info['n_floaters']}  UCS {res.summary['ucs_mpa']:.1f}  E "
              f"{res.summary['young_gpa']:.2f}  nu {res.summary['poisson']:.3f}  "
              f"({time.time() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.001, 0.05, 0.1, 0.2, 0.3])
