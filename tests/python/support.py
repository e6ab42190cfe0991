"""What the Python tests share: the source tree, coarse cases, fresh folders and the command
line, run the way tests/support/run_granflow.hpp runs it (one packing cache for all tests)."""
import os
import shutil
import subprocess
import tempfile

SOURCE = os.environ.get("GRANFLOW_SOURCE_DIR",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
ROOT = os.path.join(tempfile.gettempdir(), "granflow_tests")
os.environ.setdefault("GRANFLOW_CACHE_DIR", os.path.join(ROOT, ".packing-cache"))
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

import granflow  # noqa: E402  (after the cache folder is chosen)

BINARY = os.environ.get("GRANFLOW_BINARY") or granflow.binary

# A few hundred particles for a few tenths of a second (as tests/robustness).
DEM_COARSE = {"dem.diameter_scale": 3, "dem.time_step": 4e-5, "case.end_time": 0.2,
              "output.interval": 0.05}
DRUM_COARSE = {"dem.diameter_scale": 3, "dem.time_step": 4e-5, "case.end_time": 0.2,
               "output.interval": 0.02}
SPH_COARSE = {"sph.particles_across_width": 16, "case.end_time": 0.2, "output.interval": 0.05}


def case_file(name):
    return os.path.join(SOURCE, "cases", name)


def fresh_dir(name):
    d = os.path.join(ROOT, "python", name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def set_args(overrides):
    """--set arguments for the command line with the same text granflow.Case would give."""
    args = []
    for k, v in overrides.items():
        text = ("true" if v else "false") if isinstance(v, bool) else \
            repr(v) if isinstance(v, float) else str(v)
        args += ["--set", "%s=%s" % (k, text)]
    return args


def cli(*args):
    """Runs the granflow executable; returns (exit code, stdout + stderr)."""
    r = subprocess.run([BINARY] + [str(a) for a in args], capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()
