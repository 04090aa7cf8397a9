"""ParaView, the real client: postprocess/paraview_speed.py rendered headless (xvfb-run + pvpython)
on an lbdem run, and the run's fields.pvd and particles.pvd opened with ParaView's own reader.

The picture is checked for what a user looks at: the domain fills the picture's height (the camera
fitted to its bounds), its pixels are the speed field in the Jet map and span most of the map, and
every disk is drawn as a smooth white circle of its hydraulic radius where it lies.

Environment: LBDEM_POST_RUN (a run folder with fields.pvd and particles.pvd). pvpython is run
through postprocess/pvpython (ParaView's modules as install_deps.sh unpacks them, xvfb-run without
a display).
"""
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import unittest

import numpy as np
from PIL import Image

RUN = os.environ.get("LBDEM_POST_RUN", "")
HERE = os.path.dirname(os.path.abspath(__file__))
POST = os.path.normpath(os.path.join(HERE, "..", "..", "postprocess"))
SCRIPT = os.path.join(POST, "paraview_speed.py")
PVPYTHON = os.path.join(POST, "pvpython")

# ParaView's "Jet" preset (RGB control points on [-1, 1]), sampled finely.
JET_POINTS = [(-1.0, 0.0, 0.0, 0.5625), (-0.777778, 0.0, 0.0, 1.0), (-0.269841, 0.0, 1.0, 1.0),
              (-0.015873, 0.5, 1.0, 0.5), (0.238095, 1.0, 1.0, 0.0), (0.746032, 1.0, 0.0, 0.0),
              (1.0, 0.5, 0.0, 0.0)]


def jet_table(n=512):
    xs = np.array([p[0] for p in JET_POINTS])
    pos = np.linspace(-1.0, 1.0, n)
    rgb = np.stack([np.interp(pos, xs, [p[k] for p in JET_POINTS]) for k in (1, 2, 3)], axis=1)
    return (pos + 1.0) / 2.0, rgb * 255.0


