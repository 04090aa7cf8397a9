"""The speed distribution (Figs. 10, 12) and the measured-distribution reader."""
import os
import tempfile
import unittest

import numpy as np

from lbdem_post import InputError
from lbdem_post import distribution as dm

import synthetic


class Distribution(unittest.TestCase):
    def test_sums_to_100_and_weights_by_fluid_fraction(self):
        rng = np.random.default_rng(5)
        speed = rng.random((60, 40)) * 3e-3
        fluid = rng.random((60, 40))
        fluid[fluid < 0.2] = 0.0
        d = dm.distribution(speed, fluid, bins=37)
        self.assertAlmostEqual(d["percent"].sum(), 100.0, delta=1e-9)
        self.assertEqual(len(d["percent"]), 37)
        self.assertEqual(len(d["edges"]), 38)
        self.assertEqual(d["max"], speed[fluid > 0].max())
        self.assertAlmostEqual(d["edges"][-1], d["max"], delta=1e-18)
        self.assertAlmostEqual(d["mean"], (fluid * speed).sum() / fluid.sum(), delta=1e-15)
        # every bin's share is the fluid area of its speeds, by brute force
        for k in (0, 10, 36):
            lo, hi = d["edges"][k], d["edges"][k + 1]
            sel = (speed >= lo) & ((speed < hi) if k < 36 else (speed <= hi))
            self.assertAlmostEqual(d["percent"][k], 100 * fluid[sel].sum() / fluid.sum(), delta=1e-9)

    def test_known_mode_and_solid_cells_ignored(self):
        # 10 bins up to 1.0: 6 cells at 0.35 (bin 3), 3 at 0.75, 1 at 1.0 (last bin);
        # a solid cell at speed 5 must not set the maximum or count.
        speed = np.array([0.35] * 6 + [0.75] * 3 + [1.0] + [5.0]).reshape(1, -1)
        fluid = np.array([1.0] * 10 + [0.0]).reshape(1, -1)
        d = dm.distribution(speed, fluid, bins=10)
        self.assertEqual(d["max"], 1.0)
        self.assertEqual(d["mode_bin"], 3)
        self.assertAlmostEqual(d["mode"], 0.35, delta=1e-15)
        self.assertAlmostEqual(d["percent"][3], 60.0, delta=1e-12)
        self.assertAlmostEqual(d["percent"][7], 30.0, delta=1e-12)
        self.assertAlmostEqual(d["percent"][9], 10.0, delta=1e-12)
        # a partly solid cell counts with its fluid fraction
        fluid2 = fluid.copy()
        fluid2[0, 9] = 0.5
        d2 = dm.distribution(speed, fluid2, bins=10)
        self.assertAlmostEqual(d2["percent"][9], 100 * 0.5 / 9.5, delta=1e-12)

    def test_common_upper_bound(self):
        speed = np.full((2, 2), 0.5)
        d = dm.distribution(speed, np.ones((2, 2)), bins=4, upper=2.0)
        self.assertAlmostEqual(d["percent"][1], 100.0, delta=1e-12)  # 0.5 in [0.5, 1.0)
        self.assertEqual(d["edges"][-1], 2.0)  # numpy.linspace's last edge is `upper` itself, not a sum

    def test_csv_round_trip(self):
        d = dm.distribution(np.linspace(0, 1, 50).reshape(5, 10), np.ones((5, 10)), bins=7)
        with tempfile.TemporaryDirectory() as t:
            p = os.path.join(t, "d.csv")
            dm.write_csv(p, d)
            with open(p) as f:
                self.assertEqual(f.readline().strip(), "bin_lower_m_per_s,bin_upper_m_per_s,percent_of_fluid_area")
            edges, percent = dm.read_csv(p)
        np.testing.assert_array_equal(edges, d["edges"])
        np.testing.assert_array_equal(percent, d["percent"])


