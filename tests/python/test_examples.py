"""The scripts in examples/ run (coarse settings) and write what they say."""
import os
import subprocess
import sys
import unittest

from support import SOURCE, fresh_dir


def example(name, *args):
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", name), "--coarse"]
                       + list(args), capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


class ExamplesTest(unittest.TestCase):
    def test_calibrate_rolling_friction(self):
        out = fresh_dir("example_calibrate")
        code, text = example("calibrate_rolling_friction.py", "--out", out,
                             "--target-runout", "0.3")
        self.assertEqual(code, 0, text)
        self.assertIn("best mu_r", text)
        self.assertEqual(text.count("run-out"), 4, text)  # three runs and the result

    def test_free_surface_every_tenth_of_a_second(self):
        out = fresh_dir("example_surfaces")
        code, text = example("free_surface_every_0.1s.py", "--out", out)
        self.assertEqual(code, 0, text)
        self.assertTrue(os.path.getsize(os.path.join(out, "surfaces.png")) > 0)
        with open(os.path.join(out, "surfaces.csv")) as f:
            times = {line.split(",")[0] for line in f.readlines()[1:]}
        # Each within half a time step of its multiple of 0.1 s.
        self.assertEqual(sorted(round(float(t), 3) for t in times), [0.0, 0.1, 0.2, 0.3])

    def test_dem_vs_sph(self):
        out = fresh_dir("example_dem_vs_sph")
        code, text = example("dem_vs_sph.py", "--out", out)
        self.assertEqual(code, 0, text)
        self.assertIn("dem: run-out", text)
        self.assertIn("sph: run-out", text)
        self.assertTrue(os.path.exists(os.path.join(out, "surfaces.png")))


if __name__ == "__main__":
    unittest.main()
