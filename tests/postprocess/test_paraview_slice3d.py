"""ParaView, the real client, on a 3D bed of spheres: postprocess/paraview_slice3d.py renders the
longitudinal slice of cases/fixed_bed3d.toml's run (normal y, and normal x) headless, and what
ParaView computed is checked against the geometry and the run's HDF5 fields.

  - the plane goes through the centre of the cell layer that holds the box's axis: layer n // 2
    along the normal (the axis lies on a face for an even count; the script takes the layer above);
  - the spheres it cuts are exactly those with |c - p0| < r_h (c the centre's coordinate along the
    normal, p0 the plane's, r_h = hydraulic_radius_ratio x the particle file's radius), and each
    cut is the circle of radius rho = sqrt(r_h^2 - (c - p0)^2) about the centre's in-plane
    coordinates, to the glyph's tessellation. The sphere source (theta and phi resolution N = M =
    64) is a convex polyhedron with its vertices on the sphere; each face lies in the plane of a
    latitude-longitude quad whose angular circumradius is at most hypot(pi/N, pi/(2(M - 1))), so
    the polyhedron holds the ball of r_in = r_h cos(that) (1 - 0.15 %; 1 - cos(pi/64) = 0.12 % would
    be the longitude step alone). Its cut lies between the disks of radius rho_in = sqrt(r_in^2 -
    d^2) and rho: each half-extent is in [rho_in, rho], and the bounds' midpoint within
    (rho - rho_in) / 2 of the centre (plus float32 glyph points, 1e-7 of a coordinate). No sphere
    has r_in <= |d| <= r_h, so the cut set is the same for the polyhedra as for the spheres;
  - the slice's speed range equals the range of `speed` over that cell layer in the HDF5 file
    exactly: a plane through the layer's cell centres crosses no other cell, and the Slice of cell
    data copies each cell's value (no interpolation), float64 as written;
  - the PNG has the requested size, and every cut circle is drawn white where it lies (sampled
    round each circle, within a pixel of it);
  - a 2D run (fields with no cell layers along z) and a missing folder are refused: one line on
    stderr, exit status 2.

Environment: LBDEM_POST_RUN (the fixed_bed3d run's folder), LBDEM_POST_RUN2D (a 2D run's folder).
"""
import csv
import glob
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import tomllib
import unittest

import h5py
import numpy as np
from PIL import Image

RUN = os.environ.get("LBDEM_POST_RUN", "")
RUN2D = os.environ.get("LBDEM_POST_RUN2D", "")
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
PVPYTHON = os.path.join(ROOT, "postprocess", "pvpython")
SCRIPT = os.path.join(ROOT, "postprocess", "paraview_slice3d.py")
CASE = os.path.join(ROOT, "cases", "fixed_bed3d.toml")
SIZE = (450, 600)  # the picture asked for (150 px of it the colour bar)
RES = 64  # the sphere glyph's theta and phi resolution (the script's default)


def pv(args, timeout=120):
    """postprocess/pvpython ARGS, headless (a virtual display)."""
    env = dict(os.environ, LP_NUM_THREADS="1")  # Mesa's software renderer: one thread, the cores are shared
    env.pop("DISPLAY", None)
    return subprocess.run([PVPYTHON] + args, capture_output=True, text=True, timeout=timeout, env=env)


