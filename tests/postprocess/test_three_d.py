"""The 3D pieces of postprocess/lbdem_post on synthetic fields [nz][ny][nx] whose answers follow
from their construction: the pore-volume weighting, the bed's layers, zone shares, trilinear
interpolation, the channel along D3Q19's links, sphere throats and the longitudinal section."""
import math
import unittest

import numpy as np

from lbdem_post import channel as chan
from lbdem_post import distribution as dm
from lbdem_post import geometry
from lbdem_post import zones as zm

import synthetic


class PoreVolumeDistribution(unittest.TestCase):
    def test_known_mode_max_and_shares(self):
        # 4 x 3 x 2 nodes (nz, ny, nx), 10 bins up to 1.0: fluid fractions 1 and 1/2 as placed, a
        # solid node (fluid fraction 0) at speed 9 that must neither count nor set the maximum.
        speed = np.full((4, 3, 2), 0.35)
        fluid = np.ones((4, 3, 2))
        speed[3] = 0.75          # the top layer: 6 nodes
        fluid[3, 0, :] = 0.5     # two of them half covered: 5 of pore volume at 0.75
        speed[0, 0, 0] = 1.0     # the fastest node, in the last bin
        speed[0, 0, 1], fluid[0, 0, 1] = 9.0, 0.0
        d = dm.distribution(speed, fluid, bins=10)
        total = 18 - 1 + 5  # 3 layers of 6 less the solid node, plus the top layer's 5
        self.assertEqual(d["max"], 1.0)
        self.assertAlmostEqual(d["fluid_cells"], total, delta=1e-12)
        self.assertEqual(d["mode_bin"], 3)
        self.assertAlmostEqual(d["mode"], 0.35, delta=1e-15)
        self.assertAlmostEqual(d["percent"][3], 100 * 16 / total, delta=1e-12)
        self.assertAlmostEqual(d["percent"][7], 100 * 5 / total, delta=1e-12)
        self.assertAlmostEqual(d["percent"][9], 100 * 1 / total, delta=1e-12)
        self.assertAlmostEqual(d["percent"].sum(), 100.0, delta=1e-12)

    def test_bed_layers_along_z(self):
        # the bed: layers whose centre (k + 1/2) dx lies below the top of the highest sphere (z + r)
        dx = 1e-3
        spheres = [synthetic.sphere(1, 2e-3, 2e-3, 3e-3, 1.2e-3), synthetic.sphere(2, 2e-3, 2e-3, 1e-3, 0.9e-3)]
        lo, hi, _ = dm.bed_band(spheres, 10 * dx, vertical="z")
        self.assertEqual(lo, 0.0)
        self.assertAlmostEqual(hi, 3e-3 + 1.2e-3, delta=1e-18)  # z + r of the upper sphere, computed again here
        w = dm.band_weights(10, dx, lo, hi, ndim=3)
        self.assertEqual(w.shape, (10, 1, 1))
        np.testing.assert_array_equal(w[:, 0, 0], [1, 1, 1, 1, 0, 0, 0, 0, 0, 0])  # centres 0.5..3.5 mm
        speed = np.where((np.arange(10) < 4)[:, None, None], 0.2, 0.8) * np.ones((10, 3, 3))
        d = dm.distribution(speed, np.ones_like(speed) * w, bins=4)
        self.assertEqual(d["max"], 0.2)  # the clear layers above the bed left out
        self.assertAlmostEqual(d["fluid_cells"], 36.0, delta=1e-12)


