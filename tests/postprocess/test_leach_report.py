"""The leach in the report (lbdem_post.leach; docs/outputs.md, "Leach"): recovery.png from
recovery.csv, conversion.png from the particles' snapshot whose conversions spread the most, over
the flow's speed, and the report's section from summary.json's leach block; nothing without one.
Synthetic run folders (synthetic.py) with the files lbdem writes for a leach."""
import os
import shutil
import tempfile
import unittest

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

import synthetic
from lbdem_post import fmt_number, io, leach, report
from test_report3d import synthetic_run as synthetic_run3d

DAY = 86400.0
PNG = b"\x89PNG\r\n\x1a\n"
HEADER = ("time_s,time_days,extraction,effluent_product_mol_per_m3,effluent_reagent_mol_per_m3,reagent_in_mol,"
          "reagent_out_mol,reagent_consumed_mol,product_out_mol,mineral_dissolved_mol,porosity,permeability_m2,"
          "bed_height_m,solute_steps")
LEACH_2D = {"model": "shrinking_core", "duration_s": 4.8 * DAY, "time_s": 4.8 * DAY, "time_days": 4.8,
            "extraction": 0.8765432, "effluent_product_mol_per_m3": 0.0123, "effluent_reagent_mol_per_m3": 99.5,
            "reagent_balance": 2.5e-9, "product_balance": -3.25e-7, "initial_mineral_mol_per_m": 1.5,
            "mineral_dissolved_mol_per_m": 1.3148, "reagent_in_mol_per_m": 250.0,
            "reagent_consumed_mol_per_m": 1.3148, "molar_density_mol_per_m3": 393.4, "leach_steps": 8,
            "solute_steps": 12345, "permeability_m2": 3.7e-7, "porosity": 0.35, "bed_height_m": 0.05,
            "wall_time_s": 12.5}
# Step k ends at day 0.6 k; the extraction and the effluent's product of each (none at t = 0).
STEPS = np.arange(9)
EXTRACTION = np.array([0.0, 0.2, 0.35, 0.5, 0.62, 0.72, 0.8, 0.85, 0.8765432])
PRODUCT = np.array([0.0, 80.0, 4.0, 1.2, 0.6, 0.3, 0.1, 0.05, 0.0123])
# Three snapshots (leach step: conversions of the three disks); step 5's spread the most.
SNAPSHOTS = {2: [0.1, 0.2, 0.3], 5: [0.2, 0.9, 0.5], 8: [0.99, 1.0, 1.0]}
DISKS = [synthetic.disk(1, 5e-3, 10e-3, 4e-3, 3e-3), synthetic.disk(2, 15e-3, 10e-3, 4e-3, 3e-3),
         synthetic.disk(3, 25e-3, 30e-3, 3e-3, 2.5e-3)]


def write_recovery(folder, steps=STEPS, extraction=EXTRACTION, product=PRODUCT):
    rows = [f"{0.6 * k * DAY},{0.6 * k},{x},{c},99,{10.0 * k},{9.0 * k},{1.0 * k},{x},{x},0.35,3.7e-07,0.05,{100 * k}"
            for k, x, c in zip(steps, extraction, product)]
    with open(os.path.join(folder, "recovery.csv"), "w") as f:
        f.write("# lbdem leach: a synthetic curve\n" + HEADER + "\n" + "\n".join(rows) + "\n")


def write_particles(path, centres, hydraulic_radius, conversion):
    """A leach_particles_<step>.vtp as lbdem writes one: the centres with id, radius,
    hydraulic_radius, conversion, core_radius and surface_reagent."""
    centres = np.asarray(centres, float)
    n = len(centres)
    poly = vtkPolyData()
    points = vtkPoints()
    verts = vtkCellArray()
    for k, c in enumerate(centres):
        points.InsertNextPoint(*c)
        verts.InsertNextCell(1)
        verts.InsertCellPoint(k)
    poly.SetPoints(points)
    poly.SetVerts(verts)
    rh = np.asarray(hydraulic_radius, float)
    x = np.asarray(conversion, float)
    for name, values in (("id", np.arange(1, n + 1, dtype=float)), ("radius", rh / 0.8), ("hydraulic_radius", rh),
                         ("conversion", x), ("core_radius", rh * np.cbrt(1 - x)), ("surface_reagent", 90 + 10 * x)):
        a = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
        a.SetName(name)
        poly.GetPointData().AddArray(a)
    writer = vtkXMLPolyDataWriter()
    writer.SetFileName(path)
    writer.SetInputData(poly)
    writer.Write()


