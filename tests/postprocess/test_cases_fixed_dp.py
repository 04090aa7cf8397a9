"""cases/column_sweep_fixed_dp.toml (docs/column.md, "Fixed flux or fixed pressure difference"):
the paper's porosity sweep on column.toml's beds, driven by a fixed pressure difference of 0.0851 Pa
(top 0.0851 Pa, bottom 0 Pa gauge) without irrigation control; everything else is column.toml's."""
import os
import tomllib
import unittest

CASES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "cases")


def load(name):
    with open(os.path.join(CASES, name), "rb") as f:
        return tomllib.load(f)


class FixedPressureSweep(unittest.TestCase):
    def test_sweep_is_the_porosity_sweep_on_the_fixed_dp_base(self):
        sweep = load("column_sweep_fixed_dp.toml")
        self.assertEqual(sweep["base"], "column_fixed_dp.toml")
        sets = {c["name"]: c["set"] for c in sweep["case"]}
        self.assertEqual(sorted(sets), ["dp0.0851_n25", "dp0.0851_n30", "dp0.0851_n35"])
        for name, s in sets.items():
            self.assertEqual(s, [f"packing.target_porosity = 0.{name[-2:]}"])

    def test_base_is_column_toml_with_pressure_sides_and_no_irrigation(self):
        base, column = load("column_fixed_dp.toml"), load("column.toml")
        self.assertNotIn("irrigation", base)
        self.assertEqual(base["boundary"]["top"], {"type": "pressure", "pressure": 0.0851})
        self.assertEqual(base["boundary"]["bottom"], {"type": "pressure", "pressure": 0.0})
        self.assertNotIn("left", base["boundary"])  # the side walls stay no-slip walls
        self.assertNotIn("right", base["boundary"])
        for key in column:
            if key != "irrigation":
                self.assertEqual(base[key], column[key], key)


if __name__ == "__main__":
    unittest.main()
