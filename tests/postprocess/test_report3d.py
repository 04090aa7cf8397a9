"""postprocess/report on 3D run folders: a synthetic one whose numbers follow from its construction,
lbdem's own small 3D column (the fixture run_column3d_coarse), and bad 3D inputs.

Environment: LBDEM_POST_REPORT (the report executable), LBDEM_POST_RUN3D (a run folder of
cases/column3d.toml at dx = 2.4 mm on the bed of column3d_coarse_packing.csv). Each test works on
its own copy.
"""
import glob
import json
import math
import os
import re
import shutil
import tempfile
import unittest

import h5py
import numpy as np

import synthetic
from report_client import REPORT, copy_run, last_h5, load, read_distribution, report

RUN3D = os.environ.get("LBDEM_POST_RUN3D", "")

NAMES = ("speed_distribution.csv", "speed_distribution_bed.csv", "speed_distribution.json", "speed.png",
         "speed_distribution.png", "velocity_zoom.png", "channel.json", "channel.png", "zones.json", "zones.png",
         "throats.json", "report.md")


def check_files(test, d):
    for name in NAMES:
        path = os.path.join(d, name)
        test.assertTrue(os.path.isfile(path) and os.path.getsize(path) > 0, name)
        if name.endswith(".png"):
            with open(path, "rb") as f:
                test.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
    with open(os.path.join(d, "report.md")) as f:
        md = f.read()
    for link in re.findall(r"\]\(([^)]+)\)", md):
        test.assertTrue(os.path.isfile(os.path.join(d, link)), link)
    return md


# The synthetic run: 10 x 8 x 24 nodes (nx, ny, nz) of 1 mm; the column x = 0 solid, x = 1 half
# covered, the rest fluid: 68 nodes of pore volume per layer, 1632 in all. The bed (layers 0-11, below
# the top of the upper sphere at z = 12 mm) flows at 0.35 mm/s, the clear layers above at 0.75 mm/s;
# one bed node at 1 mm/s (the maximum), the half-covered nodes of layer 0 at 0.01 mm/s (stagnant),
# the solid nodes at 5 mm/s (weight 0: they must not count). With 10 bins of 0.1 mm/s: whole fluid
# 4 / 811 / 816 / 1 nodes of pore volume in bins 0 / 3 / 7 / 9 (mode 0.75 mm/s), the bed 4 / 811 / - / 1.
NX, NY, NZ, DX = 10, 8, 24, 1e-3
U_BED, U_CLEAR, U_MAX, U_STAGNANT = 0.35e-3, 0.75e-3, 1e-3, 1e-5
MAX_NODE = (6, 4, 5)  # (k, j, i)


def synthetic_run(folder, **kw):
    solid = np.zeros((NZ, NY, NX))
    solid[:, :, 0] = 1.0
    solid[:, :, 1] = 0.5
    speed = np.where((np.arange(NZ) < 12)[:, None, None], U_BED, U_CLEAR) * np.ones((NZ, NY, NX))
    speed[:, :, 0] = 5e-3
    speed[0, :, 1] = U_STAGNANT
    speed[MAX_NODE] = U_MAX
    spheres = [synthetic.sphere(1, 6e-3, 4e-3, 9e-3, 3e-3, 2.4e-3), synthetic.sphere(2, 6e-3, 4e-3, 3e-3, 2e-3, 1.6e-3)]
    return synthetic.write_run3d(folder, speed, solid, DX, spheres, **kw), speed


