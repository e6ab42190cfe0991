"""granflow.Case: the command line's validation and messages, from Python."""
import re
import unittest

from support import DEM_COARSE, SPH_COARSE, case_file, cli, set_args

import granflow


class CaseTest(unittest.TestCase):
    def test_from_toml_applies_overrides(self):
        c = granflow.Case.from_toml(case_file("column_collapse_dem.toml"),
                                    overrides={"dem.rolling_friction": 0.1})
        self.assertEqual(c["dem.rolling_friction"], 0.1)
        self.assertEqual(c["case.method"], "dem")
        self.assertEqual(c["dem.diameters"], [0.0016, 0.003])
        self.assertEqual(c.where("dem.rolling_friction"), "--set")

    def test_dict_nested_or_dotted_and_set(self):
        a = granflow.Case({"case": {"method": "sph", "end_time": 0.5}})
        b = granflow.Case({"case.method": "sph", "case.end_time": 0.5})
        self.assertEqual(a.to_toml(), b.to_toml())
        self.assertEqual(a["case.end_time"], 0.5)
        a.set("output.frames", False)
        a["sph.particles_across_width"] = 12
        self.assertIs(a["output.frames"], False)
        self.assertEqual(a["sph.particles_across_width"], 12)
        self.assertIn("particles_across_width = 12", a.to_toml())

    def test_unknown_key_raises_value_error_naming_it(self):
        c = granflow.Case.from_toml(case_file("column_collapse_dem.toml"))
        with self.assertRaisesRegex(ValueError, "dem.rolling_frction"):
            c.set("dem.rolling_frction", 0.1)
        with self.assertRaisesRegex(ValueError, "unknown key .dem.rolling_frction. .known keys"):
            granflow.Case({"dem.rolling_frction": 0.1})

    def test_bad_value_gives_the_command_lines_message(self):
        path = case_file("column_collapse_dem.toml")
        code, out = cli("check", path, "--set", "dem.friction=-1")
        self.assertEqual(code, 2, out)
        cli_message = out.strip().removeprefix("granflow: error: ")
        with self.assertRaises(ValueError) as e:
            granflow.Case.from_toml(path, overrides={"dem.friction": -1})
        self.assertEqual(str(e.exception), cli_message)
        self.assertIn("dem.friction", cli_message)
        c = granflow.Case.from_toml(path)
        with self.assertRaisesRegex(ValueError, "case.method"):
            c.set("case.method", "lattice-boltzmann")
        self.assertEqual(c["case.method"], "dem", "a refused value leaves the case as it was")
        with self.assertRaisesRegex(ValueError, "dem.friction"):
            c.set("dem.friction", "high")

    def test_check_matches_the_command_line(self):
        for name, coarse in (("column_collapse_dem.toml", DEM_COARSE),
                             ("column_collapse_sph.toml", SPH_COARSE)):
            with self.subTest(name):
                d = granflow.Case.from_toml(case_file(name), overrides=coarse).check()
                code, out = cli("check", case_file(name), *set_args(coarse))
                self.assertEqual(code, 0, out)
                self.assertEqual(int(re.search(r"particles\s+(\d+)", out).group(1)),
                                 d["particles"])
                self.assertEqual(float(re.search(r"time step\s+(\S+) s", out).group(1)),
                                 float("%.6g" % d["time_step"]))
                self.assertEqual(int(re.search(r"= (\d+) steps", out).group(1)), d["steps"])
                self.assertGreater(len(d), 5, "the derived quantities come too")


if __name__ == "__main__":
    unittest.main()
