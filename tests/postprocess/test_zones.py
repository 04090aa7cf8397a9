"""Flow zones on a field built with known fractions, and pore throats of synthetic packings."""
import math
import unittest

import numpy as np

from lbdem_post import zones as zm
from synthetic import disk, fields


class Zones(unittest.TestCase):
    def field(self):
        # 8 x 8 cells, max speed 1: 32 cells at 0.01 (stagnant), 16 at 0.3 (transition), 8 at 0.8
        # and 8 at 1.0 with fluid fraction 1/2 (flow), and solid cells that must not count.
        speed = np.zeros((8, 8))
        fluid = np.ones((8, 8))
        speed[0:4, :] = 0.01
        speed[4:6, :] = 0.3
        speed[6, :] = 0.8
        speed[7, :] = 1.0
        fluid[7, :] = 0.5
        speed[6, 0:2] = 7.0  # solid cells, fast but without fluid
        fluid[6, 0:2] = 0.0
        return speed, fluid

    def test_fractions_of_max(self):
        speed, fluid = self.field()
        lo, hi, ref = zm.thresholds(speed, fluid, 0.05, 0.5, "max")
        self.assertEqual(ref, 1.0)  # the maximum: one cell's speed, copied
        # the thresholds are products A x ref, the shares sums of weights over their total: to rounding
        np.testing.assert_allclose((lo, hi), (0.05, 0.5), rtol=1e-15, atol=0)
        fr, labels = zm.zone_fractions(speed, fluid, lo, hi, dx=0.5)
        total = 32 + 16 + 6 + 4  # fluid area in cells
        self.assertAlmostEqual(fr["stagnant"]["fraction"], 32 / total, delta=1e-15)
        self.assertAlmostEqual(fr["transition"]["fraction"], 16 / total, delta=1e-15)
        self.assertAlmostEqual(fr["flow"]["fraction"], 10 / total, delta=1e-15)
        self.assertAlmostEqual(fr["flow"]["area_m2"], 10 * 0.25, delta=1e-15)
        self.assertAlmostEqual(sum(v["fraction"] for v in fr.values()), 1.0, delta=1e-15)
        self.assertEqual(labels[0, 0], 0)
        self.assertEqual(labels[4, 0], 1)
        self.assertEqual(labels[7, 0], 2)

    def test_fractions_of_mean_and_edges(self):
        speed, fluid = self.field()
        mean = (32 * 0.01 + 16 * 0.3 + 6 * 0.8 + 4 * 1.0) / 58
        lo, hi, ref = zm.thresholds(speed, fluid, 1.0, 2.0, "mean")
        self.assertAlmostEqual(ref, mean, delta=1e-15)
        fr, _ = zm.zone_fractions(speed, fluid, lo, hi)
        # 0.3 >= mean = 0.254: transition; 0.8 and 1.0 >= 2 mean: flow
        # shares: sums of weights over their total, to rounding
        self.assertAlmostEqual(fr["stagnant"]["fraction"], 32 / 58, delta=1e-15)
        self.assertAlmostEqual(fr["transition"]["fraction"], 16 / 58, delta=1e-15)
        # a speed equal to a threshold belongs to the zone above it
        fr, _ = zm.zone_fractions(speed, fluid, 0.3, 0.8)
        self.assertAlmostEqual(fr["transition"]["fraction"], 16 / 58, delta=1e-15)
        self.assertAlmostEqual(fr["flow"]["fraction"], 10 / 58, delta=1e-15)
        with self.assertRaises(ValueError):
            zm.thresholds(speed, fluid, 0.6, 0.5)