class ZonesAsVolumeShares(unittest.TestCase):
    def test_shares_and_volumes(self):
        dx = 2e-3
        speed = np.zeros((5, 4, 4))
        speed[0] = 0.01   # stagnant (below 0.05 x max)
        speed[1:4] = 0.3  # transition
        speed[4] = 1.0    # flow
        fluid = np.ones_like(speed)
        fluid[1, :, 0] = 0.25
        lo, hi, ref = zm.thresholds(speed, fluid)
        self.assertEqual(ref, 1.0)  # the maximum: one node's speed, copied
        np.testing.assert_allclose((lo, hi), (0.05, 0.5), rtol=1e-15, atol=0)  # A x ref, B x ref
        z, labels = zm.zone_fractions(speed, fluid, lo, hi, dx)
        total = 80 - 4 * 0.75
        expect = {"stagnant": 16, "transition": 48 - 3, "flow": 16}
        for name, v in expect.items():
            self.assertAlmostEqual(z[name]["fraction"], v / total, delta=1e-15)
            self.assertAlmostEqual(z[name]["volume_m3"], v * dx ** 3, delta=1e-22)
            self.assertNotIn("area_m2", z[name])
        self.assertAlmostEqual(sum(v["fraction"] for v in z.values()), 1.0, delta=1e-15)
        self.assertEqual(labels.shape, speed.shape)


class Trilinear(unittest.TestCase):
    def test_linear_field_exactly_and_clamped(self):
        kk, jj, ii = np.mgrid[0:4, 0:5, 0:6]
        f = synthetic.fields3d(1.0 + 2.0 * ii + 10.0 * jj + 100.0 * kk, dx=0.5)
        # node (i, j, k) centred at ((i + 1/2) dx, (j + 1/2) dx, (k + 1/2) dx); trilinear is exact on
        # a linear field
        self.assertAlmostEqual(f.speed_at(0.25, 0.25, 0.25), 1.0, delta=1e-12)
        self.assertAlmostEqual(f.speed_at(0.6, 1.1, 0.9), 1.0 + 2 * 0.7 + 10 * 1.7 + 100 * 1.3, delta=1e-12)
        self.assertAlmostEqual(f.speed_at(-1.0, 0.0, 10.0), 1.0 + 300.0, delta=1e-12)  # clamped
        x = np.array([0.3, 1.6])  # node coordinates 0.1 and 2.7: inside the grid along every axis
        np.testing.assert_allclose(f.speed_at(x, x, x), 1 + 112 * (x / 0.5 - 0.5), atol=1e-12)


class Channel3D(unittest.TestCase):
    def test_links_are_those_of_d3q19(self):
        links = chan._half_links(3)
        self.assertEqual(len(links), 9)  # 18 neighbours, one of each pair (c, -c)
        full = set(links) | {tuple(-v for v in c) for c in links}
        self.assertEqual(len(full), 18)
        self.assertEqual(sorted(sum(v * v for v in c) for c in full), [1] * 6 + [2] * 12)
        self.assertEqual(len(chan._half_links(2)), 4)  # D2Q9: the 8 neighbours

    def test_fast_lane_is_the_channel(self):
        # slow everywhere, one straight fast lane along z at (i, j) = (3, 1): the least travel time
        # from the front (z = depth) to the back (z = 0) is that lane, of length (nz - 1) dx
        nz, ny, nx, dx = 12, 4, 6, 1e-3
        speed = np.full((nz, ny, nx), 1e-4)
        speed[:, 1, 3] = 1e-3
        c = chan.field_channel(speed, np.ones_like(speed), "front", "back", dx)
        self.assertEqual(c["cells"], [(k, 1, 3) for k in range(nz - 1, -1, -1)])
        np.testing.assert_allclose(c["points_m"][0], [3.5e-3, 1.5e-3, (nz - 0.5) * dx], rtol=0, atol=1e-18)
        self.assertAlmostEqual(c["length_m"], (nz - 1) * dx, delta=1e-15)
        self.assertAlmostEqual(c["travel_time_s"], (nz - 1) * dx / (1e-3 + c["eps_m_per_s"]), delta=1e-9)

    def test_detour_uses_edge_diagonals_and_no_corner_cutting(self):
        # a wall across the column at k = 5 with one hole at (j, i) = (1, 1); passable elsewhere,
        # uniform speed: the path from z = depth to z = 0 must pass the hole
        nz, ny, nx = 10, 3, 3
        speed = np.ones((nz, ny, nx))
        fluid = np.ones_like(speed)
        fluid[5] = 0.0
        fluid[5, 1, 1] = 1.0
        c = chan.field_channel(speed, fluid, "front", "back", 1.0)
        self.assertIn((5, 1, 1), c["cells"])
        steps = np.diff(np.array(c["cells"]), axis=0)
        self.assertTrue(np.all(np.sum(steps != 0, axis=1) <= 2))  # faces and edges only, no corners

    def test_pore_distance_pads_walls_in_3d(self):
        pore = np.ones((3, 5, 7), bool)
        d = chan.pore_distance(pore, walls=("left", "right", "bottom", "top"))
        # Euclidean distances in nodes (square roots of whole numbers), to rounding
        self.assertAlmostEqual(d[1, 2, 3], 3.0, delta=1e-12)  # 3 nodes to the solid outside x (4 and 4) and y (3)
        self.assertAlmostEqual(d[1, 0, 3], 1.0, delta=1e-12)
        self.assertEqual(chan.side_cells((3, 5, 7), "front").sum(), 35)
        self.assertTrue(chan.side_cells((3, 5, 7), "back")[0].all())
        self.assertTrue(chan.side_cells((3, 5, 7), "top")[:, -1, :].all())


