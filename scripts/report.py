#!/usr/bin/python3
"""granflow report: figures and tables of a run, a sweep or a DEM-vs-SPH comparison.

The command-line face of the module granflow.report (python/granflow/report.py), which
`granflow report` and scripts/demo run through this file: it loads that module from the source
tree (no build of the compiled module needed) and runs its main(). Usage and options: see
python/granflow/report.py.
"""
import importlib.util
import os
import sys

_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python", "granflow",
                     "report.py")
_spec = importlib.util.spec_from_file_location("granflow_report", _path)
_report = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_report)
# `import report` from scripts/ (as the report tests do) sees the module's functions.
globals().update({k: v for k, v in vars(_report).items() if not k.startswith("__")})

if __name__ == "__main__":
    sys.exit(_report.main())