def pv(args, timeout=120):
    """postprocess/pvpython ARGS, headless (a virtual display)."""
    env = dict(os.environ, LP_NUM_THREADS="1")  # Mesa's software renderer: one thread, the cores are shared
    env.pop("DISPLAY", None)
    return subprocess.run([PVPYTHON] + args, capture_output=True, text=True, timeout=timeout, env=env)


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class ParaViewClient(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_pv_")
        # --colormap jet: the paper's look, whose colours the checks below match; the default map
        # (viridis, perceptually uniform) in a second picture
        cls.png = os.path.join(cls.tmp, "speed_paraview.png")
        cls.render = pv([SCRIPT, RUN, "--out", cls.png, "--colormap", "jet"])
        cls.png_default = os.path.join(cls.tmp, "speed_paraview_default.png")
        cls.render_default = pv([SCRIPT, RUN, "--out", cls.png_default])
        a = pv([os.path.join(HERE, "pv_arrays.py"), RUN])
        cls.arrays_run = a
        line = [x for x in a.stdout.splitlines() if x.startswith("pv_arrays: ")]
        cls.seen = json.loads(line[-1][len("pv_arrays: "):]) if line else None

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    # --- the files as ParaView reads them ---------------------------------------------------------
    def test_fields_pvd_has_the_documented_arrays_and_units(self):
        self.assertIsNotNone(self.seen, self.arrays_run.stdout[-2000:] + self.arrays_run.stderr[-2000:])
        f = self.seen["fields"]
        with open(os.path.join(RUN, "summary.json")) as fh:
            summary = json.load(fh)
        self.assertEqual(f["class"], "vtkImageData")  # the pieces of a .pvti are joined into one image
        self.assertGreaterEqual(len(f["times"]), 2)
        units = {"velocity": "m/s", "speed": "m/s", "pressure": "Pa (gauge)", "density": "kg/m^3",
                 "solid_fraction": "1"}
        comps = {"velocity": 3, "speed": 1, "pressure": 1, "density": 1, "solid_fraction": 1}
        for name, unit in units.items():
            with self.subTest(array=name):
                self.assertIn(name, f["arrays"])
                self.assertEqual(f["arrays"][name]["components"], comps[name])
                self.assertEqual(f["arrays"][name]["tuples"], f["cells"])  # one cell per lattice node
                self.assertEqual(f["field_data"].get(name + "_units"), unit)
        self.assertEqual(f["arrays"]["solid_fraction"]["min"], 0.0)
        self.assertEqual(f["arrays"]["solid_fraction"]["max"], 1.0)
        self.assertAlmostEqual(f["arrays"]["density"]["min"] / 1000.0, 1.0, delta=0.05)  # kg/m^3, not lattice
        self.assertGreater(f["arrays"]["speed"]["max"], 0.0)
        self.assertLess(f["arrays"]["speed"]["max"], 1.0)  # m/s of a seeping bed, not lattice units
        self.assertEqual(f["cells"], 100 * 200)  # fixed_bed.toml: 100 x 200 nodes
        self.assertAlmostEqual(f["bounds"][1], 0.02, places=12)  # metres
        self.assertAlmostEqual(f["bounds"][3], 0.04, places=12)
        self.assertEqual(summary["parallel"]["ranks"] > 1, os.path.isdir(os.path.join(RUN, "fields_00000000")))

    def test_particles_pvd_has_the_documented_arrays_and_units(self):
        self.assertIsNotNone(self.seen)
        p = self.seen["particles"]
        self.assertEqual(p["points"], 18)  # fixed_bed_particles.csv
        units = {"radius": "m", "hydraulic_radius": "m", "velocity": "m/s", "omega": "rad/s"}
        for name in ("id", "radius", "hydraulic_radius", "velocity", "omega", "force", "torque"):
            with self.subTest(array=name):
                self.assertIn(name, p["arrays"])
                self.assertEqual(p["arrays"][name]["tuples"], 18)
        for name, unit in units.items():
            self.assertEqual(p["field_data"].get(name + "_units"), unit)
        self.assertTrue(p["field_data"]["force_units"].startswith("N/m"))
        self.assertTrue(p["field_data"]["torque_units"].startswith("N"))
        self.assertEqual(p["arrays"]["force"]["components"], 3)
        # hydraulic_radius is 0.8 of the contact radius (fixed_bed.toml)
        self.assertAlmostEqual(p["arrays"]["hydraulic_radius"]["max"] / p["arrays"]["radius"]["max"], 0.8, places=9)

    # --- the picture ------------------------------------------------------------------------------
    def frame(self, default=False):
        r, png = (self.render_default, self.png_default) if default else (self.render, self.png)
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-3000:])
        m = re.search(r"paraview_speed: wrote (\S+) .*domain at pixels (\S+) (\S+) (\S+) (\S+), (\S+) m per pixel",
                      r.stdout)
        self.assertIsNotNone(m, r.stdout)
        self.assertEqual(m.group(1), png)
        img = np.asarray(Image.open(png).convert("RGB")).astype(float)
        x0, x1, y0, y1, upp = (float(m.group(k)) for k in range(2, 7))
        return img, x0, x1, y0, y1, upp

    def test_camera_fits_the_domain(self):
        img, x0, x1, y0, y1, upp = self.frame()
        h, w, _ = img.shape
        self.assertGreaterEqual((y1 - y0) / h, 0.9)  # the domain fills the picture's height
        self.assertAlmostEqual((x1 - x0) * upp, 0.02, delta=2 * upp)
        self.assertAlmostEqual((y1 - y0) * upp, 0.04, delta=2 * upp)
        white = img.min(axis=2) > 245
        # just inside the domain's edges: the field; just outside: the white background
        inside = white[int(y0) + 3:int(y1) - 3, int(x0) + 3:int(x1) - 3]
        self.assertLess(inside[:, :3].mean() + inside[:, -3:].mean(), 0.1)
        self.assertGreater(white[:, :max(int(x0) - 3, 1)].mean(), 0.95)
        self.assertGreater(white[:max(int(y0) - 3, 1), :int(x1)].mean(), 0.95)
        self.assertGreater(white[int(y1) + 3:, :int(x1)].mean(), 0.95)

    def test_domain_shows_the_speed_field_in_the_jet_map(self):
        self.assert_speed_in_map(self.frame(), jet_table())  # --colormap jet

    def test_default_map_is_viridis(self):
        import matplotlib
        pos = np.linspace(0.0, 1.0, 512)
        table = matplotlib.colormaps["viridis"](pos)[:, :3] * 255.0
        self.assert_speed_in_map(self.frame(default=True), (pos, table))
        # and not jet's: its pure red and cyan are far from every colour of viridis
        img = self.frame(default=True)[0]
        self.assertLess(((np.abs(img - [255.0, 0.0, 0.0]).max(axis=2) < 40)).mean(), 1e-4)

    def test_a_bad_colormap_is_refused(self):
        out = os.path.join(self.tmp, "bad.png")
        r = pv([SCRIPT, RUN, "--out", out, "--colormap", "nope"])
        self.assertEqual(r.returncode, 2, r.stdout[-1000:] + r.stderr[-2000:])
        lines = [x for x in r.stderr.splitlines() if x.startswith("paraview_speed: ")]
        self.assertEqual(lines, ["paraview_speed: --colormap: nope: not a colour map of these pictures (viridis, "
                                 "cividis, plasma, inferno, magma, jet)"], r.stderr)
        self.assertFalse(os.path.exists(out))

    def assert_speed_in_map(self, frame, map_table):
        img, x0, x1, y0, y1, upp = frame
        # every other pixel each way is plenty (and four times quicker to match against the map)
        box = img[int(math.ceil(y0)) + 2:int(y1) - 2:2, int(math.ceil(x0)) + 2:int(x1) - 2:2].reshape(-1, 3)
        coloured = box[box.min(axis=1) < 230]  # not the white circles
        self.assertGreater(len(coloured), 0.9 * len(box))
        pos, table = map_table
        # nearest colour of the map, in chunks
        best_pos, best_d = [], []
        for chunk in np.array_split(coloured, max(1, len(coloured) // 20000)):
            d = ((chunk[:, None, :] - table[None, :, :]) ** 2).sum(axis=2)
            k = d.argmin(axis=1)
            best_pos.append(pos[k])
            best_d.append(np.sqrt(d[np.arange(len(k)), k]))
        best_pos, best_d = np.concatenate(best_pos), np.concatenate(best_d)
        on_map = best_d < 25.0  # of 255 per channel: the map's colours, unshaded
        self.assertGreater(on_map.mean(), 0.95)
        lo, hi = np.percentile(best_pos[on_map], [0.5, 99.9])
        self.assertLess(lo, 0.1)  # the slowest cells in the low end (jet's dark blue, viridis' dark purple)
        self.assertGreater(hi, 0.85)  # the fastest throats in the high end (jet's red, viridis' yellow)
        # and the middle of the map is used too (a field, not two colours)
        hist, _ = np.histogram(best_pos[on_map], bins=10, range=(0.0, 1.0))
        self.assertGreaterEqual((hist > 0.001 * on_map.sum()).sum(), 8)

    def test_disks_are_smooth_circles_of_their_hydraulic_radius(self):
        img, x0, x1, y0, y1, upp = self.frame()
        self.assertIsNotNone(self.seen)
        xmin, ymax = self.seen["fields"]["bounds"][0], self.seen["fields"]["bounds"][3]
        white = img.min(axis=2) > 200
        disks = self.seen["particles"]["disks"]
        self.assertEqual(len(disks), 18)
        for i, (x, y, rh) in enumerate(disks):
            cx, cy, r = x0 + (x - xmin) / upp, y0 + (ymax - y) / upp, rh / upp
            self.assertGreater(r, 20.0)  # big enough in pixels for the check to mean something
            hits, inner = 0, 0
            for k in range(90):
                a = 2.0 * math.pi * k / 90
                px, py = cx + r * math.cos(a), cy - r * math.sin(a)
                win = white[int(round(py)) - 1:int(round(py)) + 2, int(round(px)) - 1:int(round(px)) + 2]
                hits += bool(win.any())
                # half a radius inside: the disk's (slow) fluid colour, not white: a circle, not a blob
                qx, qy = cx + 0.5 * r * math.cos(a), cy - 0.5 * r * math.sin(a)
                inner += bool(white[int(round(qy)), int(round(qx))])
            with self.subTest(disk=i):
                self.assertGreaterEqual(hits, 88)  # within ~1 px of the exact circle all round
                self.assertEqual(inner, 0)


if __name__ == "__main__":
    unittest.main()