class Measured(unittest.TestCase):
    def write(self, text):
        f = tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False)
        f.write(text)
        f.close()
        self.addCleanup(os.unlink, f.name)
        return f.name

    def test_two_columns_in_cm_per_s(self):
        p = self.write("# digitised from a figure\nspeed_cm_per_s,percent\n0.1,5\n0.3,40\n0.5,30\n0.9,0\n")
        m = dm.read_measured(p)
        np.testing.assert_allclose(m["centres"], [1e-3, 3e-3, 5e-3, 9e-3], rtol=1e-15)
        self.assertAlmostEqual(m["peak"], 3e-3, delta=1e-18)
        self.assertAlmostEqual(m["max"], 5e-3, delta=1e-18)  # the last non-zero share
        self.assertAlmostEqual(m["sum_percent"], 75.0, delta=1e-12)  # a sum of the four percentages

    def test_three_columns_without_header_in_m_per_s(self):
        m = dm.read_measured(self.write("0,0.001,20\n0.001,0.002,80\n"))
        np.testing.assert_allclose(m["edges"], [0, 0.001, 0.002])
        self.assertAlmostEqual(m["peak"], 0.0015, delta=1e-18)

    def test_malformed_files_name_the_line(self):
        cases = {
            "speed,percent\n0.1,5\n0.2,abc\n": "line 3",
            "speed,percent\n0.1,5\n0.2\n": "line 3: 1 columns, 2 expected",
            "a,b,c,d\n1,2,3,4\n": "line 1: 4 columns",
            "# nothing\n": "no data",
            "speed,percent\n": "no data lines",
            "speed,percent\n0.2,5\n0.1,3\n": "increase",
            "speed,percent\n0.1,-5\n": "line 2",
            "lower,upper,percent\n0.2,0.1,5\n": "line 2: the upper speed",
        }
        for text, message in cases.items():
            p = self.write(text)
            with self.assertRaises(InputError) as e:
                dm.read_measured(p)
            self.assertIn(message, str(e.exception), text)
            self.assertTrue(str(e.exception).startswith(p), str(e.exception))

    def test_missing_file(self):
        with self.assertRaises(InputError) as e:
            dm.read_measured("/nonexistent/measured.csv")
        self.assertIn("/nonexistent/measured.csv: cannot read", str(e.exception))


if __name__ == "__main__":
    unittest.main()


class BedBand(unittest.TestCase):
    """The bed-only distribution: rows from the bottom to the top of the highest particle."""

    def column(self):
        # 20 x 100 cells of dx = 1 mm: a bed in rows 0-59 whose fluid flows at 1.0 m/s (720 cells)
        # and 0.3 m/s (480 cells), and a clear layer in rows 60-99 flowing uniformly at 2.5 m/s
        # (800 cells, the most of any speed). Over the whole fluid the mode is therefore 2.5; over
        # the bed, 1.0.
        dx = 1e-3
        speed = np.full((100, 20), 2.5)
        speed[:60] = 1.0
        speed[:60, :8] = 0.3
        particles = [synthetic.disk(1, 0.005, 0.030, 0.010), synthetic.disk(2, 0.015, 0.050, 0.0100)]
        return synthetic.fields(speed, dx=dx), particles

    def test_band_reaches_the_top_of_the_highest_particle(self):
        f, particles = self.column()
        lo, hi, how = dm.bed_band(particles, f.ny * f.dx)
        self.assertEqual(lo, 0.0)
        self.assertAlmostEqual(hi, 0.060, places=15)  # 0.050 + 0.010
        self.assertIn("highest particle", how)
        self.assertEqual(dm.bed_band(particles, f.ny * f.dx, band=(0.01, 0.02))[:2], (0.01, 0.02))
        self.assertIsNone(dm.bed_band([], f.ny * f.dx))
        # capped at the domain's height
        self.assertEqual(dm.bed_band([synthetic.disk(1, 0.01, 0.099, 0.01)], 0.1)[1], 0.1)

    def test_bed_excludes_the_clear_layer_and_the_modes_come_out_as_constructed(self):
        f, particles = self.column()
        lo, hi, _ = dm.bed_band(particles, f.ny * f.dx)
        w = dm.band_weights(f.ny, f.dx, lo, hi)
        # sums of weights 0 and 1 (to rounding, the weights being floats)
        self.assertAlmostEqual(w[:60].sum(), 60, delta=1e-12)  # cell centres 0.5 ... 59.5 mm are in the band
        self.assertAlmostEqual(w[60:].sum(), 0, delta=1e-12)  # the clear layer is not
        whole = dm.distribution(f.speed, f.fluid, bins=100)
        bed = dm.distribution(f.speed, f.fluid * w, bins=100)
        self.assertAlmostEqual(bed["fluid_cells"], 1200.0, delta=1e-9)  # a sum of 1200 unit weights
        self.assertEqual(bed["max"], 1.0)  # no 2.5 m/s cell in the bed (the maximum is one cell's speed, copied)
        # modes: the centres of the bins holding 1.0 (bins of 0.01 m/s) and 2.5 (bins of 0.025 m/s)
        self.assertAlmostEqual(bed["mode"], 0.995, places=12)  # 1.0 is the maximum: the last bin
        self.assertAlmostEqual(whole["mode"], 2.4875, places=12)
        self.assertAlmostEqual(bed["percent"][bed["mode_bin"]], 60.0, places=9)
        self.assertAlmostEqual(bed["percent"].sum(), 100.0, places=9)
        self.assertAlmostEqual(bed["mean"], 0.72, places=12)
