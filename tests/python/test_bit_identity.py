"""A run from Python is the command line's run, bit for bit: the same summary numbers and the
same files, whether stepped at once, in pieces with callbacks, through granflow.run, or stopped
and restarted."""
import json
import os
import unittest

from support import DEM_COARSE, DRUM_COARSE, SPH_COARSE, case_file, cli, fresh_dir, read_bytes, set_args

import granflow

CASES = {"dem": ("column_collapse_dem.toml", DEM_COARSE),
         "sph": ("column_collapse_sph.toml", SPH_COARSE),
         # The drum's measures are time averages over the frames, carried by its checkpoint.
         "drum_dem": ("drum_dem.toml", DRUM_COARSE)}
# What depends on the physics alone (not on the wall clock, the commit or restarts).
EXACT = ("method", "case", "dimension", "particles", "steps", "time_step_s", "end_time_s",
         "surface_definition", "measures", "diagnostics")
SAME_FILES = ("checkpoint.bin", "measures.csv", "surface.csv", "case.toml")


def load(path):
    with open(path) as f:
        return json.load(f)


class BitIdentityTest(unittest.TestCase):
    def cli_run(self, method, root):
        name, coarse = CASES[method]
        out = os.path.join(root, "cli")
        code, text = cli("run", case_file(name), *set_args(coarse), "--quiet", "--threads", 1,
                         "--out", out)
        self.assertEqual(code, 0, text)
        return out, load(os.path.join(out, "summary.json"))

    def case(self, method):
        name, coarse = CASES[method]
        return granflow.Case.from_toml(case_file(name), overrides=coarse)

    def assert_same_run(self, a_dir, a, b_dir, b, exact=EXACT):
        for key in exact:
            self.assertEqual(a[key], b[key], key)
        frames = sorted(os.listdir(os.path.join(a_dir, "frames")))
        self.assertEqual(frames, sorted(os.listdir(os.path.join(b_dir, "frames"))))
        self.assertTrue(frames)
        for f in list(SAME_FILES) + ["frames/" + f for f in frames]:
            self.assertEqual(read_bytes(os.path.join(a_dir, f)), read_bytes(os.path.join(b_dir, f)),
                             f)

    def test_simulation_in_pieces_equals_the_command_line(self):
        for method in CASES:
            with self.subTest(method):
                root = fresh_dir("identity_" + method)
                cli_dir, cli_summary = self.cli_run(method, root)
                out = os.path.join(root, "py")
                sim = granflow.Simulation(self.case(method), out=out, threads=1)
                times = []
                sim.run(until=0.07, every=0.03, callback=lambda s: times.append(s.time))
                sim.step(7)
                sim.run()
                summary = sim.finish()
                self.assertEqual(len(times), 3)
                self.assertEqual(summary, load(os.path.join(out, "summary.json")))
                self.assert_same_run(cli_dir, cli_summary, out, summary)
                # measures() is the summary's "measures", number for number.
                self.assertEqual(sim.measures(), cli_summary["measures"])
                if "runout_m" in summary["measures"]:
                    self.assertGreater(summary["measures"]["runout_m"], 0.2)

    def test_granflow_run_equals_the_command_line(self):
        root = fresh_dir("identity_run")
        cli_dir, cli_summary = self.cli_run("sph", root)
        out = os.path.join(root, "py")
        summary = granflow.run(self.case("sph"), out, threads=1)
        self.assertEqual(summary, load(os.path.join(out, "summary.json")))
        self.assert_same_run(cli_dir, cli_summary, out, summary)

    def test_restart_from_python_continues_bit_identically(self):
        for method in CASES:
            with self.subTest(method):
                root = fresh_dir("restart_" + method)
                cli_dir, cli_summary = self.cli_run(method, root)
                out = os.path.join(root, "py")
                sim = granflow.Simulation(self.case(method), out=out, threads=1)
                sim.run(until=0.1)
                sim.checkpoint()
                del sim
                sim = granflow.Simulation.restart(out, threads=1)
                self.assertAlmostEqual(sim.time, 0.1, delta=sim.time_step)
                sim.run()
                summary = sim.finish()
                self.assertTrue(summary["restarted"])
                # time_step_s is the step the (restarted) loop began with: SPH adapts it.
                self.assert_same_run(cli_dir, cli_summary, out, summary,
                                     [k for k in EXACT if k != "time_step_s"])


if __name__ == "__main__":
    unittest.main()
