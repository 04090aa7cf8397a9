"""The main seepage channel: through a field with a known fast lane, through a synthetic binary
image, and the distances between two paths."""
import os
import tempfile
import unittest

import numpy as np
from PIL import Image

from lbdem_post import channel as ch
from lbdem_post import io


def lane_centre(j, nx):
    """Column of a meandering lane at row j: two and a half periods of a sine, slope <= 0.6."""
    return nx / 2 + 12.0 * np.sin(2 * np.pi * j / 120.0)


class FieldChannel(unittest.TestCase):
    def test_follows_a_meandering_fast_lane(self):
        ny, nx, dx = 300, 80, 2e-4
        jj, ii = np.mgrid[0:ny, 0:nx]
        centre = lane_centre(jj, nx)
        lane = np.abs(ii - centre) <= 1.0
        speed = np.where(lane, 1e-2, 1e-4)  # a lane 100 times faster than the rest
        # a faster straight lane that is blocked half-way must not be taken
        speed[:, 5] = 5e-2
        fluid = np.ones((ny, nx))
        fluid[150:153, 3:8] = 0.0
        speed[150:153, 3:8] = 0.0
        c = ch.field_channel(speed, fluid, "top", "bottom", dx)
        self.assertIsNotNone(c)
        rows = [j for j, _ in c["cells"]]
        self.assertEqual(rows[0], ny - 1)  # starts on the inlet row
        self.assertEqual(rows[-1], 0)      # ends on the outlet row
        self.assertTrue(set(range(ny)) <= set(rows))
        # every cell of the path within one cell of the lane's centre line
        off = [abs(i - lane_centre(j, nx)) for j, i in c["cells"]]
        self.assertLessEqual(max(off), 1.0)
        self.assertTrue(all(lane[j, i] for j, i in c["cells"]))
        # no cell of the path is solid
        self.assertTrue(all(fluid[j, i] >= 0.5 for j, i in c["cells"]))
        # travel time: at least the lane's length over its speed
        self.assertGreaterEqual(c["travel_time_s"], (ny - 1) * dx / 1e-2 * 0.999)
        # the first point is the inlet row's cell centre, (j + 1/2) dx computed again here: a few ulps
        self.assertAlmostEqual(c["points_m"][0][1], (ny - 0.5) * dx, delta=1e-12 * ny * dx)

    def test_sides_left_to_right_and_no_path(self):
        speed = np.ones((20, 30))
        fluid = np.ones((20, 30))
        c = ch.field_channel(speed, fluid, "left", "right", 1.0)
        self.assertEqual(c["cells"][0][1], 0)
        self.assertEqual(c["cells"][-1][1], 29)
        self.assertEqual(len(c["cells"]), 30)  # straight: uniform speed
        fluid[:, 15] = 0.0  # a solid wall across
        self.assertIsNone(ch.field_channel(speed, fluid, "left", "right", 1.0))

    def test_no_corner_cutting(self):
        # two solid cells touching at corners block the diagonal step between them
        fluid = np.ones((3, 3))
        fluid[1, 0] = fluid[0, 1] = 0.0
        fluid[1, 2] = fluid[2, 1] = 0.0  # (j=2, i=2) is then reachable only diagonally, via blocked sides
        cost = np.ones((3, 3))
        src = np.zeros((3, 3), bool)
        src[0, 0] = True
        dst = np.zeros((3, 3), bool)
        dst[2, 2] = True
        path, total = ch.min_cost_path(cost, fluid >= 0.5, src, dst)
        self.assertIsNone(path)
        fluid[1, 0] = fluid[1, 2] = 1.0  # one side of each diagonal step open: allowed
        path, total = ch.min_cost_path(cost, fluid >= 0.5, src, dst)
        self.assertEqual(path, [(0, 0), (1, 1), (2, 2)])
        self.assertAlmostEqual(total, 2 * np.sqrt(2), delta=1e-12)  # two diagonal steps of cost 1, summed