def read_bed(case):
    with open(case, "rb") as f:
        particles = tomllib.load(f)["particles"]
    path = os.path.join(os.path.dirname(case), particles["file"])
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return particles["hydraulic_radius_ratio"], {int(r["id"]): [float(r[k]) for k in ("x", "y", "z", "r")]
                                                 for r in rows}


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class SliceOfTheBed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_slice3d_")
        cls.renders = {}
        for normal in ("y", "x"):
            png = os.path.join(cls.tmp, f"slice_{normal}.png")
            r = pv([SCRIPT, RUN, "--out", png, "--size", str(SIZE[0]), str(SIZE[1]), "--normal", normal])
            line = [x for x in r.stdout.splitlines() if x.startswith("slice3d: ")]
            cls.renders[normal] = (r, png, json.loads(line[-1][len("slice3d: "):]) if line else None)
        with open(os.path.join(RUN, "summary.json")) as f:
            cls.summary = json.load(f)
        cls.ratio, cls.bed = read_bed(CASE)
        last = sorted(glob.glob(os.path.join(RUN, "fields_*.h5")))[-1]
        with h5py.File(last, "r") as f:
            cls.speed = f["speed"][...]  # [nz][ny][nx]
            cls.h5_time = float(f.attrs["time"])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def seen(self, normal):
        r, png, s = self.renders[normal]
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-3000:])
        self.assertIsNotNone(s, r.stdout[-2000:])
        return r, png, s

    def plane(self, normal):
        """(axis index n, in-plane axes, p0 = the layer's centre, layer) as the geometry gives them."""
        n = "xyz".index(normal)
        cells = [self.summary["lattice"][k] for k in ("nx", "ny", "nz")]
        dx = self.summary["units"]["dx_m"]
        layer = cells[n] // 2
        return n, (1 - n, 2), (layer + 0.5) * dx, layer

    def test_hydraulic_radius_of_the_case(self):
        self.assertEqual(self.summary["immersed_boundary"]["hydraulic_radius_ratio"], self.ratio)
        self.assertEqual(self.ratio, 0.8)

    def test_plane_through_the_axis_cell_layer(self):
        dx = self.summary["units"]["dx_m"]
        for normal in ("y", "x"):
            with self.subTest(normal=normal):
                _, _, s = self.seen(normal)
                n, _, p0, layer = self.plane(normal)
                self.assertEqual(s["normal"], [1.0 if k == n else 0.0 for k in range(3)])
                self.assertEqual(s["layers"], [layer])
                self.assertAlmostEqual(s["origin"][n], p0, delta=1e-12)
                self.assertLessEqual(abs(s["origin"][n] - s["axis_m"][n]), 0.5 * dx + 1e-12)
                # the 8 mm x 8 mm box's middle, half the sum of ParaView's bounds: to rounding
                np.testing.assert_allclose(s["axis_m"], [0.004, 0.004], rtol=0, atol=1e-15)
                self.assertEqual(s["time_s"], self.h5_time)  # copied: fields.pvd's time of the step, the .h5's

    def test_cut_spheres_are_the_circles_of_the_geometry(self):
        eps = 1.0 - math.cos(math.hypot(math.pi / RES, math.pi / (2 * (RES - 1))))  # 1.52e-3
        for normal in ("y", "x"):
            with self.subTest(normal=normal):
                _, _, s = self.seen(normal)
                n, (iu, iv), p0, _ = self.plane(normal)
                self.assertEqual(s["resolution"], RES)
                self.assertEqual(s["spheres"], len(self.bed))
                expected = {}
                for k, v in self.bed.items():
                    rh, d = self.ratio * v[3], v[n] - p0
                    r_in = rh * (1.0 - eps)
                    self.assertFalse(r_in <= abs(d) <= rh, f"sphere {k} within the tessellation of the plane")
                    if abs(d) < rh:
                        expected[k] = (v[iu], v[iv], math.sqrt(rh * rh - d * d), math.sqrt(r_in * r_in - d * d))
                self.assertGreaterEqual(len(expected), 3)
                got = {c["id"]: c for c in s["circles"]}
                self.assertEqual(sorted(got), sorted(expected))
                self.assertEqual(s["spheres_cut"], len(expected))
                worst, bound = [0.0, 0.0], 0.0
                for k, (cu, cv, rho, rho_in) in expected.items():
                    c = got[k]
                    f32 = 1e-7 * 0.016  # float32 glyph points: 1e-7 of a coordinate (< 16 mm)
                    for a, want in enumerate((cu, cv)):
                        self.assertAlmostEqual(c["centre"][a], want, delta=0.5 * (rho - rho_in) + f32)
                        self.assertGreaterEqual(c["half_extents"][a], rho_in - f32)
                        self.assertLessEqual(c["half_extents"][a], rho + f32)
                        worst[0] = max(worst[0], abs(c["centre"][a] - want) / rho)
                        worst[1] = max(worst[1], abs(c["half_extents"][a] - rho) / rho)
                    self.assertTrue(rho_in - f32 <= c["radius"] <= rho + f32)
                    bound = max(bound, (rho - rho_in) / rho)
                print(f"slice3d normal {normal}: {len(expected)} circles, centres within {worst[0]:.2e} rho, "
                      f"half-extents within {worst[1]:.2e} rho (bound (rho - rho_in) / rho <= {bound:.2e})")

    def test_speed_range_is_the_cell_layers(self):
        for normal in ("y", "x"):
            with self.subTest(normal=normal):
                _, _, s = self.seen(normal)
                _, _, _, layer = self.plane(normal)
                cells = self.speed[:, layer, :] if normal == "y" else self.speed[:, :, layer]
                self.assertEqual(s["speed_range_m_per_s"], [float(cells.min()), float(cells.max())])

    def test_picture_has_the_size_and_the_white_circles(self):
        for normal in ("y", "x"):
            with self.subTest(normal=normal):
                r, png, s = self.seen(normal)
                self.assertIn(f"wrote {png} ", r.stdout)
                img = np.asarray(Image.open(png).convert("RGB")).astype(float)
                self.assertEqual((img.shape[1], img.shape[0]), SIZE)
                m = re.search(r"domain at pixels (\S+) (\S+) (\S+) (\S+), (\S+) m per pixel", r.stdout)
                x0, x1, y0, y1, upp = (float(m.group(k)) for k in range(1, 6))
                self.assertGreaterEqual((y1 - y0) / SIZE[1], 0.9)  # the slice fills the picture's height
                n, (iu, iv), p0, _ = self.plane(normal)
                umin, vmax = 0.0, self.summary["lattice"]["nz"] * self.summary["units"]["dx_m"]
                white = img.min(axis=2) > 200
                # inside the slice, off the circles: the field's colours, not the background
                inside = white[int(y0) + 3:int(y1) - 3, int(x0) + 3:int(x1) - 3]
                self.assertLess(inside.mean(), 0.05)
                for c in s["circles"]:
                    v = self.bed[c["id"]]
                    rho = math.sqrt((self.ratio * v[3]) ** 2 - (v[n] - p0) ** 2)
                    cx, cy, rp = x0 + (v[iu] - umin) / upp, y0 + (vmax - v[iv]) / upp, rho / upp
                    hits = 0
                    for k in range(90):
                        a = 2.0 * math.pi * k / 90
                        px, py = int(round(cx + rp * math.cos(a))), int(round(cy - rp * math.sin(a)))
                        hits += bool(white[py - 1:py + 2, px - 1:px + 2].any())
                    with self.subTest(sphere=c["id"]):
                        self.assertGreater(rp, 10.0)
                        self.assertGreaterEqual(hits, 88)


