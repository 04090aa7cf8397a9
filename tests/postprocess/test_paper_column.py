"""report.md compares a run with the paper's numbers only when the run is the paper's column
(lbdem_post.paper.paper_column, docs/outputs.md): a 60 mm x 180 mm section (2D) or a 60 mm
cylinder of 180 mm (3D), with a bed, irrigated at Q through its top with the 60 mm column's
diameter. Any other run (a fixed bed, a settling sphere, the column at another height) says that
the comparison does not apply and shows no number of the paper's.

The runs are synthetic 2D folders (synthetic.write_run2d) of the column's section at dx = 3 mm
(20 x 60 cells), four disks in its lower half, irrigated at 0.5 mL/s at n = 35 %: Figs. 10-12's
case, whose paper numbers are known (max 1.99 and 2.00 cm/s, peaks 0.336 and 0.341 cm/s, 2.00 cm/s
at the pore throat). Environment: LBDEM_POST_REPORT (the report executable).
"""
import json
import os
import shutil
import tempfile
import unittest

import numpy as np

import synthetic
from report_client import REPORT, report

DX = 3e-3
IRRIGATION = {"rate_ml_per_s": 0.5, "inlet_side": "top", "column_diameter_m": 0.06, "mapping": "superficial",
              "inlet": "pressure", "superficial_velocity_m_per_s": 1.77e-4}
PACKING = {"target_porosity": 0.35, "porosity_contact": 0.35, "porosity_hydraulic": 0.5}


def column_run(folder, ny=60, nx=20, summary=None):
    """The synthetic column's section, nx x ny cells of 3 mm: four disks of 6 mm (R_h 4.8 mm) in
    the lower half; 0.1 mm/s in the fluid, 1 mm/s in the gaps between the disks."""
    disks = [synthetic.disk(1, 0.015, 0.03, 6e-3, 4.8e-3), synthetic.disk(2, 0.045, 0.03, 6e-3, 4.8e-3),
             synthetic.disk(3, 0.015, 0.06, 6e-3, 4.8e-3), synthetic.disk(4, 0.045, 0.06, 6e-3, 4.8e-3)]
    x = (np.arange(nx) + 0.5) * DX
    y = (np.arange(ny) + 0.5) * DX
    X, Y = np.meshgrid(x, y)
    solid = np.zeros((ny, nx))
    for p in disks:
        solid[np.hypot(X - p.x, Y - p.y) < p.hydraulic_radius] = 1.0
    speed = np.where(solid > 0, 0.0, 1e-4)
    speed[(np.abs(X - 0.03) < 0.01) & (Y < 0.075) & (solid == 0)] = 1e-3
    extra = {"irrigation": dict(IRRIGATION), "packing": dict(PACKING)}
    extra.update(summary or {})
    return synthetic.write_run2d(folder, speed, solid, DX, disks, summary_extra=extra)


@unittest.skipUnless(REPORT, "LBDEM_POST_REPORT not set")
class PaperColumnReport(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_paper_column_")
        self.addCleanup(shutil.rmtree, self.tmp, True)

    def reported(self, name, **kw):
        d = column_run(os.path.join(self.tmp, name), **kw)
        r = report(d, "--bins", "20")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(d, "report.md")) as f:
            md = f.read()
        with open(os.path.join(d, "speed_distribution.json")) as f:
            comparison = json.load(f)["paper_comparison"]
        return md, comparison

    def test_the_papers_column_is_compared(self):
        md, c = self.reported("column")
        self.assertTrue(c["applies"], c)
        self.assertEqual([(r["source"], r["max_cm"]) for r in c["paper_rows"]],
                         [("section 5.3, Fig. 10", 1.99), ("section 5.4, Figs. 11-12", 2.00)])
        self.assertIn("This run is the paper's column: 60 mm x 180 mm", md)
        self.assertNotIn("does not apply", md)
        self.assertIn("| 1.99 |", md)
        self.assertIn("| 0.336 |", md)
        # the throat's speed against Fig. 11's 2.00 cm/s at n = 35 % (Fig. 8's 2 cm/s)
        self.assertRegex(md, r"\| speed at the centre of the fastest throat \| [0-9.e+-]+ \| 2 \| [0-9.e+-]+ "
                             r"\| section 5.2, Fig. 8 and section 5.4, Fig. 11 \(Q = 0.5 mL/s, n = 35 %\) \|")

    def assert_not_compared(self, md, c, why):
        self.assertFalse(c["applies"], c)
        self.assertEqual(c["paper_rows"], [])
        self.assertIn(why, c["paper_column"])
        self.assertIn("The comparison with the paper does not apply: this run is not the paper's column (" + why, md)
        for number in ("| 1.99 |", "| 2 |", "| 0.336 |", "| 0.341 |", "lbdem / paper", "Fig. 8 and section 5.4"):
            self.assertNotIn(number, md)
        self.assertIn("| speed at the centre of the fastest throat | ", md)  # lbdem's own number stays

    def test_another_height_is_not_compared(self):
        md, c = self.reported("short", ny=50)
        self.assert_not_compared(md, c, "the fluid is 150 mm high, the paper's column 180 mm")

    def test_another_width_is_not_compared(self):
        md, c = self.reported("narrow", nx=10)
        self.assert_not_compared(md, c, "the section's width is 30 mm, the paper's column 60 mm")

    def test_a_bed_without_irrigation_is_not_compared(self):
        # a fixed bed between two pressure sides (cases/fixed_bed.toml's kind of run)
        md, c = self.reported("pressure_driven", summary={"irrigation": None, "packing": None})
        self.assert_not_compared(md, c, "not irrigated at a rate Q")

    def test_irrigated_through_another_side_is_not_compared(self):
        md, c = self.reported("from_the_left", summary={"irrigation": dict(IRRIGATION, inlet_side="left")})
        self.assert_not_compared(md, c, "irrigated through the left side, the paper's column through its top")


if __name__ == "__main__":
    unittest.main()
