#!/usr/bin/python3
"""granflow.Simulation.run against `granflow run` on the paper's 2D DEM column collapse.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_vs_cli.py [--repeat 5] [--threads 1]
        [--end-time 1.0] [--every 0.05] [--case cases/column_collapse_dem.toml] [--out DIR]
        [--other-cli PATH]

Runs the case --repeat times each way, alternating: the command line (`build/granflow run
--quiet`), Simulation.run() + finish(), and Simulation.run(every=E, callback=f) with a callback
that reads the run-out (frame_measures) every E s of simulated time. Prints the medians of the
stepping loop's wall time (summary.json's wall_seconds) and of the whole run's wall time, with
each Python variant's ratio to the command line. The DEM packing is made once beforehand, in
the cache, so no timed run packs. --other-cli adds the runs of another granflow executable
(e.g. a build of another commit) to the same rounds.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import time

import granflow

HERE = os.path.dirname(os.path.abspath(__file__))

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--case", default=os.path.join(HERE, "..", "cases", "column_collapse_dem.toml"))
ap.add_argument("--repeat", type=int, default=5)
ap.add_argument("--threads", type=int, default=1)
ap.add_argument("--end-time", type=float, default=1.0)
ap.add_argument("--every", type=float, default=0.05)
ap.add_argument("--out", default="runs/bench-python")
ap.add_argument("--other-cli", help="another granflow executable to time in the same rounds")
a = ap.parse_args()

os.environ.setdefault("GRANFLOW_CACHE_DIR", os.path.join(a.out, ".packing-cache"))
sets = {"case.end_time": a.end_time, "output.frames": False}
case = granflow.Case.from_toml(a.case, overrides=sets)
case.check()  # packs once, into the cache
cli_sets = []
for k, v in sets.items():
    cli_sets += ["--set", "%s=%s" % (k, ("true" if v else "false") if isinstance(v, bool) else v)]


def fresh(name):
    d = os.path.join(a.out, name)
    shutil.rmtree(d, ignore_errors=True)
    return d


def cli(exe=granflow.binary):
    out = fresh("cli")
    subprocess.run([exe, "run", a.case, *cli_sets, "--quiet", "--threads",
                    str(a.threads), "--out", out], check=True)
    return json.load(open(os.path.join(out, "summary.json")))


def python(every):
    sim = granflow.Simulation(case, out=fresh("py"), threads=a.threads)
    if every:
        sim.run(every=every, callback=lambda s: s.frame_measures()["runout_m"])
    else:
        sim.run()
    return sim.finish()


ways = {"granflow run": cli, "Simulation.run": lambda: python(None),
        "Simulation.run + callback every %g s" % a.every: lambda: python(a.every)}
if a.other_cli:
    ways["granflow run (%s)" % a.other_cli] = lambda: cli(a.other_cli)
loop = {w: [] for w in ways}
total = {w: [] for w in ways}
for _ in range(a.repeat):
    for w, f in ways.items():
        t0 = time.perf_counter()
        summary = f()
        total[w].append(time.perf_counter() - t0)
        loop[w].append(summary["wall_seconds"])
        steps = summary["steps"]

print("%s, %d steps, %d particles, %d thread(s), medians of %d" % (
    os.path.basename(a.case), steps, summary["particles"], a.threads, a.repeat))
print("| way | stepping loop (s) | ratio | whole run (s) | ratio |")
print("|---|---|---|---|---|")
base_loop = statistics.median(loop["granflow run"])
base_total = statistics.median(total["granflow run"])
for w in ways:
    ml, mt = statistics.median(loop[w]), statistics.median(total[w])
    print("| %s | %.3f | %.3f | %.3f | %.3f |" % (w, ml, ml / base_loop, mt, mt / base_total))