@unittest.skipUnless(RUN2D, "LBDEM_POST_RUN2D not set")
class Refusals(unittest.TestCase):
    def refused(self, run, words):
        r = pv([SCRIPT, run, "--out", os.path.join(tempfile.gettempdir(), "lbdem_slice3d_refused.png")])
        self.assertEqual(r.returncode, 2, r.stdout[-1000:] + r.stderr[-2000:])
        lines = [x for x in r.stderr.splitlines() if x.startswith("paraview_slice3d: ")]
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn(words, lines[0])
        self.assertNotIn("wrote", r.stdout)

    def test_a_2d_run_is_refused(self):
        self.refused(RUN2D, "a 2D run")

    def test_a_missing_folder_is_refused(self):
        self.refused(os.path.join(tempfile.gettempdir(), "lbdem_no_such_run"), "no such run folder")

    def test_a_bad_colormap_is_refused(self):
        r = pv([SCRIPT, RUN or RUN2D, "--colormap", "rainbow",
                "--out", os.path.join(tempfile.gettempdir(), "lbdem_slice3d_refused.png")])
        self.assertEqual(r.returncode, 2, r.stdout[-1000:] + r.stderr[-2000:])
        lines = [x for x in r.stderr.splitlines() if x.startswith("paraview_slice3d: ")]
        self.assertEqual(lines, ["paraview_slice3d: --colormap: rainbow: not a colour map of these pictures "
                                 "(viridis, cividis, plasma, inferno, magma, jet)"], r.stderr)
        self.assertNotIn("wrote", r.stdout)


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class SpeedScriptRefuses3D(unittest.TestCase):
    """postprocess/paraview_speed.py draws a 2D run's field looking down z: on a 3D run it would show
    the box's top face, so it refuses it (one line, exit 2) and names paraview_slice3d.py."""

    def test_a_3d_run_is_refused(self):
        with tempfile.TemporaryDirectory() as t:
            png = os.path.join(t, "speed.png")
            r = pv([os.path.join(ROOT, "postprocess", "paraview_speed.py"), RUN, "--out", png])
            self.assertEqual(r.returncode, 2, r.stdout[-1000:] + r.stderr[-2000:])
            lines = [x for x in r.stderr.splitlines() if x.startswith("paraview_speed: ")]
            self.assertEqual(len(lines), 1, r.stderr)
            self.assertRegex(lines[0], r"fields\.pvd: a 3D run \(64 cells along z\): .*paraview_slice3d\.py")
            self.assertNotIn("wrote", r.stdout)
            self.assertFalse(os.path.exists(png))


if __name__ == "__main__":
    unittest.main()