@unittest.skipUnless(REPORT, "LBDEM_POST_REPORT not set")
class SyntheticRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_report3d_")
        cls.dir, cls.speed = synthetic_run(os.path.join(cls.tmp, "run"))
        cls.result = report(cls.dir, "--bins", "10")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_files_and_dimension(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        md = check_files(self, self.dir)
        self.assertIn("| dimension | 3 (D3Q19)", md)
        self.assertIn("| lattice | 10 x 8 x 24, dx = 0.001 m |", md)
        self.assertIn("the x-z plane of the node layer j = 4", md)  # the box's middle, y = 4 mm
        # a box of 10 x 8 x 24 mm without the column's wall: not the paper's column
        self.assertIn("The comparison with the paper does not apply: this run is not the paper's column (a box "
                      "without the column's cylindrical wall", md)
        self.assertNotIn("lbdem / paper", md)

    def test_distribution_over_the_pore_volume(self):
        j = load(os.path.join(self.dir, "speed_distribution.json"))
        self.assertEqual(j["dimension"], 3)
        self.assertEqual(j["max_speed_m_per_s"], U_MAX)
        self.assertAlmostEqual(j["mode_speed_m_per_s"], U_CLEAR, delta=1e-18)
        self.assertAlmostEqual(j["pore_volume_m3"], 1632 * DX ** 3, delta=1e-21)
        mean = (4 * U_STAGNANT + 811 * U_BED + 816 * U_CLEAR + U_MAX) / 1632
        self.assertAlmostEqual(j["mean_speed_m_per_s"], mean, delta=1e-18)
        header, a = read_distribution(os.path.join(self.dir, "speed_distribution.csv"))
        self.assertEqual(header, ["bin_lower_m_per_s", "bin_upper_m_per_s", "percent_of_pore_volume"])
        expect = np.zeros(10)
        expect[[0, 3, 7, 9]] = np.array([4, 811, 816, 1]) * 100 / 1632
        np.testing.assert_allclose(a[:, 2], expect, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a[:, 1], np.arange(1, 11) * 1e-4, rtol=1e-15)
        # the bed: z from 0 to the top of the upper sphere, 9 + 3 mm
        bed = j["bed"]
        self.assertEqual(bed["band_m"][0], 0.0)
        self.assertAlmostEqual(bed["band_m"][1], 12e-3, delta=1e-18)  # 9 mm + 3 mm, a sum in floating point
        self.assertAlmostEqual(bed["pore_volume_m3"], 816 * DX ** 3, delta=1e-21)
        self.assertAlmostEqual(bed["share_of_the_pore_volume"], 0.5, delta=1e-15)
        self.assertAlmostEqual(bed["mode_speed_m_per_s"], U_BED, delta=1e-18)
        self.assertEqual(bed["max_speed_m_per_s"], U_MAX)
        _, b = read_distribution(os.path.join(self.dir, "speed_distribution_bed.csv"))
        expect = np.zeros(10)
        expect[[0, 3, 9]] = np.array([4, 811, 1]) * 100 / 816
        np.testing.assert_allclose(b[:, 2], expect, rtol=0, atol=1e-12)

    def test_zones_as_volume_shares(self):
        z = load(os.path.join(self.dir, "zones.json"))
        self.assertAlmostEqual(z["stagnant_below_m_per_s"], 0.05 * U_MAX, delta=1e-18)
        self.assertAlmostEqual(z["flow_from_m_per_s"], 0.5 * U_MAX, delta=1e-18)
        for name, n in (("stagnant", 4), ("transition", 811), ("flow", 817)):
            self.assertAlmostEqual(z["zones"][name]["fraction"], n / 1632, delta=1e-15, msg=name)
            self.assertAlmostEqual(z["zones"][name]["volume_m3"], n * DX ** 3, delta=1e-21, msg=name)
        self.assertAlmostEqual(sum(v["fraction"] for v in z["zones"].values()), 1.0, delta=1e-15)
        self.assertAlmostEqual(z["pore_volume_m3"], 1632 * DX ** 3, delta=1e-21)

    def test_channel_is_the_lane_through_the_fastest_node(self):
        # speeds are uniform per layer but for the fastest node: the least travel time from the front
        # (z = depth) to the back is the straight lane through it, at (i, j) = (5, 4)
        c = load(os.path.join(self.dir, "channel.json"))
        self.assertEqual((c["inlet"], c["outlet"]), ("front", "back"))
        p = np.array(c["field"]["points_m"])
        expect = np.array([[5.5e-3, 4.5e-3, (k + 0.5) * DX] for k in range(NZ - 1, -1, -1)])
        np.testing.assert_allclose(p, expect, rtol=0, atol=1e-15)
        self.assertAlmostEqual(c["field"]["length_m"], (NZ - 1) * DX, delta=1e-15)
        u = self.speed[::-1, 4, 5] + c["field"]["eps_m_per_s"]
        t = DX * 0.5 * (1 / u[1:] + 1 / u[:-1]).sum()
        self.assertAlmostEqual(c["field"]["travel_time_s"], t, delta=1e-9 * t)
        self.assertAlmostEqual(c["field"]["eps_m_per_s"], 1e-3 * U_MAX, delta=1e-21)
        # the pore-space channel: pore = solid_fraction < 1/2 (x >= 2 nodes), the walls solid: its
        # widest lanes are 4 nodes from the solid, at i = 5, 6 and j = 3, 4
        q = np.array(c["image"]["points_m"])
        self.assertAlmostEqual(c["image"]["narrowest_half_width_m"], 4 * DX, delta=1e-15)
        self.assertAlmostEqual(c["image"]["length_m"], (NZ - 1) * DX, delta=1e-15)
        self.assertTrue(np.all(np.isin(np.round(q[:, 0] / DX - 0.5), [5, 6])))
        self.assertTrue(np.all(np.isin(np.round(q[:, 1] / DX - 0.5), [3, 4])))

    def test_throats_between_spheres(self):
        t = load(os.path.join(self.dir, "throats.json"))
        self.assertEqual(t["walls"], ["left", "right", "bottom", "top"])
        pair = [x for x in t["throats"] if x["particles"] == [1, 2]]
        self.assertEqual(len(pair), 1)
        self.assertAlmostEqual(pair[0]["gap_m"], 6e-3 - 2.4e-3 - 1.6e-3, delta=1e-15)
        np.testing.assert_allclose(pair[0]["centre_m"], [6e-3, 4e-3, 3e-3 + 1.6e-3 + 1e-3], rtol=0, atol=1e-15)
        right = [x for x in t["throats"] if x["particles"] == [1, "right"]]
        self.assertAlmostEqual(right[0]["gap_m"], 10e-3 - 6e-3 - 2.4e-3, delta=1e-15)
        m = t["max_speed_cell"]
        np.testing.assert_allclose(m["position_m"], [5.5e-3, 4.5e-3, 6.5e-3], rtol=0, atol=1e-15)
        self.assertEqual(m["speed_m_per_s"], U_MAX)


@unittest.skipUnless(REPORT, "LBDEM_POST_REPORT not set")
class BadInputs3D(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_report3d_bad_")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        self.dir, _ = synthetic_run(os.path.join(self.tmp, "run"))

    def refused(self, pattern, *args):
        r = report(*args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertRegex(lines[0], pattern)

    def edit_summary(self, change):
        path = os.path.join(self.dir, "summary.json")
        s = load(path)
        change(s)
        with open(path, "w") as f:
            json.dump(s, f)

    def test_lattice_and_particles(self):
        self.edit_summary(lambda s: s["lattice"].update(nz=25))
        self.refused(r"fields_00000010\.h5: lattice 10 x 8 x 24 \(3D\) differs from summary.json's 10 x 8 x 25 \(3D\)",
                     self.dir)
        self.edit_summary(lambda s: s["lattice"].update(nz=24))
        self.edit_summary(lambda s: s["particles"][0].update(position_m=[1e-3, 2e-3]))
        self.refused(r"summary.json: particle 1: position_m \(3 coordinates\)", self.dir)

    def test_velocity_shape_and_options(self):
        self.refused(r"^report: --image: .*a 2D image of a section; .* is a 3D run", self.dir, "--image",
                     os.path.join(self.tmp, "section.png"))
        self.refused(r"--band: no fluid in the bed's band 0.03-0.04 m \(the domain is 0-0.024 m high\)", self.dir,
                     "--band", "0.03", "0.04")
        h5 = glob.glob(os.path.join(self.dir, "fields_*.h5"))[0]
        with h5py.File(h5, "r+") as f:
            del f["velocity"]
            f.create_dataset("velocity", data=np.zeros((NZ, NY, NX - 1, 3)))
        self.refused(r"fields_00000010\.h5: velocity \(24, 8, 9, 3\) does not match speed \(24, 8, 10\)", self.dir)


@unittest.skipUnless(REPORT and RUN3D, "LBDEM_POST_REPORT and LBDEM_POST_RUN3D not set")
class ColumnRun(unittest.TestCase):
    """lbdem's 3D column (60 mm cylinder, 250 beads of 8-12 mm, 0.5 mL/s from the top), at dx = 2.4 mm."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_report3d_column_")
        cls.dir = copy_run(RUN3D, os.path.join(cls.tmp, "run"))
        h5 = last_h5(RUN3D)
        cls.result = report(cls.dir)
        cls.summary = load(os.path.join(cls.dir, "summary.json"))
        with h5py.File(h5, "r") as f:
            cls.speed = f["speed"][...]
            cls.velocity = f["velocity"][...]
            cls.density = f["density"][...]
            cls.solid = f["solid_fraction"][...]
            cls.dx = float(f.attrs["dx"])
        cls.top = max(p["position_m"][2] + p["radius_m"] for p in cls.summary["particles"])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_files(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        md = check_files(self, self.dir)
        self.assertIn("| dimension | 3 (D3Q19)", md)
        self.assertIn("the longitudinal section through the column's axis", md)

    def test_the_papers_column_in_3d(self):
        # cases/column3d.toml is the paper's column in 3D (a 60 mm cylinder of 180 mm, 0.5 mL/s through
        # the top face): compared with the paper, but its bed keeps its pour's porosity (0.51 at this
        # coarse dx), none of the paper's cases: the paper's numbers for reference, no ratio
        j = load(os.path.join(self.dir, "speed_distribution.json"))["paper_comparison"]
        self.assertTrue(j["applies"], j)
        self.assertEqual(j["paper_rows"], [])
        with open(os.path.join(self.dir, "report.md")) as f:
            md = f.read()
        self.assertIn("This run is the paper's column: 60 mm x 180 mm (the cylinder's diameter x the height)", md)
        self.assertIn("the paper's column but not one of its cases", md)
        self.assertIn("| speed at the centre of the fastest throat | ", md)
        self.assertNotIn("Fig. 8 and section 5.4, Fig. 11", md)

    def test_distribution_weights_as_lbdem_does(self):
        # summary.json's max and mean are lbdem's own, over the nodes weighted by their fluid fraction.
        # The report takes the speed from the written velocity, sqrt(ux^2 + uy^2 + uz^2) in numpy,
        # lbdem in C++, whose compiler may contract the sum into fused multiply-adds: the same node's
        # speed differs by a few units in the last place (2e-16 each), so 1e-12 relative is far
        # below any real difference (another node, another weighting) and far above round-off.
        j = load(os.path.join(self.dir, "speed_distribution.json"))
        self.assertAlmostEqual(j["max_speed_m_per_s"], self.summary["max_speed_m_per_s"],
                               delta=1e-12 * self.summary["max_speed_m_per_s"])
        self.assertAlmostEqual(j["mean_speed_m_per_s"], self.summary["mean_speed_m_per_s"],
                               delta=1e-12 * self.summary["mean_speed_m_per_s"])
        header, a = read_distribution(os.path.join(self.dir, "speed_distribution.csv"))
        self.assertEqual(header[2], "percent_of_pore_volume")
        w = 1 - self.solid
        hist = np.array([w[(self.speed >= lo) & ((self.speed < hi) if k < len(a) - 1 else (self.speed <= hi))].sum()
                         for k, (lo, hi) in enumerate(a[:, :2])])
        np.testing.assert_allclose(a[:, 2], 100 * hist / w.sum(), atol=1e-9)
        self.assertAlmostEqual(j["pore_volume_m3"], w.sum() * self.dx ** 3, delta=1e-12 * j["pore_volume_m3"])
        # the bed: the layers whose centre lies below the top of the highest bead
        layers = (np.arange(self.speed.shape[0]) + 0.5) * self.dx <= self.top
        self.assertEqual(j["bed"]["band_m"][0], 0.0)
        # the top of the highest sphere, z + r, computed again here: to rounding (dx is 2.4e-3 m)
        self.assertAlmostEqual(j["bed"]["band_m"][1], self.top, delta=1e-12 * self.top)
        wb = w * layers[:, None, None]
        self.assertAlmostEqual(j["bed"]["pore_volume_m3"], wb.sum() * self.dx ** 3, delta=1e-12 * j["pore_volume_m3"])
        self.assertAlmostEqual(j["bed"]["mean_speed_m_per_s"], (wb * self.speed).sum() / wb.sum(),
                               delta=1e-12 * j["mean_speed_m_per_s"])

    def test_zones(self):
        z = load(os.path.join(self.dir, "zones.json"))
        f = {k: v["fraction"] for k, v in z["zones"].items()}
        self.assertAlmostEqual(sum(f.values()), 1.0, delta=1e-12)
        w = 1 - self.solid
        vmax = self.speed[w > 0].max()
        self.assertAlmostEqual(f["flow"], w[self.speed >= 0.5 * vmax].sum() / w.sum(), delta=1e-12)
        self.assertAlmostEqual(f["stagnant"], w[self.speed < 0.05 * vmax].sum() / w.sum(), delta=1e-12)
        vol = sum(v["volume_m3"] for v in z["zones"].values())
        self.assertAlmostEqual(vol, z["pore_volume_m3"], delta=1e-12 * vol)

    def test_throats_against_the_spheres_and_the_wall(self):
        t = load(os.path.join(self.dir, "throats.json"))
        self.assertEqual(t["walls"], ["cylinder"])
        self.assertGreater(t["count_open"], len(self.summary["particles"]))
        parts = {p["id"]: p for p in self.summary["particles"]}
        rp = self.summary["radial_porosity"]
        cx, cy, radius = rp["axis_m"][0], rp["axis_m"][1], rp["radius_m"]
        for th in t["throats"]:
            a = parts[th["particles"][0]]
            if th["kind"] == "particles":
                b = parts[th["particles"][1]]
                d = math.dist(a["position_m"], b["position_m"])
                self.assertAlmostEqual(th["gap_m"], d - a["hydraulic_radius_m"] - b["hydraulic_radius_m"], delta=1e-15)
            else:
                rho = math.hypot(a["position_m"][0] - cx, a["position_m"][1] - cy)
                self.assertAlmostEqual(th["gap_m"], radius - rho - a["hydraulic_radius_m"], delta=1e-15)
                self.assertAlmostEqual(math.hypot(th["centre_m"][0] - cx, th["centre_m"][1] - cy),
                                       radius - 0.5 * th["gap_m"], delta=1e-12)

    def test_channel_through_the_pore_space(self):
        c = load(os.path.join(self.dir, "channel.json"))
        self.assertEqual((c["inlet"], c["outlet"]), ("front", "back"))  # irrigated from the top
        nz = self.speed.shape[0]
        p = np.array(c["field"]["points_m"])
        idx = np.floor(p / self.dx).astype(int)
        self.assertEqual((idx[0, 2], idx[-1, 2]), (nz - 1, 0))
        self.assertTrue(np.all(self.solid[idx[:, 2], idx[:, 1], idx[:, 0]] < 0.5))
        steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
        self.assertLessEqual(steps.max(), math.sqrt(2) * self.dx * (1 + 1e-12))  # D3Q19's links
        cost = 1 / (self.speed[idx[:, 2], idx[:, 1], idx[:, 0]] + c["field"]["eps_m_per_s"])
        t = (steps * 0.5 * (cost[1:] + cost[:-1])).sum()
        self.assertAlmostEqual(c["field"]["travel_time_s"], t, delta=1e-9 * t)

    def test_flux_through_horizontal_layers(self):
        # The fields' u_z (component 2, layer 0 at z = 0) against summary.json's fluxes. The outlet flux
        # is lbdem's sum of the populations' u_z dx^2 over the outlet layer's nodes; the fields write the
        # solid's velocity (zero) in the nodes wholly inside the solid (the wall's outside, the lowest
        # beads), whose populations move 1.7e-6 of the flux here: 1e-5 bounds that part, far below the
        # 4.3 % the partly covered nodes carry beyond their fluid fraction (below). The pore-volume-
        # weighted mean of u_z times the layer's fluid area counts the partly covered nodes at their
        # fluid fraction, and misses exactly the part they carry beyond it, sum phi u_z dx^2.
        uz, phi, rho, dx = self.velocity[..., 2], self.solid, self.density, self.dx
        w = 1 - phi
        q_out = self.summary["outlet_flux_m3_per_s"]
        self.assertTrue(np.all(uz[phi >= 1 - 1e-12] == 0.0))  # the fixed solid at rest
        self.assertAlmostEqual(-uz[0].sum() * dx * dx, q_out, delta=1e-5 * q_out)  # downward, layer 0 the outlet
        area0 = w[0].sum() * dx * dx
        mean_uz0 = (w[0] * uz[0]).sum() / w[0].sum()
        in_partial = (phi[0] * -uz[0]).sum() * dx * dx
        # the same sum regrouped: equal to round-off
        self.assertAlmostEqual(-mean_uz0 * area0 + in_partial, -uz[0].sum() * dx * dx, delta=1e-12 * q_out)
        # The layers of the clear liquid above the bed (their centre a dx above the highest bead, below
        # the inlet layer): the fluid area is the cylinder's section, exactly (the wall's solid
        # fractions are its exact overlap), and the mass flux through each equals the outlet's within
        # twice the run's own inlet-outlet imbalance (mass is conserved; the run is steady to that).
        z = (np.arange(uz.shape[0]) + 0.5) * dx
        clear = np.flatnonzero((z > self.top + dx) & (z < z[-1]))
        self.assertGreater(len(clear), 10)
        radius = self.summary["radial_porosity"]["radius_m"]
        m_out = self.summary["mass_balance"]["outlet_mass_flux_kg_per_s"]
        tol = 2 * abs(self.summary["mass_balance"]["relative_difference"])
        for k in clear:
            self.assertAlmostEqual(w[k].sum() * dx * dx, math.pi * radius ** 2, delta=1e-12 * radius ** 2)
            m = -(rho[k] * uz[k]).sum() * dx * dx
            self.assertLess(abs(m / m_out - 1), tol, k)
            # the pore-volume-weighted mean of rho u_z times the fluid area: below the flux by at most the
            # part the wall's partly covered nodes carry (their weight is below 1)
            mean = (w[k] * rho[k] * -uz[k]).sum() / w[k].sum()
            partial = (phi[k] > 0) & (phi[k] < 1)
            carried = (rho[k] * np.abs(uz[k]))[partial].sum() * dx * dx
            self.assertLessEqual(mean * w[k].sum() * dx * dx, m * (1 + 1e-12))
            self.assertLess(m - mean * w[k].sum() * dx * dx, carried)
            self.assertLess(carried / m, 0.05)  # the wall's nodes carry a few per cent of the flux


if __name__ == "__main__":
    unittest.main()