class Throats(unittest.TestCase):
    def test_pair_gap_centre_and_speed(self):
        # speed linear in x and y: the bilinear interpolation between cell centres is exact
        dx = 1e-3
        ny, nx = 40, 60
        jj, ii = np.mgrid[0:ny, 0:nx]
        x, y = (ii + 0.5) * dx, (jj + 0.5) * dx
        f = fields(2.0 * x + 3.0 * y, dx=dx)
        # two disks 16 mm apart along a 3-4-5 direction, hydraulic radii 5 and 3 mm: gap 8 mm
        a = disk(1, 0.015, 0.010, 0.006, 0.005)
        b = disk(2, 0.015 + 0.0096, 0.010 + 0.0128, 0.004, 0.003)
        t = zm.throats([a, b], f)
        self.assertEqual(len(t), 1)
        t = t[0]
        self.assertEqual(t["particles"], [1, 2])
        self.assertAlmostEqual(t["gap_m"], 0.008, delta=1e-15)
        self.assertAlmostEqual(t["contact_gap_m"], 0.006, delta=1e-15)
        # centre: 5 + 4 = 9 mm from a's centre along (0.6, 0.8)
        cx, cy = 0.015 + 0.6 * 0.009, 0.010 + 0.8 * 0.009
        self.assertAlmostEqual(t["centre_m"][0], cx, delta=1e-15)
        self.assertAlmostEqual(t["centre_m"][1], cy, delta=1e-15)
        self.assertAlmostEqual(t["speed_m_per_s"], 2 * cx + 3 * cy, delta=1e-12)
        # the speed grows along the gap (direction (0.6, 0.8)): its peak at the far end, +1/2
        self.assertAlmostEqual(t["peak_offset_from_centre"], 0.5, delta=1e-12)

    def test_delaunay_neighbours_blocked_and_closed_pairs(self):
        dx = 1e-3
        f = fields(np.ones((50, 50)), dx=dx)
        # a row of three disks on a line (no triangulation: all pairs tried); the outer pair's
        # gap circle holds the middle disk, so only the two neighbour gaps are throats
        row = [disk(1, 0.010, 0.025, 0.004), disk(2, 0.025, 0.025, 0.004), disk(3, 0.040, 0.025, 0.004)]
        t = zm.throats(row, f)
        self.assertEqual(sorted(tuple(x["particles"]) for x in t), [(1, 2), (2, 3)])
        self.assertTrue(all(abs(x["gap_m"] - 0.007) < 1e-15 for x in t))
        # overlapping hydraulic disks: a closed throat, no speed
        t = zm.throats([disk(1, 0.020, 0.025, 0.004), disk(2, 0.027, 0.025, 0.004)], f)
        self.assertEqual(len(t), 1)
        self.assertFalse(t[0]["open"])
        self.assertAlmostEqual(t[0]["gap_m"], -0.001, delta=1e-15)
        self.assertIsNone(t[0]["speed_m_per_s"])
        # a square of four disks: Delaunay gives 4 sides and one diagonal; the diagonal's gap
        # circle (radius (sqrt(2) 10 - 6) / 2 mm) touches the other two disks: no constriction
        sq = [disk(k + 1, 0.020 + 0.010 * (k % 2), 0.020 + 0.010 * (k // 2), 0.003) for k in range(4)]
        t = zm.throats(sq, f)
        self.assertEqual(len(t), 4)
        self.assertTrue(all(abs(x["gap_m"] - 0.004) < 1e-15 for x in t))
        # a rhombus (diagonals 14 and 12 mm): the short diagonal is a (weak) throat, as the gap's
        # midpoint (3 mm from C and D) is nearer to them than to A and B (4 mm)
        rh = [disk(1, 0.025, 0.018, 0.003), disk(2, 0.025, 0.032, 0.003), disk(3, 0.019, 0.025, 0.003),
              disk(4, 0.031, 0.025, 0.003)]
        t = zm.throats(rh, f)
        self.assertEqual(len(t), 5)
        self.assertIn((3, 4), [tuple(x["particles"]) for x in t])
        self.assertNotIn((1, 2), [tuple(x["particles"]) for x in t])

    def test_wall_gaps(self):
        dx = 1e-3
        f = fields(np.ones((30, 40)), dx=dx)  # 40 mm x 30 mm
        t = zm.throats([disk(7, 0.006, 0.015, 0.005, 0.004)], f, walls=("left", "right"))
        by_side = {x["particles"][1]: x for x in t}
        self.assertAlmostEqual(by_side["left"]["gap_m"], 0.002, delta=1e-15)
        self.assertAlmostEqual(by_side["left"]["contact_gap_m"], 0.001, delta=1e-15)
        self.assertAlmostEqual(by_side["left"]["centre_m"][0], 0.001, delta=1e-15)
        self.assertAlmostEqual(by_side["right"]["gap_m"], 0.030, delta=1e-15)
        self.assertAlmostEqual(by_side["right"]["centre_m"][0], 0.025, delta=1e-15)
        self.assertAlmostEqual(by_side["right"]["speed_m_per_s"], 1.0, delta=1e-15)
        self.assertTrue(math.isclose(by_side["right"]["centre_m"][1], 0.015))


if __name__ == "__main__":
    unittest.main()
