"""granflow: granular flows with DEM and SPH, from Python.

The same library as the `granflow` command line, with the same validation and the same results
bit for bit:

    import granflow
    case = granflow.Case.from_toml("cases/column_collapse_dem.toml",
                                   overrides={"dem.rolling_friction": 0.1})
    print(case.check())                     # what `granflow check` prints
    sim = granflow.Simulation(case, out="runs/column")
    sim.run(until=0.5, every=0.1, callback=lambda s: print(s.time, s.frame_measures()))
    sim.run()                               # on to case.end_time
    summary = sim.finish()                  # summary.json as a dict

    granflow.run(case, "runs/column2")      # `granflow run`, in-process
    granflow.sweep("cases/column_collapse_dem.toml", {"dem.rolling_friction": [0.05, 0.1]},
                   out="runs/sweep")            # `granflow sweep`

Bad input raises ValueError, a failed run RuntimeError, each with the command line's message.
"""
import json
import os
import subprocess

from ._granflow import (Case, Simulation, __version__, binary, git_commit, paper_numbers, run,
                        source_dir)

__all__ = ["Case", "Simulation", "run", "sweep", "calibrate", "paper_numbers", "__version__",
           "git_commit", "binary", "source_dir"]


def _binary():
    return os.environ.get("GRANFLOW_BINARY") or binary


def _literal(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(repr(float(v)) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _sets(overrides):
    args = []
    for key, value in (overrides or {}).items():
        args += ["--set", "%s=%s" % (key, _literal(value))]
    return args


def _study(command, args):
    """Runs `granflow <command> ARGS`; raises ValueError (exit 2) or RuntimeError (exit 1) with
    the command's own message."""
    r = subprocess.run([_binary(), command] + args, capture_output=True, text=True)
    if r.returncode == 2:
        raise ValueError(r.stderr.strip().removeprefix("granflow: error: "))
    if r.returncode != 0:
        raise RuntimeError(r.stderr.strip())
    return r


def sweep(case_path, vary, out, overrides=None, threads=0, jobs=0):
    """`granflow sweep`: one run per value of one or two keys, in child processes.

    vary: {"dem.rolling_friction": [0.05, 0.1, 0.2]} (one or two keys). Writes out/ as the
    command does (a run folder per value, table.md, table.csv) and returns a list with one dict
    per run: name, sets (its overrides) and summary (its summary.json, None if it failed).
    """
    args = [str(case_path), "--out", str(out)] + _sets(overrides)
    for key, values in vary.items():
        args += ["--vary", "%s=%s" % (key, ",".join(_literal(v) for v in values))]
    if threads:
        args += ["--threads", str(threads)]
    if jobs:
        args += ["--jobs", str(jobs)]
    _study("sweep", args)
    with open(os.path.join(str(out), "sweep.json")) as f:
        runs = json.load(f)["runs"]
    for r in runs:
        path = os.path.join(str(out), r["name"], "summary.json")
        r["summary"] = None
        if os.path.exists(path):
            with open(path) as f:
                r["summary"] = json.load(f)
    return runs


def calibrate(case_path, fit, out, targets=None, target_profile=None, overrides=None,
              threads=0, max_evals=12, xtol=0.0):
    """`granflow calibrate`: Brent's method on one key, one child run per evaluation.

    fit: ("dem.rolling_friction", lo, hi); targets: {"runout_m": 0.42}. Returns the
    calibration's result file (out/calibration.json) as a dict.
    """
    key, lo, hi = fit
    args = [str(case_path), "--fit", "%s=%s..%s" % (key, _literal(float(lo)), _literal(float(hi))),
            "--out", str(out), "--max-evals", str(max_evals)] + _sets(overrides)
    for measure, value in (targets or {}).items():
        args += ["--target", "%s=%s" % (measure, _literal(float(value)))]
    if target_profile:
        args += ["--target-profile", str(target_profile)]
    if threads:
        args += ["--threads", str(threads)]
    if xtol:
        args += ["--xtol", repr(float(xtol))]
    _study("calibrate", args)
    with open(os.path.join(str(out), "calibration.json")) as f:
        return json.load(f)
