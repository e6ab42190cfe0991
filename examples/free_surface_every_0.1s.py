#!/usr/bin/python3
"""Plot the free surface of the column collapse every 0.1 s, from a callback of the run.

    PYTHONPATH=build/python /usr/bin/python3 examples/free_surface_every_0.1s.py \
        [--method sph] [--coarse] [--out runs/surfaces-py]

Writes OUT/surfaces.png and OUT/surfaces.csv (time, x, y) beside the run folder's own files.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import granflow  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--method", choices=("dem", "sph"), default="sph")
p.add_argument("--coarse", action="store_true", help="coarse resolution, 0.3 s")
p.add_argument("--out", default="runs/surfaces-py")
a = p.parse_args()

case = granflow.Case.from_toml(
    os.path.join(HERE, "..", "cases", "column_collapse_%s.toml" % a.method))
if a.coarse:
    case.set("case.end_time", 0.3)
    case.set("output.frames", False)
    case.set(*(("dem.diameter_scale", 3) if a.method == "dem" else
               ("sph.particles_across_width", 12)))
surfaces = []


def keep_surface(sim):
    x, y = sim.free_surface()
    surfaces.append((sim.time, x, y))
    print("t = %.2f s: run-out %.3f m" % (sim.time, sim.frame_measures()["runout_m"]), flush=True)


sim = granflow.Simulation(case, out=a.out)
keep_surface(sim)
sim.run(every=0.1, callback=keep_surface)
sim.finish()

fig, ax = plt.subplots(figsize=(8, 3))
with open(os.path.join(a.out, "surfaces.csv"), "w") as f:
    f.write("time,x,y\n")
    for t, x, y in surfaces:
        ax.plot(x, y, label="t = %.1f s" % t)
        f.writelines("%.9g,%.9g,%.9g\n" % (t, xi, yi) for xi, yi in zip(x, y))
ax.set_xlabel("x (m)")
ax.set_ylabel("free surface S(x) (m)")
ax.set_aspect("equal")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(a.out, "surfaces.png"), dpi=110)
print("wrote", os.path.join(a.out, "surfaces.png"))
