#!/usr/bin/python3
"""The column collapse with DEM and with SPH, side by side: final measures and surfaces.

    PYTHONPATH=build/python /usr/bin/python3 examples/dem_vs_sph.py [--coarse] [--out runs/dem-vs-sph-py]
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import granflow  # noqa: E402

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--coarse", action="store_true", help="coarse resolution, 0.2 s")
p.add_argument("--out", default="runs/dem-vs-sph-py")
a = p.parse_args()
coarse = {"dem": {"dem.diameter_scale": 3, "dem.time_step": 4e-5},
          "sph": {"sph.particles_across_width": 12}}

fig, ax = plt.subplots(figsize=(8, 3))
for method in ("dem", "sph"):
    path = os.path.join(os.path.dirname(__file__), "..", "cases", "column_collapse_%s.toml" % method)
    extra = {**coarse[method], "case.end_time": 0.2, "output.frames": False} if a.coarse else {}
    sim = granflow.Simulation(granflow.Case.from_toml(path, overrides=extra),
                              out=os.path.join(a.out, method))
    sim.run()
    m = sim.finish()["measures"]
    print("%s: run-out %.3f m, height at the wall %.3f m, deposit %.1f cm2"
          % (method, m["runout_m"], m["height_at_wall_m"], m["deposit_area_m2"] * 1e4))
    ax.plot(*sim.free_surface(), label=method.upper())
ax.set(xlabel="x (m)", ylabel="S(x) (m)", aspect="equal")
ax.legend()
fig.savefig(os.path.join(a.out, "surfaces.png"), dpi=110, bbox_inches="tight")
