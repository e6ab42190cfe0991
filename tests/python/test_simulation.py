"""granflow.Simulation: particle arrays, stepping, callbacks, surfaces, frames, failures and
Ctrl-C."""
import os
import re
import signal
import threading
import unittest

import numpy as np
from support import DEM_COARSE, SPH_COARSE, case_file, cli, fresh_dir, set_args

import granflow


def coarse(name, coarse_set, **more):
    return granflow.Case.from_toml(case_file(name), overrides={**coarse_set, **more})


class ArraysTest(unittest.TestCase):
    def test_dem_arrays_have_shapes_and_dtypes_and_change(self):
        sim = granflow.Simulation(coarse("column_collapse_dem.toml", DEM_COARSE),
                                  out=fresh_dir("arrays_dem"))
        p = sim.particles
        n = sim.particle_count
        self.assertGreater(n, 100)
        self.assertEqual(p["positions"].shape, (n, 2))
        self.assertEqual(p["positions"].dtype, np.float64)
        self.assertEqual(p["velocity"].shape, (n, 2))
        self.assertEqual(p["angular_velocity"].shape, (n,))
        self.assertEqual(p["radius"].shape, (n,))
        self.assertEqual(p["ids"].dtype, np.int64)
        self.assertEqual(len(set(p["ids"])), n, "ids are unique")
        before = p["positions"].copy()
        t0, step0 = sim.time, sim.step_index
        sim.step(200)
        self.assertEqual(sim.step_index, step0 + 200)
        self.assertAlmostEqual(sim.time, t0 + 200 * sim.time_step, delta=1e-12)
        q = sim.particles
        # The arrays are copies: the old ones keep the old state.
        by_id = np.argsort(p["ids"]), np.argsort(q["ids"])
        moved = np.abs(q["positions"][by_id[1]] - p["positions"][by_id[0]]).max()
        self.assertGreater(moved, 1e-4, "the column falls")
        self.assertTrue(np.array_equal(p["positions"], before), "the first copy is unchanged")

    def test_sph_arrays(self):
        sim = granflow.Simulation(coarse("column_collapse_sph.toml", SPH_COARSE),
                                  out=fresh_dir("arrays_sph"))
        sim.step(20)
        p = sim.particles
        n = sim.particle_count
        self.assertEqual(p["positions"].shape, (n, 2))
        self.assertEqual(p["density"].shape, (n,))
        self.assertEqual(p["stress"].shape, (n, 6))
        self.assertTrue(np.all(p["density"] > 1000.0))
        self.assertLess(p["stress"][:, 1].min(), 0.0, "compression under gravity")


class RunTest(unittest.TestCase):
    def test_callbacks_at_every_multiple_and_surfaces(self):
        sim = granflow.Simulation(coarse("column_collapse_sph.toml", SPH_COARSE),
                                  out=fresh_dir("callbacks"))
        seen = []

        def note(s):
            x, y = s.free_surface()
            self.assertEqual(x.shape, y.shape)
            seen.append((s.time, s.frame_measures()["runout_m"], y.max()))

        sim.run(until=0.2, every=0.05, callback=note)
        self.assertEqual(len(seen), 4)
        for k, (t, _, _) in enumerate(seen):
            self.assertAlmostEqual(t, 0.05 * (k + 1), delta=sim.time_step)
        self.assertGreater(seen[-1][1], seen[0][1], "the toe runs out")
        self.assertAlmostEqual(seen[0][2], 0.1, delta=0.02)
        path = sim.write_frame()
        self.assertTrue(os.path.getsize(path) > 0)
        with open(path) as f:
            self.assertIn("<VTKFile", f.read(200))
        self.assertIn("runout_m", sim.measures())

    def test_a_checkpoint_snapshot_to_come_back_to(self):
        out = fresh_dir("snapshot")
        sim = granflow.Simulation(coarse("column_collapse_sph.toml", SPH_COARSE), out=out)
        sim.run(until=0.05)
        snapshot = sim.checkpoint(os.path.join(out, "at_0.05.bin"))
        t_snapshot = sim.time
        sim.run(until=0.1)
        sim.checkpoint()
        del sim
        os.replace(snapshot, os.path.join(out, "checkpoint.bin"))
        again = granflow.Simulation.restart(out)
        self.assertEqual(again.time, t_snapshot)
        again.run(until=0.1)

    def test_a_callback_error_propagates(self):
        sim = granflow.Simulation(coarse("column_collapse_sph.toml", SPH_COARSE),
                                  out=fresh_dir("callback_error"))

        def fail(_):
            raise ZeroDivisionError("from the callback")

        with self.assertRaisesRegex(ZeroDivisionError, "from the callback"):
            sim.run(every=0.01, callback=fail)
        self.assertLess(sim.time, 0.02)

    def test_blow_up_raises_runtime_error_with_the_command_lines_message(self):
        bad = {**DEM_COARSE, "dem.time_step": 1e-3, "dem.accept_time_step": True,
               "case.end_time": 1.0, "output.interval": 0.01}
        root = fresh_dir("blowup")
        code, out = cli("run", case_file("column_collapse_dem.toml"), *set_args(bad), "--quiet",
                        "--out", os.path.join(root, "cli"))
        self.assertEqual(code, 1, out)
        cli_message = re.search(r"granflow: run failed: (.*)", out).group(1)
        py_dir = os.path.join(root, "py")
        sim = granflow.Simulation(coarse("column_collapse_dem.toml", bad), out=py_dir)
        with self.assertRaises(RuntimeError) as e:
            sim.run()
        self.assertIn("blew up at step", str(e.exception))
        self.assertEqual(str(e.exception).replace(py_dir, "DIR"),
                         cli_message.replace(os.path.join(root, "cli"), "DIR"))
        # The last good checkpoint is kept: a restart loads it.
        again = granflow.Simulation.restart(py_dir)
        self.assertLess(again.time, sim.time)
        self.assertTrue(os.path.exists(os.path.join(py_dir, "particles.pvd")))

    def test_bad_case_in_simulation_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "sph.particles_across_width"):
            granflow.Case.from_toml(case_file("column_collapse_sph.toml"),
                                    overrides={"sph.particles_across_width": -3})
        with self.assertRaisesRegex(ValueError, "no checkpoint.bin"):
            granflow.Simulation.restart(fresh_dir("no_checkpoint"))

    def test_ctrl_c_raises_keyboard_interrupt_after_a_step_with_a_checkpoint(self):
        out = fresh_dir("interrupt")
        sim = granflow.Simulation(coarse("column_collapse_sph.toml", SPH_COARSE,
                                         **{"case.end_time": 100.0}), out=out)
        timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            sim.run()
        timer.join()
        stopped = sim.time
        self.assertGreater(stopped, 0.0)
        self.assertLess(stopped, 100.0)
        again = granflow.Simulation.restart(out)
        self.assertEqual(again.time, stopped)
        again.step(3)

    def test_ctrl_c_stops_granflow_run_and_python_keeps_its_handler(self):
        out = fresh_dir("interrupt_run")
        case = coarse("column_collapse_sph.toml", SPH_COARSE, **{"case.end_time": 100.0})
        timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            granflow.run(case, out)
        timer.join()
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint.bin")))
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)
        # Python's own handler is back: the next Ctrl-C reaches Python again.
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            granflow.Simulation.restart(out).run()
        timer.join()


if __name__ == "__main__":
    unittest.main()
