#!/usr/bin/python3
"""Calibrate the DEM rolling friction μ_r against a target run-out with scipy.

    PYTHONPATH=build/python /usr/bin/python3 examples/calibrate_rolling_friction.py \
        --target-runout 0.42 [--coarse] [--out runs/calibrate-py]

Each evaluation is one `granflow.run` of the column collapse (the command line's driver, in
this process); scipy's bounded Brent method picks the next μ_r. --coarse uses grains three
times larger and a short run, for a test of the script rather than a calibration.
"""
import argparse
import os

import scipy.optimize

import granflow

HERE = os.path.dirname(os.path.abspath(__file__))

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--target-runout", type=float, default=0.42, help="m (the experiment: 0.42)")
p.add_argument("--coarse", action="store_true", help="coarse grains, short run, 3 evaluations")
p.add_argument("--out", default="runs/calibrate-py")
a = p.parse_args()

case = granflow.Case.from_toml(os.path.join(HERE, "..", "cases", "column_collapse_dem.toml"))
if a.coarse:
    for key, value in {"dem.diameter_scale": 3, "dem.time_step": 4e-5, "case.end_time": 0.2,
                       "output.interval": 0.1, "output.frames": False}.items():
        case.set(key, value)
evaluations = []


def misfit(mu_r):
    case.set("dem.rolling_friction", float(mu_r))
    summary = granflow.run(case, os.path.join(a.out, "mu_r=%.6g" % mu_r))
    runout = summary["measures"]["runout_m"]
    evaluations.append((mu_r, runout))
    print("mu_r = %.4f: run-out %.4f m" % (mu_r, runout), flush=True)
    return (runout - a.target_runout) ** 2


best = scipy.optimize.minimize_scalar(misfit, bounds=(0.01, 0.3), method="bounded",
                                      options={"maxiter": 3 if a.coarse else 12, "xatol": 0.005})
print("best mu_r = %.4f (run-out misfit %.3g m, %d runs)" % (best.x, best.fun ** 0.5,
                                                              len(evaluations)))
