"""GrainLearning's iterative Bayesian filter on rocklab's lab programme (run in GrainLearning's
own environment: ``$ROCKLAB_GL_PYTHON gl_driver.py raw|scaled --out F --server CMD``).

GrainLearning 2.0.5 needs numpy < 2 and rocklab numpy 2.4, so this script imports only
GrainLearning, numpy and the standard library; every lab test runs in rocklab's interpreter,
behind ``--server`` (:func:`validation.calibration.grainlearning.baseline.serve`: one JSON line
per request and per answer). Started by ``python -m validation.calibration.grainlearning.baseline
gl raw|scaled``.

The calibration is GrainLearning's own ``BayesianCalibration`` with the ``IterativeBayesianFilter``
(sequential Monte Carlo, then Gaussian-mixture resampling), driven one iteration at a time
(``run_one_iteration``, what ``BayesianCalibration.run`` loops over) so that each iteration's
sigma is recorded. The observations are the six target properties (six observables, one "step");
``scale_cov_with_max`` makes the likelihood's covariance relative to each target. The callback
records every sample as it finishes and stops the run at the first sample within the tolerance
(the comparison's oracle, the same as rocklab's).
"""
from __future__ import annotations

import argparse
import json
import math
import shlex
import subprocess
import sys
import time

import numpy as np

PROPS = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson", "friction_angle_deg",
         "cohesion_mpa")


class Reached(Exception):
    pass


class Server:
    def __init__(self, cmd: str):
        self.proc = subprocess.Popen(shlex.split(cmd), stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)

    def call(self, req: dict) -> dict:
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the evaluation server ended")
        return json.loads(line)

    def close(self):
        try:
            self.proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
            self.proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        self.proc.wait()


def main(argv=None) -> int:
    import grainlearning
    from grainlearning import BayesianCalibration
    from grainlearning.dynamic_systems import DynamicSystem

    ap = argparse.ArgumentParser()
    ap.add_argument("variant", choices=("raw", "scaled"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--server", required=True)
    ap.add_argument("--settings", required=True)
    args = ap.parse_args(argv)
    settings = json.loads(args.settings)
    server = Server(args.server)
    st = server.call({"op": "setup"})
    tgt, tol = st["targets"], st["tolerance_percent"]
    variables = st["space"] + (st["scales"] if args.variant == "raw" else [])
    names = [v[0] for v in variables]
    pmin = [math.log(lo) if log else lo for _, _, lo, hi, log in variables]
    pmax = [math.log(hi) if log else hi for _, _, lo, hi, log in variables]
    key = "scaled_properties" if args.variant == "scaled" else "properties"
    wkey = "scaled_worst_error_percent" if args.variant == "scaled" else "worst_error_percent"
    record = {"method": f"grainlearning-{args.variant}", "variant": args.variant,
              "grainlearning": grainlearning.__version__ if hasattr(grainlearning, "__version__")
              else "2.0.5", "numpy": np.__version__, "settings": settings,
              "variables": variables, "gl_coordinates": {"min": pmin, "max": pmax},
              "targets": tgt, "evaluations": [], "iterations": []}
    t_start = time.perf_counter()

    def dump():
        record["wall_s"] = time.perf_counter() - t_start
        with open(args.out + ".part", "w") as f:
            json.dump(record, f, indent=1)
            f.write("\n")
        import os
        os.replace(args.out + ".part", args.out)

    def callback(calib):
        it = calib.curr_iter
        data = []
        for j, x in enumerate(calib.system.param_data):
            resp = server.call({"op": "eval", "variant": args.variant,
                                "x": [float(v) for v in x]})
            e = {"iteration": it, "sample": j, "x": [float(v) for v in x], **resp}
            done = sum(r["n_tests"] + (r["confirm"]["n_tests"] if r.get("confirm") else 0)
                       for r in record["evaluations"]) + e["n_tests"]
            reached = False
            if args.variant == "raw":
                reached = e["worst_error_percent"] <= tol
            elif (e.get(wkey) if e.get(wkey) is not None else math.inf) <= tol:
                # the scalings predict this sample's scaled point within the tolerance:
                # simulate it there, and let that simulation decide
                c = server.call({"op": "sim", "params": e["scaled_params"],
                                 "genesis": e["genesis"]})
                e["confirm"] = c
                done += c["n_tests"]
                reached = c["worst_error_percent"] <= tol
            e["tests_so_far"] = done
            record["evaluations"].append(e)
            print(f"iter {it} sample {j}: worst {e['worst_error_percent']:.1f} %"
                  + (f", scaled {e.get(wkey):.1f} %" if args.variant == "scaled"
                     and e.get(wkey) is not None else "")
                  + (f", confirmed {e['confirm']['worst_error_percent']:.1f} %"
                     if e.get("confirm") else "") + f" ({done} lab tests)", flush=True)
            dump()
            if reached:
                record["stop"] = (f"reached 5 % at iteration {it}, sample {j} "
                                  f"({done} lab tests)")
                dump()
                raise Reached()
            props = e.get(key) or {}
            vec = []
            for k in PROPS:
                v = props.get(k)
                # a collapsed or failed test: far from every target, so its weight vanishes
                vec.append(v if v is not None and math.isfinite(v) else 10.0 * tgt[k])
            data.append(np.array(vec, ndmin=2).T)
        calib.system.set_sim_data(data)

    calib = BayesianCalibration.from_dict({
        "num_iter": settings["num_iter"], "callback": callback,
        "system": {"system_type": DynamicSystem, "param_min": pmin, "param_max": pmax,
                   "param_names": names, "num_samples": settings["num_samples"],
                   "obs_data": [[tgt[k]] for k in PROPS], "obs_names": list(PROPS),
                   "ctrl_data": [0.0], "ctrl_name": "step", "sim_name": "rocklab"},
        "inference": {"Bayes_filter": dict(settings["Bayes_filter"]),
                      "sampling": dict(settings["sampling"])},
        "save_fig": -1, "threads": 1})
    try:
        for _ in range(calib.num_iter):
            it = calib.curr_iter
            stop = calib.run_one_iteration()
            post = calib.inference.posterior
            best = int(np.argmax(post))
            record["iterations"].append({
                "iteration": it, "sigma": float(calib.system.sigma_max),
                "most_probable_sample": best,
                "most_probable_x": [float(v) for v in calib.system.param_data[best]],
                "estimated_params": [float(v) for v in calib.system.estimated_params[-1]],
                "estimated_params_cv": [float(v) for v in calib.system.estimated_params_cv[-1]],
                "gl_ensemble_error": float(calib.gl_errors[-1])})
            dump()
            if stop:
                record["stop"] = f"GrainLearning's own stop (sigma) after iteration {it}"
                break
        else:
            record["stop"] = (f"budget spent ({settings['num_iter']} iterations of "
                              f"{settings['num_samples']}) without reaching 5 %")
    except Reached:
        pass
    finally:
        dump()
        server.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
