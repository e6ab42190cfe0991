"""granflow.sweep and granflow.calibrate: the command line's studies, called from Python."""
import os
import shutil
import subprocess
import time
import unittest

from support import BINARY, SPH_COARSE, case_file, fresh_dir, set_args

import granflow

COARSE = {**SPH_COARSE, "sph.particles_across_width": 10, "case.end_time": 0.1,
          "output.frames": False}


class StudiesTest(unittest.TestCase):
    def test_sweep_returns_each_runs_summary(self):
        out = fresh_dir("sweep")
        runs = granflow.sweep(case_file("column_collapse_sph.toml"),
                              {"material.dilatancy_angle": [0.0, 10.0]}, out,
                              overrides=COARSE, threads=2)
        self.assertEqual([r["name"] for r in runs],
                         ["material.dilatancy_angle=0.0", "material.dilatancy_angle=10.0"])
        for r in runs:
            self.assertEqual(r["summary"]["method"], "sph")
            self.assertGreater(r["summary"]["measures"]["runout_m"], 0.19)
        self.assertTrue(os.path.exists(os.path.join(out, "table.md")))

    def test_calibrate_returns_its_result(self):
        out = fresh_dir("calibrate")
        result = granflow.calibrate(case_file("column_collapse_sph.toml"),
                                    ("material.dilatancy_angle", 0, 20), out,
                                    targets={"runout_m": 0.25}, overrides=COARSE, max_evals=3)
        self.assertEqual(result["key"], "material.dilatancy_angle")
        self.assertEqual(result["evaluations"], 3)
        self.assertTrue(0 <= result["best_value"] <= 20)

    def test_bad_input_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "material.dilatncy_angle"):
            granflow.sweep(case_file("column_collapse_sph.toml"),
                           {"material.dilatncy_angle": [0.0]}, fresh_dir("sweep_bad"))

    def test_a_sweep_outlives_a_rebuild_of_its_binary(self):
        # A copy of the binary runs the sweep; it is deleted while the first run is going (as a
        # rebuild replaces the file), and the second run must still start, from the same image.
        out = fresh_dir("sweep_rebuilt")
        exe = os.path.join(out, "granflow-copy")
        shutil.copy(BINARY, exe)
        runs = os.path.join(out, "runs")
        cmd = [exe, "sweep", case_file("column_collapse_sph.toml"), "--vary",
               "case.end_time=1.0,0.05", "--jobs", "1", "--threads", "1", "--out", runs] + \
            set_args({"sph.particles_across_width": 26, "output.frames": False})
        sweep = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        first = os.path.join(runs, "case.end_time=1.0", "console.log")
        deadline = time.time() + 120
        while not os.path.exists(first) and time.time() < deadline and sweep.poll() is None:
            time.sleep(0.01)
        os.remove(exe)
        output, _ = sweep.communicate(timeout=600)
        self.assertEqual(sweep.returncode, 0, output)
        for name in ("case.end_time=1.0", "case.end_time=0.05"):
            self.assertTrue(os.path.exists(os.path.join(runs, name, "summary.json")), name)


if __name__ == "__main__":
    unittest.main()
