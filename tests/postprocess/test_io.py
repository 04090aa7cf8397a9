"""Reading run folders: inlet/outlet sides, images, bad folders."""
import json
import os
import tempfile
import unittest

import numpy as np
from PIL import Image

from lbdem_post import InputError, io
from synthetic import fields


class Sides(unittest.TestCase):
    def test_irrigation_names_the_inlet(self):
        self.assertEqual(io.flow_sides({"irrigation": {"inlet_side": "left"}}), ("left", "right"))

    def test_open_sides_by_flux_then_pressure(self):
        b = {"left": {"type": "wall"}, "right": {"type": "wall"},
             "bottom": {"type": "pressure", "outward_flux_m2_per_s": 1e-6, "mean_pressure_pa": 0.0},
             "top": {"type": "pressure", "outward_flux_m2_per_s": -1e-6, "mean_pressure_pa": 0.005}}
        self.assertEqual(io.flow_sides({"boundaries": b}), ("top", "bottom"))
        b["bottom"]["outward_flux_m2_per_s"], b["top"]["outward_flux_m2_per_s"] = -1e-6, 1e-6
        self.assertEqual(io.flow_sides({"boundaries": b}), ("bottom", "top"))
        del b["bottom"]["outward_flux_m2_per_s"]
        self.assertEqual(io.flow_sides({"boundaries": b}), ("top", "bottom"))  # higher pressure

    def test_closed_or_periodic(self):
        walls = {s: {"type": "wall"} for s in io.SIDES}
        self.assertEqual(io.flow_sides({"boundaries": walls}), (None, None))
        walls["left"] = {"type": "velocity"}  # an open side without one facing it
        self.assertEqual(io.flow_sides({"boundaries": walls}), (None, None))


class Interpolation(unittest.TestCase):
    def test_bilinear_between_cell_centres(self):
        jj, ii = np.mgrid[0:5, 0:7]
        f = fields(1.0 + 2.0 * ii + 10.0 * jj, dx=0.5)
        # cell (i, j) centred at ((i + 1/2) dx, (j + 1/2) dx)
        # bilinear interpolation is exact on a linear field, to rounding (values of order 10)
        self.assertAlmostEqual(f.speed_at(0.25, 0.25), 1.0, delta=1e-12)
        self.assertAlmostEqual(f.speed_at(0.5, 0.75), 1.0 + 2.0 * 0.5 + 10.0, delta=1e-12)
        self.assertAlmostEqual(f.speed_at(0.0, 0.0), 1.0, delta=1e-12)  # clamped at the edges
        self.assertAlmostEqual(f.speed_at(3.5, 2.5), 1.0 + 12.0 + 40.0, delta=1e-12)


class Images(unittest.TestCase):
    def png(self, a):
        f = tempfile.NamedTemporaryFile(suffix=".png", delete=False)
        f.close()
        self.addCleanup(os.unlink, f.name)
        Image.fromarray(a).save(f.name)
        return f.name

    def test_grey_levels_threshold_and_otsu(self):
        a = np.zeros((4, 6), np.uint8)
        a[:, 3:] = 200   # bright right half: solid by default
        a[0, 0] = 40     # dark grey speck in the pore
        p = self.png(a)
        pore = io.read_pore_image(p)
        self.assertTrue(pore[:, :3].all() and not pore[:, 3:].any())
        self.assertTrue(io.read_pore_image(p, threshold=0.1)[0, 0] == False)  # noqa: E712 (40/255 > 0.1)
        dark = io.read_pore_image(p, solid_is_dark=True)
        np.testing.assert_array_equal(dark, ~pore)

    def test_rgb_and_sixteen_bit(self):
        a = np.zeros((3, 4, 3), np.uint8)
        a[:, 2:] = 255
        self.assertEqual(io.read_pore_image(self.png(a)).sum(), 6)
        b = np.zeros((3, 4), np.uint16)
        b[:, :1] = 60000
        self.assertEqual(io.read_pore_image(self.png(b)).sum(), 9)

    def test_bad_images(self):
        with self.assertRaises(InputError) as e:
            io.read_pore_image("/nonexistent.png")
        self.assertIn("/nonexistent.png: cannot open the image", str(e.exception))
        with self.assertRaises(InputError) as e:
            io.read_pore_image(self.png(np.full((3, 3), 7, np.uint8)))
        self.assertIn("uniform image", str(e.exception))
        with tempfile.NamedTemporaryFile("w", suffix=".png", delete=False) as f:
            f.write("not a picture")
        self.addCleanup(os.unlink, f.name)
        with self.assertRaises(InputError) as e:
            io.read_pore_image(f.name)
        self.assertIn("cannot read the image", str(e.exception))


class Folders(unittest.TestCase):
    def test_missing_and_malformed(self):
        with tempfile.TemporaryDirectory() as t:
            with self.assertRaises(InputError) as e:
                io.load_run(t)
            self.assertIn("no summary.json", str(e.exception))
            with open(os.path.join(t, "summary.json"), "w") as f:
                f.write("{ not json")
            with self.assertRaises(InputError) as e:
                io.load_run(t)
            self.assertIn("summary.json: not valid JSON", str(e.exception))
            with open(os.path.join(t, "summary.json"), "w") as f:
                json.dump({"lattice": {"nx": 2, "ny": 2}}, f)
            with self.assertRaises(InputError) as e:
                io.load_run(t)
            self.assertIn("no fields", str(e.exception))
            with open(os.path.join(t, "fields_00000010.h5"), "w") as f:
                f.write("truncated")
            with self.assertRaises(InputError) as e:
                io.load_run(t)
            self.assertIn("fields_00000010.h5: cannot read the HDF5 fields", str(e.exception))

    def test_sweep_csv(self):
        with tempfile.TemporaryDirectory() as t:
            p = os.path.join(t, "sweep.csv")
            with open(p, "w") as f:
                f.write("# comment\ncase,status,rate_ml_per_s\nA,0,0.3\nB,1,0.5\n")
            rows = io.read_sweep_csv(p)
            self.assertEqual([r["case"] for r in rows], ["A", "B"])
            with open(p, "w") as f:
                f.write("# comment\nname,status\n")
            with self.assertRaises(InputError) as e:
                io.read_sweep_csv(p)
            self.assertIn("no 'case' column", str(e.exception))


if __name__ == "__main__":
    unittest.main()