class SphereThroats(unittest.TestCase):
    def field(self):
        kk, jj, ii = np.mgrid[0:20, 0:10, 0:10]
        return synthetic.fields3d(1.0 + ii + 2.0 * jj + 3.0 * kk, dx=1e-3)  # linear: interpolation exact

    def test_gap_along_the_line_of_centres(self):
        f = self.field()
        a = synthetic.sphere(1, 5e-3, 5e-3, 4e-3, 2e-3, 1.6e-3)
        b = synthetic.sphere(2, 6e-3, 4e-3, 10e-3, 2e-3, 1.6e-3)
        t = zm.throats([a, b], f)
        self.assertEqual(len(t), 1)
        d = math.sqrt(1e-6 + 1e-6 + 36e-6)
        self.assertAlmostEqual(t[0]["gap_m"], d - 3.2e-3, delta=1e-15)
        self.assertAlmostEqual(t[0]["contact_gap_m"], d - 4e-3, delta=1e-15)
        u = np.array([1e-3, -1e-3, 6e-3]) / d
        centre = np.array([5e-3, 5e-3, 4e-3]) + u * (1.6e-3 + 0.5 * (d - 3.2e-3))
        np.testing.assert_allclose(t[0]["centre_m"], centre, rtol=0, atol=1e-15)
        expect = 1.0 + (centre[0] / 1e-3 - 0.5) + 2 * (centre[1] / 1e-3 - 0.5) + 3 * (centre[2] / 1e-3 - 0.5)
        self.assertAlmostEqual(t[0]["speed_m_per_s"], expect, delta=1e-9)

    def test_a_third_sphere_in_the_gap_closes_the_throat(self):
        f = self.field()
        a = synthetic.sphere(1, 5e-3, 5e-3, 3e-3, 1e-3)
        b = synthetic.sphere(2, 5e-3, 5e-3, 15e-3, 1e-3)
        c = synthetic.sphere(3, 5.5e-3, 5e-3, 9e-3, 1e-3)  # inside the sphere on a-b's gap
        t = zm.throats([a, b, c], f)
        pairs = {tuple(x["particles"]) for x in t}
        self.assertNotIn((1, 2), pairs)
        self.assertEqual(pairs, {(1, 3), (2, 3)})

    def test_delaunay_edges_of_a_tetrahedron_and_cylinder_wall(self):
        f = self.field()
        pts = [(3e-3, 3e-3, 3e-3), (7e-3, 3e-3, 3e-3), (5e-3, 7e-3, 3e-3), (5e-3, 5e-3, 8e-3)]
        spheres = [synthetic.sphere(k + 1, *p, 0.5e-3) for k, p in enumerate(pts)]
        self.assertEqual(zm._pairs(np.array(pts)), {(a, b) for a in range(4) for b in range(a + 1, 4)})
        t = zm.throats(spheres, f, cylinder=(5e-3, 5e-3, 4.5e-3))
        walls = [x for x in t if x["kind"] == "wall"]
        self.assertEqual(len(walls), 4)
        w = next(x for x in walls if x["particles"][0] == 1)
        rho = math.hypot(2e-3, 2e-3)
        self.assertAlmostEqual(w["gap_m"], 4.5e-3 - rho - 0.5e-3, delta=1e-15)
        out = (4.5e-3 - 0.5 * (4.5e-3 - rho - 0.5e-3)) / rho  # the gap's midpoint, along the radius
        np.testing.assert_allclose(w["centre_m"][:2], [5e-3 - 2e-3 * out, 5e-3 - 2e-3 * out], atol=1e-15)
        self.assertAlmostEqual(w["centre_m"][2], 3e-3, delta=1e-18)  # the sphere's z plus the radial step's 0
        on_axis = next(x for x in walls if x["particles"][0] == 4)
        self.assertAlmostEqual(on_axis["gap_m"], 4.5e-3 - 0.5e-3, delta=1e-15)  # on the axis: any radius