def write_snapshots(folder, centres, hydraulic_radius, snapshots=SNAPSHOTS, pvd=True):
    sets = []
    for step, conversion in snapshots.items():
        name = f"leach_particles_{step:08d}.vtp"
        write_particles(os.path.join(folder, name), centres, hydraulic_radius, conversion)
        sets.append(f'    <DataSet timestep="{0.6 * step * DAY!r}" group="" part="0" file="{name}"/>')
    if pvd:
        with open(os.path.join(folder, "leach_particles.pvd"), "w") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                    + "\n".join(sets) + "\n  </Collection>\n</VTKFile>\n")


def leach_run2d(folder, leach_block=LEACH_2D, pvd=True):
    """A 2D run of 30 x 60 cells of 1 mm (faster to the right) with three disks and a leach."""
    speed = np.tile(np.linspace(1e-4, 1e-3, 30), (60, 1))
    extra = {"leach": leach_block} if leach_block else {}
    synthetic.write_run2d(folder, speed, np.zeros((60, 30)), 1e-3, DISKS, summary_extra=extra)
    write_recovery(folder)
    write_snapshots(folder, [(d.x, d.y, 0.0) for d in DISKS], [d.hydraulic_radius for d in DISKS], pvd=pvd)
    return folder


class Pictures2D(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_leach_")
        self.dir = leach_run2d(os.path.join(self.tmp, "run"))
        self.pics = leach.picture(io.load_run(self.dir), self.dir)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_both_pictures_written(self):
        self.assertEqual(sorted(self.pics), ["conversion", "recovery"])
        for key, name in (("recovery", "recovery.png"), ("conversion", "conversion.png")):
            self.assertEqual(self.pics[key], os.path.join(self.dir, name))
            with open(self.pics[key], "rb") as f:
                self.assertEqual(f.read(8), PNG, name)
            self.assertGreater(os.path.getsize(self.pics[key]), 10000, name)

    def test_recovery_curve_is_the_csv(self):
        ax = self.pics["recovery"].figure.axes[0]
        (extraction,) = ax.get_lines()
        np.testing.assert_allclose(extraction.get_xdata(), 0.6 * STEPS)
        np.testing.assert_allclose(extraction.get_ydata(), EXTRACTION)
        self.assertEqual(extraction.get_marker(), "o")  # a marker per leach step
        self.assertEqual(ax.get_ylim(), (0.0, 1.0))
        right = self.pics["recovery"].figure.axes[1]
        (product,) = right.get_lines()
        self.assertEqual(right.get_yscale(), "log")
        np.testing.assert_allclose(product.get_xdata(), 0.6 * STEPS[1:])  # t = 0's zero left out
        np.testing.assert_allclose(product.get_ydata(), PRODUCT[1:])

    def test_conversion_of_the_widest_snapshot(self):
        ax = self.pics["conversion"].figure.axes[0]
        self.assertIn("conversion at day 3,", ax.get_title().replace("\n", " "))  # step 5 = day 3
        (disks,) = ax.collections
        np.testing.assert_allclose(disks.get_array(), SNAPSHOTS[5])
        self.assertEqual(disks.get_clim(), (0.0, 1.0))
        boxes = [path.get_extents() for path in disks.get_paths()]  # the circles, in metres
        np.testing.assert_allclose([b.width / 2 for b in boxes], [d.hydraulic_radius for d in DISKS], rtol=1e-9)
        np.testing.assert_allclose([(b.x0 + b.x1) / 2 for b in boxes], [d.x for d in DISKS], atol=1e-12)
        (speed,) = ax.get_images()
        self.assertEqual(speed.get_cmap().name, "gray")
        self.assertEqual(tuple(speed.get_extent()), (0.0, 0.03, 0.0, 0.06))
        np.testing.assert_allclose(speed.get_array(), 100 * io.read_fields(self.dir).speed)  # cm/s

    def test_widest_spread_chosen(self):
        t, path, parts = leach.widest(leach.snapshots(self.dir))
        self.assertEqual(os.path.basename(path), "leach_particles_00000005.vtp")
        self.assertAlmostEqual(t, 3 * DAY, delta=1e-6)
        np.testing.assert_allclose(parts["conversion"], SNAPSHOTS[5])
        np.testing.assert_allclose(parts["centre"][:, :2], [(d.x, d.y) for d in DISKS])

    def test_the_earliest_of_equal_spreads(self):
        for step, x in ((2, [0.0, 0.5, 0.2]), (5, [0.4, 0.9, 0.6])):  # both spread 0.5
            write_particles(os.path.join(self.dir, f"leach_particles_{step:08d}.vtp"),
                            [(d.x, d.y, 0.0) for d in DISKS], [d.hydraulic_radius for d in DISKS], x)
        _, path, _ = leach.widest(leach.snapshots(self.dir))
        self.assertEqual(os.path.basename(path), "leach_particles_00000002.vtp")

    def test_snapshot_times_from_recovery_without_pvd(self):
        os.remove(os.path.join(self.dir, "leach_particles.pvd"))
        snaps = leach.snapshots(self.dir, leach.read_recovery(os.path.join(self.dir, "recovery.csv")))
        self.assertEqual([os.path.basename(p) for _, p in snaps],
                         [f"leach_particles_{s:08d}.vtp" for s in (2, 5, 8)])
        np.testing.assert_allclose([t for t, _ in snaps], [0.6 * s * DAY for s in (2, 5, 8)])


class SweepFigures(unittest.TestCase):
    """A sweep's leach table: the synthetic curve (step k at 0.6 k days) read between its steps."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_leach_sweep_")
        write_recovery(self.tmp)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_extraction_at_days_and_days_to_levels(self):
        f = leach.curve_figures(self.tmp)
        # 1 day: two thirds of the way from step 1 (0.6 d, 0.2) to step 2 (1.2 d, 0.35).
        self.assertAlmostEqual(f["extraction_at_days"]["1"], 0.3, places=12)
        self.assertAlmostEqual(f["extraction_at_days"]["3"], 0.72, places=12)  # step 5's end
        self.assertIsNone(f["extraction_at_days"]["7"])  # the curve ends at 4.8 days
        self.assertAlmostEqual(f["days_to"]["0.5"], 1.8, places=12)  # step 3's end
        self.assertIsNone(f["days_to"]["0.9"])  # never reached

    def test_section_rows(self):
        r = {"name": "Q0.5_n35", "path": self.tmp, "rate": 0.5, "porosity": 0.35}
        lines = leach.sweep_section([(r, LEACH_2D)])
        row = [line for line in lines if line.startswith("| [Q0.5_n35]")]
        self.assertEqual(len(row), 1)
        cells = [c.strip() for c in row[0].strip("|").split("|")]
        self.assertEqual(cells[2], "35 %")
        self.assertEqual(cells[4], fmt_number(0.3, 3))
        self.assertEqual(cells[6], "-")  # no extraction at 7 days
        self.assertEqual(leach.sweep_section([]), [])


class NoLeach(unittest.TestCase):
    def test_no_pictures_and_no_lines(self):
        tmp = tempfile.mkdtemp(prefix="lbdem_leach_")
        try:
            d = leach_run2d(os.path.join(tmp, "run"), leach_block=None)  # the files, but no leach block
            self.assertEqual(leach.picture(io.load_run(d), d), {})
            self.assertFalse(os.path.exists(os.path.join(d, "recovery.png")))
            self.assertFalse(os.path.exists(os.path.join(d, "conversion.png")))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        self.assertEqual(leach.section({"max_speed_m_per_s": 1e-3}, {}), [])
        self.assertEqual(leach.section({"leach": {}}, {}), [])


class Section(unittest.TestCase):
    PICS = {"recovery": "/x/recovery.png", "conversion": "/x/conversion.png"}

    def rows(self, lines):
        """{first cell: the rest} of the section's table."""
        return {r.split(" | ")[0].lstrip("| "): r.split(" | ", 1)[1] for r in lines if r.startswith("| ")}

    def test_figures_of_a_2d_leach(self):
        lines = leach.section({"leach": LEACH_2D}, self.PICS)
        self.assertEqual(lines[0], "## Leach\n")
        self.assertIn("shrinking core model", lines[1])
        self.assertIn("for 4.8 days", lines[1])
        rows = self.rows(lines)
        ext = rows["extraction (mineral dissolved / initial)"]
        self.assertTrue(ext.startswith(f"{fmt_number(LEACH_2D['extraction'], 6)} (87.7 %) after 4.8 days"), ext)
        self.assertEqual(float(ext.split()[0]), round(LEACH_2D["extraction"], 6))
        self.assertEqual(rows["reagent balance ((in - out - stoichiometry x dissolved) / in)"], "2.5e-09 |")
        self.assertEqual(rows["product balance ((out + into feed - released) / released)"], "-3.25e-07 |")
        self.assertEqual(rows["reagent fed, consumed"], "250, 1.315 mol per m depth |")
        self.assertEqual(rows["effluent's product (grade), reagent at the end"], "0.0123, 99.5 mol/m^3 |")
        self.assertEqual(rows["permeability (Darcy), porosity, bed height"], "3.7e-07 m^2, 0.35, 0.05 m |")
        self.assertEqual(rows["leach steps, solute steps, wall time"], "8, 12345, 12.5 s |")
        self.assertIn("![recovery](recovery.png)\n", lines)
        self.assertIn("![conversion](conversion.png)\n", lines)

    def test_3d_amounts_and_missing_pictures(self):
        block = {k.replace("_mol_per_m", "_mol"): v for k, v in LEACH_2D.items()}
        lines = leach.section({"leach": block}, {"recovery": "/x/recovery.png"})
        self.assertEqual(self.rows(lines)["reagent fed, consumed"], "250, 1.315 mol |")
        self.assertFalse(any("conversion.png" in ln for ln in lines))


class Report3D(unittest.TestCase):
    """postprocess/report on the synthetic 3D run of test_report3d with a leach: the section and
    both pictures in report.md; conversion.png shows the spheres the x-z section cuts."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_leach3d_")
        block = {k.replace("_mol_per_m", "_mol"): v for k, v in LEACH_2D.items()}
        cls.dir, _ = synthetic_run3d(os.path.join(cls.tmp, "run"), summary_extra={"leach": block})
        write_recovery(cls.dir)
        run = io.load_run(cls.dir)
        write_snapshots(cls.dir, [p.centre for p in run.particles], [p.hydraulic_radius for p in run.particles],
                        snapshots={3: [0.3, 0.8], 6: [0.9, 0.95]})
        cls.status = report.main([cls.dir, "--bins", "10"])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_report_has_the_leach(self):
        self.assertEqual(self.status, 0)
        with open(os.path.join(self.dir, "report.md")) as f:
            md = f.read()
        self.assertIn("## Leach\n", md)
        self.assertIn("| reagent fed, consumed | 250, 1.315 mol |", md)
        self.assertLess(md.index("## Leach"), md.index("## The paper's statements used here"))
        for name in ("recovery.png", "conversion.png"):
            self.assertIn(f"]({name})", md)
            with open(os.path.join(self.dir, name), "rb") as f:
                self.assertEqual(f.read(8), PNG, name)
        with open(os.path.join(self.dir, "MANIFEST")) as f:
            listed = f.read().split("\n")
        self.assertIn("recovery.png", listed)
        self.assertIn("conversion.png", listed)

    def test_3d_plane_keeps_the_cut_spheres(self):
        run = io.load_run(self.dir)
        # the spheres of the run (centres at y = 4 mm, hydraulic radii 2.4 and 1.6 mm) and a third one
        # 2 mm off the plane y = 4.5 mm with a hydraulic radius of 1 mm, which it misses
        parts = {"id": np.array([1.0, 2.0, 3.0]), "centre": np.array([(6e-3, 4e-3, 9e-3), (6e-3, 4e-3, 3e-3),
                                                                      (3e-3, 6.5e-3, 18e-3)]),
                 "hydraulic_radius": np.array([2.4e-3, 1.6e-3, 1e-3]), "conversion": np.array([0.3, 0.8, 0.5])}
        sec, disks, conversion = leach._plane(run, parts)
        self.assertEqual(sec.fields.axes, ("x", "z"))
        self.assertAlmostEqual(sec.y, 4.5e-3, delta=1e-15)
        self.assertEqual([d.id for d in disks], [1, 2])
        self.assertEqual(conversion, [0.3, 0.8])
        np.testing.assert_allclose([(d.x, d.y) for d in disks], [(6e-3, 9e-3), (6e-3, 3e-3)])
        np.testing.assert_allclose([d.hydraulic_radius for d in disks],
                                   np.sqrt(np.array([2.4e-3, 1.6e-3]) ** 2 - 0.5e-3 ** 2))


if __name__ == "__main__":
    unittest.main()
