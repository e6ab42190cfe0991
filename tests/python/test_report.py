"""granflow.report: the report as a module of the package, the paper's numbers from the
binding, and scripts/report.py (what `granflow report` runs) as its command-line face."""
import contextlib
import filecmp
import importlib.util
import io
import json
import os
import subprocess
import unittest

from support import SOURCE, SPH_COARSE, case_file, cli, fresh_dir

import granflow
import granflow.report


class ReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.run_dir = os.path.join(fresh_dir("report"), "run")
        granflow.run(granflow.Case.from_toml(case_file("column_collapse_sph.toml"),
                                             overrides=SPH_COARSE), cls.run_dir)

    def test_paper_numbers_have_one_source(self):
        code, out = cli("paper-numbers")
        self.assertEqual(code, 0, out)
        self.assertEqual(granflow.paper_numbers(), json.loads(out))
        granflow.report._PAPER = None
        self.assertEqual(granflow.report.paper_numbers(), json.loads(out))
        self.assertTrue(granflow.paper_numbers()["entries"])

    def test_shaped_grains_are_drawn_as_their_outlines(self):
        # A rounded square of half-side 1 turned by 90° (quaternion about z) and a circle.
        import numpy as np
        frame = {"points": np.array([[1.0, 2.0, 0.0], [0.0, 0.0, 0.0]]),
                 "fields": {"orientation": np.array([[np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)],
                                                     [1.0, 0, 0, 0]]),
                            "shape_half_axes": np.array([[1.0, 0.5, 0.025], [1.0, 1.0, 0.025]]),
                            "shape_blockiness": np.array([[2.0, 20.0], [2.0, 2.0]])}}
        outlines = granflow.report.grain_outlines(frame, points=8)
        self.assertEqual(outlines.shape, (2, 8, 2))
        # The first grain's x half-axis (1) now points along y, its y half-axis (0.5) along x.
        self.assertAlmostEqual(outlines[0, 0, 0], 1.0, places=12)
        self.assertAlmostEqual(outlines[0, 0, 1], 3.0, places=12)
        self.assertAlmostEqual(float(np.max(outlines[0, :, 0])), 1.5, places=12)
        # The circle's points lie at radius 1.
        np.testing.assert_allclose(np.hypot(outlines[1, :, 0], outlines[1, :, 1]), 1.0, rtol=1e-12)
        self.assertIsNone(granflow.report.grain_outlines({"points": frame["points"], "fields": {}}))

    def test_report_of_a_run_from_python(self):
        out = os.path.join(os.path.dirname(self.run_dir), "report_py")
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(granflow.report.main([self.run_dir, "--out", out]), 0)
        with open(os.path.join(out, "index.html")) as f:
            self.assertIn("<html", f.read(500).lower())
        self.assertTrue(any(n.endswith(".png") for n in os.listdir(out)))

    def test_scripts_report_py_is_the_module(self):
        # `granflow report` runs scripts/report.py (tests/study/report_test.cpp runs it on every
        # kind of folder); here: what it runs is the package's module.
        spec = importlib.util.spec_from_file_location(
            "report_script", os.path.join(SOURCE, "scripts", "report.py"))
        script = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(script)
        module_file = os.path.join(SOURCE, "python", "granflow", "report.py")
        self.assertEqual(os.path.normpath(script.main.__code__.co_filename), module_file)
        self.assertTrue(filecmp.cmp(module_file, granflow.report.__file__, shallow=False),
                        "build/python holds the same module")
        r = subprocess.run(["/usr/bin/python3", os.path.join(SOURCE, "scripts", "report.py"),
                            "--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("--granflow", r.stdout)

    def test_bad_folder(self):
        with contextlib.redirect_stderr(io.StringIO()):
            self.assertEqual(granflow.report.main([os.path.join(self.run_dir, "nothing")]), 2)


if __name__ == "__main__":
    unittest.main()