class LongitudinalSection(unittest.TestCase):
    def test_layer_nearest_the_axis_and_cut_spheres(self):
        nz, ny, nx, dx = 8, 6, 5, 1e-3
        kk, jj, ii = np.mgrid[0:nz, 0:ny, 0:nx]
        vel = np.stack([ii * 1.0, jj * 10.0, kk * 100.0], axis=-1)
        f = synthetic.fields3d(1.0 * ii + 10.0 * jj + 100.0 * kk, dx=dx, velocity=vel)
        s = synthetic.sphere(7, 2e-3, 3.2e-3, 4e-3, 1e-3, 0.8e-3)
        far = synthetic.sphere(8, 2e-3, 0.5e-3, 4e-3, 1e-3)  # misses the plane y = 3.5 mm
        sec = geometry.section_at(f, [s, far], 3.0e-3)
        self.assertEqual(sec.layer, 3)
        self.assertAlmostEqual(sec.y, 3.5e-3, delta=1e-18)  # the layer's centre (j + 1/2) dx
        self.assertEqual(sec.fields.axes, ("x", "z"))
        self.assertEqual(sec.fields.speed.shape, (nz, nx))
        np.testing.assert_array_equal(sec.fields.speed, f.speed[:, 3, :])
        np.testing.assert_array_equal(sec.fields.velocity[..., 0], vel[:, 3, :, 0])  # u_x
        np.testing.assert_array_equal(sec.fields.velocity[..., 1], vel[:, 3, :, 2])  # u_z
        self.assertEqual([p.id for p in sec.particles], [7])
        disk = sec.particles[0]
        self.assertEqual((disk.x, disk.y), (2e-3, 4e-3))  # (x, z)
        self.assertAlmostEqual(disk.radius, math.sqrt(1e-6 - 0.3e-3 ** 2), delta=1e-18)
        self.assertAlmostEqual(disk.hydraulic_radius, math.sqrt(0.64e-6 - 0.3e-3 ** 2), delta=1e-18)
        # a plane past the hydraulic sphere but inside the contact sphere: layer 4, 0.9 mm from the centre
        sec = geometry.section_at(f, [synthetic.sphere(9, 2e-3, 3.6e-3, 4e-3, 1e-3, 0.8e-3)], 4.1e-3)
        self.assertEqual(sec.layer, 4)
        self.assertEqual(sec.particles[0].hydraulic_radius, 0.0)
        self.assertGreater(sec.particles[0].radius, 0.0)


