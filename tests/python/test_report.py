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