class ImageChannel(unittest.TestCase):
    def write_png(self, pore_top_down, solid_bright=True):
        img = np.where(pore_top_down, 0, 255) if solid_bright else np.where(pore_top_down, 255, 0)
        f = tempfile.NamedTemporaryFile(suffix=".png", delete=False)
        f.close()
        self.addCleanup(os.unlink, f.name)
        Image.fromarray(img.astype(np.uint8)).save(f.name)
        return f.name

    def corridor_image(self):
        """Image rows top-down: a wide corridor (cols 10-19) in the top half and (cols 40-49) in the
        bottom half, joined by a wide passage; a narrow straight corridor (cols 70-71) top to
        bottom, which the widest path must not take."""
        h, w = 120, 80
        pore = np.zeros((h, w), bool)
        pore[0:60, 10:20] = True
        pore[55:65, 10:50] = True
        pore[60:120, 40:50] = True
        pore[:, 70:72] = True
        return pore

    def test_widest_path_and_orientation(self):
        pore = self.corridor_image()
        for bright in (True, False):
            path = self.write_png(pore, solid_bright=bright)
            read = io.read_pore_image(path, solid_is_dark=not bright)
            np.testing.assert_array_equal(read, pore)
            pixel = 1e-4
            c = ch.image_channel(read[::-1], pixel, "top", "bottom")
            x = c["points_m"][:, 0] / pixel
            y = c["points_m"][:, 1] / pixel
            top = y > 70   # image rows 0-49: the top corridor
            bottom = y < 50
            self.assertTrue(np.all((x[top] > 10) & (x[top] < 20)), x[top])
            self.assertTrue(np.all((x[bottom] > 40) & (x[bottom] < 50)), x[bottom])
            # the middle of the corridors: 4.5 px from their walls... within a pixel of the centre line
            self.assertLessEqual(np.max(np.abs(x[y > 80] - 15.0)), 1.0)
            self.assertLessEqual(np.max(np.abs(x[y < 40] - 45.0)), 1.0)
            self.assertAlmostEqual(c["narrowest_half_width_m"] / pixel, 5.0, delta=1e-9)

    def test_walls_count_as_solid(self):
        # an open image: with walls on the left and right the path keeps to the middle
        pore = np.ones((50, 21), bool)
        c = ch.image_channel(pore, 1.0, "top", "bottom", walls=("left", "right"))
        self.assertTrue(np.all(np.abs(c["points_m"][:, 0] - 10.5) <= 1e-12))
        d = ch.pore_distance(pore, walls=("left", "right"))
        # Euclidean distances in cells, square roots of whole numbers: exact but for rounding
        self.assertAlmostEqual(d[0, 0], 1.0, delta=1e-12)
        self.assertAlmostEqual(d[0, 10], 11.0, delta=1e-12)


class Compare(unittest.TestCase):
    def test_parallel_lines(self):
        a = np.array([[0.0, 0.0], [0.0, 1.0]])
        b = a + [0.003, 0.0]
        r = ch.compare(a, b, 1e-4, within=0.0031)
        self.assertAlmostEqual(r["mean_distance_m"], 0.003, delta=1e-12)
        self.assertAlmostEqual(r["hausdorff_m"], 0.003, delta=1e-12)
        # shares of the resampled points (counts over counts): all or none of them
        self.assertAlmostEqual(r["fraction_within"], 1.0, delta=1e-15)
        self.assertAlmostEqual(ch.compare(a, b, 1e-4, within=0.0029)["fraction_within"], 0.0, delta=1e-15)

    def test_a_detour(self):
        # b leaves a for a third of its length, 0.1 to the side
        a = np.array([[0.0, 0.0], [0.0, 3.0]])
        b = np.array([[0.0, 0.0], [0.0, 1.0], [0.1, 1.0], [0.1, 2.0], [0.0, 2.0], [0.0, 3.0]])
        r = ch.compare(a, b, 1e-3, within=0.05)
        # from a point (0, y) of a with 1 < y < 2 the nearest point of b is min(y - 1, 2 - y, 0.1)
        # away: a's share within 0.05 is (2 + 2 x 0.05) / 3, its mean distance (0.01 + 0.08) / 3
        self.assertAlmostEqual(r["hausdorff_m"], 0.1, delta=1e-9)
        self.assertAlmostEqual(r["fraction_within"], 2.1 / 3.0, delta=2e-3)
        self.assertAlmostEqual(r["mean_field_to_image_m"], 0.09 / 3.0, delta=2e-4)


if __name__ == "__main__":
    unittest.main()