class ThroatPlane(unittest.TestCase):
    """velocity_zoom.png's plane (geometry.Space.section_of_throat): the vertical plane through the
    throat's line, which cuts both its spheres through their centres (the x-z plane through the
    throat's centre can miss both: two spheres side by side along y)."""

    NZ, NY, NX, DX = 10, 12, 12, 1e-3

    def run_of(self, spheres):
        kk, jj, ii = np.mgrid[0:self.NZ, 0:self.NY, 0:self.NX]
        x, y, z = ((a + 0.5) * self.DX for a in (ii, jj, kk))
        # linear fields (trilinear interpolation is exact on them between the node centres)
        vel = np.stack([1.0 * x + 2.0 * y, 3.0 * y - z, 5.0 * z + x], axis=-1)
        f = synthetic.fields3d(1.0 + 10.0 * x + 20.0 * y + 30.0 * z, dx=self.DX, velocity=vel)
        from lbdem_post import io
        return io.Run(path="r", summary={}, fields=f, particles=list(spheres))

    def plane_of(self, spheres):
        run = self.run_of(spheres)
        th = [t for t in zm.throats(run.particles, run.fields) if t["kind"] == "particles"]
        self.assertEqual(len(th), 1)
        sec, centre = geometry.of(run).section_of_throat(th[0])
        return run, th[0], sec, centre

    def assert_cut_through_centres(self, sec, spheres, e):
        cut = {p.id: p for p in sec.particles}
        origin = sec.origin
        for q in spheres:
            self.assertIn(q.id, cut, f"the plane misses sphere {q.id}")
            self.assertAlmostEqual(cut[q.id].hydraulic_radius, q.hydraulic_radius, delta=1e-12 * q.hydraulic_radius)
            self.assertAlmostEqual(cut[q.id].radius, q.radius, delta=1e-12 * q.radius)
            # where the sphere's centre lies in the plane's (s, z)
            self.assertAlmostEqual(cut[q.id].x, float((np.array([q.x, q.y]) - origin) @ e), delta=1e-15)
            self.assertEqual(cut[q.id].y, q.z)

    def test_spheres_side_by_side_along_y(self):
        a = synthetic.sphere(1, 6e-3, 2.5e-3, 5e-3, 2e-3, 1.6e-3)
        b = synthetic.sphere(2, 6e-3, 9.5e-3, 5e-3, 2e-3, 1.6e-3)
        run, th, sec, centre = self.plane_of([a, b])
        # the gap's midpoint a + u (r_a + gap / 2), computed: to rounding
        np.testing.assert_allclose(th["centre_m"], [6e-3, 6e-3, 5e-3], rtol=0, atol=1e-18)
        # the x-z plane through the throat's centre (node layer j = 6, y = 6.5 mm) cuts neither sphere
        self.assertEqual(geometry.of(run).section_through(th["centre_m"]).particles, [])
        # the chosen plane: the y-z plane x = 6 mm, s = y
        np.testing.assert_array_equal(sec.direction, [0.0, 1.0])
        self.assertEqual(sec.fields.axes, ("y", "z"))
        self.assertIn("the y-z plane x = 0.006 m, through the centres of spheres 1 and 2", sec.note)
        self.assert_cut_through_centres(sec, [a, b], np.array([0.0, 1.0]))
        self.assertAlmostEqual(centre[0], 6e-3, delta=1e-15)
        self.assertAlmostEqual(centre[1], 5e-3, delta=1e-18)  # the throat's z
        # the picture draws both spheres' great circles (solid: the hydraulic radius) about the throat
        import tempfile
        from matplotlib.patches import Circle
        from lbdem_post import plots
        with tempfile.TemporaryDirectory() as t:
            pic = plots.zoom_vectors(sec.fields, sec.particles, centre, 5e-3, t + "/zoom.png")
        circles = sorted((round(c.center[0], 12), round(c.center[1], 12), round(c.radius, 12))
                         for c in pic.figure.axes[0].patches if isinstance(c, Circle) and c.get_linestyle() == "solid")
        self.assertEqual(circles, [(2.5e-3, 5e-3, 1.6e-3), (9.5e-3, 5e-3, 1.6e-3)])
        # samples at the node centres along y and z, the x = 6 mm face between nodes 5 and 6: the
        # fields there are the linear ones (exact), the velocity shown (u_y, u_z)
        self.assertEqual(sec.fields.speed.shape, (self.NZ, self.NY))
        y = (np.arange(self.NY) + 0.5) * self.DX
        z = ((np.arange(self.NZ) + 0.5) * self.DX)[:, None]
        np.testing.assert_allclose(sec.fields.speed, 1.0 + 10.0 * 6e-3 + 20.0 * y + 30.0 * z, rtol=1e-13)
        np.testing.assert_allclose(sec.fields.velocity[..., 0], 3.0 * y - z, rtol=0, atol=1e-15)
        np.testing.assert_allclose(sec.fields.velocity[..., 1], np.broadcast_to(5.0 * z + 6e-3, (self.NZ, self.NY)), rtol=1e-13)

    def test_diagonal_and_vertical_lines(self):
        # centres apart along (1, 1, 1) / sqrt(3): the vertical plane along (1, 1) / sqrt(2) in x-y
        a = synthetic.sphere(1, 3.5e-3, 3.5e-3, 3e-3, 1.5e-3, 1.2e-3)
        b = synthetic.sphere(2, 8.5e-3, 8.5e-3, 7e-3, 1.5e-3, 1.2e-3)
        run, th, sec, centre = self.plane_of([b, a])
        e = np.array([1.0, 1.0]) / math.sqrt(2.0)
        np.testing.assert_allclose(sec.direction, e, rtol=0, atol=1e-15)
        self.assert_cut_through_centres(sec, [a, b], sec.direction)
        self.assertEqual(sec.fields.axes, ("s along (0.707, 0.707) in x-y", "z"))
        # the throat's centre lies in the plane, on the line of centres
        self.assertAlmostEqual(centre[0], float((np.array(th["centre_m"][:2]) - sec.origin) @ sec.direction),
                               delta=1e-15)
        self.assertAlmostEqual(centre[1], th["centre_m"][2], delta=1e-18)
        # the shown velocity is (u . e, u_z) at the samples
        k, i = 4, 5
        s_i = (i + 0.5) * self.DX
        x, y = sec.origin + s_i * sec.direction
        zk = (k + 0.5) * self.DX
        self.assertAlmostEqual(sec.fields.velocity[k, i, 0], ((x + 2 * y) * e[0] + (3 * y - zk) * e[1]), delta=1e-14)
        self.assertAlmostEqual(sec.fields.velocity[k, i, 1], 5 * zk + x, delta=1e-14)
        # one sphere above the other: a vertical line, the x-z plane through both centres
        a = synthetic.sphere(1, 5.2e-3, 6.3e-3, 2.5e-3, 1.5e-3, 1.2e-3)
        b = synthetic.sphere(2, 5.2e-3, 6.3e-3, 7.5e-3, 1.5e-3, 1.2e-3)
        run, th, sec, centre = self.plane_of([a, b])
        np.testing.assert_array_equal(sec.direction, [1.0, 0.0])
        self.assertEqual(sec.fields.axes, ("x", "z"))
        self.assert_cut_through_centres(sec, [a, b], np.array([1.0, 0.0]))
        self.assertAlmostEqual(centre[0], 5.2e-3, delta=1e-15)

    def test_wall_throat_cuts_its_sphere_through_the_centre(self):
        # a sphere's gap to the cylinder's wall: the plane through the axis and the sphere's centre
        a = synthetic.sphere(1, 8e-3, 9e-3, 5e-3, 1.5e-3, 1.2e-3)
        run = self.run_of([a])
        th = zm.throats(run.particles, run.fields, cylinder=(6e-3, 6e-3, 5.9e-3))
        self.assertEqual([t["particles"] for t in th], [[1, "cylinder"]])
        sec, centre = geometry.of(run).section_of_throat(th[0])
        np.testing.assert_allclose(sec.direction, np.array([2.0, 3.0]) / math.sqrt(13.0), rtol=0, atol=1e-15)
        self.assert_cut_through_centres(sec, [a], sec.direction)
        self.assertIn("along the cylinder wall's normal", sec.note)


if __name__ == "__main__":
    unittest.main()
