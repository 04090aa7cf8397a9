"""Pieces of the report: matching a run to the paper's cases, choosing the image."""
import argparse
import os
import shutil
import tempfile
import unittest

import numpy as np
from PIL import Image

from lbdem_post import io, paper, report
from synthetic import disk, fields


class PaperCases(unittest.TestCase):
    def test_by_rate_and_porosity(self):
        m = paper.paper_cases(0.5, 0.35)
        self.assertEqual([(s, r["max_cm"], r["peak_cm"]) for s, r in m],
                         [("section 5.3, Fig. 10", 1.99, 0.336), ("section 5.4, Figs. 11-12", 2.00, 0.341)])
        m = paper.paper_cases(0.5, 0.2501)
        self.assertEqual([(r["max_cm"], r["peak_cm"]) for _, r in m], [(1.70, 0.147)])
        self.assertEqual([r["max_cm"] for _, r in paper.paper_cases(0.4, 0.35)], [1.73])
        self.assertEqual([r["max_cm"] for _, r in paper.paper_cases(0.3, None)], [1.68])  # Fig. 10's row
        self.assertEqual(paper.paper_cases(0.4, 0.30), [])
        self.assertEqual(paper.paper_cases(None, 0.35), [])
        self.assertEqual(paper.paper_cases(0.7, 0.35), [])


class PaperColumn(unittest.TestCase):
    """paper.paper_column: the paper's column is told from what lbdem wrote (docs/outputs.md)."""

    IRR = {"rate_ml_per_s": 0.5, "inlet_side": "top", "column_diameter_m": 0.06}

    def run2d(self, nx=200, ny=600, dx=3e-4, irrigation=IRR, particles=1):
        f = fields(np.zeros((ny, nx)), dx=dx)
        return io.Run(path="r", summary={"irrigation": irrigation}, fields=f,
                      particles=[disk(k, 0.01, 0.01, 0.005) for k in range(particles)])

    def test_2d(self):
        self.assertEqual(paper.paper_column(self.run2d())[0], True)  # cases/column.toml
        self.assertEqual(paper.paper_column(self.run2d(nx=100, ny=300, dx=6e-4))[0], True)  # coarser
        # cases/fixed_bed.toml: 20 mm x 40 mm, not irrigated
        ok, why = paper.paper_column(self.run2d(nx=100, ny=200, dx=2e-4, irrigation=None))
        self.assertEqual((ok, why), (False, "the section's width is 20 mm, the paper's column 60 mm"))
        ok, why = paper.paper_column(self.run2d(ny=500))
        self.assertEqual((ok, why), (False, "the fluid is 150 mm high, the paper's column 180 mm"))
        self.assertFalse(paper.paper_column(self.run2d(particles=0))[0])
        self.assertFalse(paper.paper_column(self.run2d(irrigation=None))[0])
        self.assertFalse(paper.paper_column(self.run2d(irrigation=dict(self.IRR, inlet_side="bottom")))[0])
        self.assertFalse(paper.paper_column(self.run2d(irrigation=dict(self.IRR, column_diameter_m=0.1)))[0])

    def test_3d(self):
        from synthetic import fields3d, sphere
        irr = dict(self.IRR, inlet_side="front")

        def run3d(nz=75, irrigation=irr, cylinder=(0.0312, 0.0312, 0.03)):
            f = fields3d(np.zeros((nz, 26, 26)), dx=2.4e-3)  # cases/column3d.toml at dx = 2.4 mm
            r = io.Run(path="r", summary={"irrigation": irrigation}, fields=f,
                       particles=[sphere(1, 0.03, 0.03, 0.01, 0.005)])
            return paper.paper_column(r, cylinder)

        self.assertTrue(run3d()[0])
        self.assertEqual(run3d(nz=50), (False, "the fluid is 120 mm high, the paper's column 180 mm"))
        self.assertFalse(run3d(irrigation=self.IRR)[0])  # through y = height, not the top face z = depth
        # cases/fixed_bed3d.toml and cases/settling_sphere.toml: boxes without the column's wall
        self.assertEqual(run3d(cylinder=None)[0], False)
        self.assertIn("without the column's cylindrical wall", run3d(cylinder=None)[1])
        self.assertFalse(run3d(cylinder=(0.0312, 0.0312, 0.02))[0])


class ChooseImage(unittest.TestCase):
    def options(self, **kw):
        o = argparse.Namespace(image=None, pixel_size=None, threshold=None, solid_dark=False)
        for k, v in kw.items():
            setattr(o, k, v)
        return o

    def test_case_image_then_own_field(self):
        with tempfile.TemporaryDirectory() as t:
            sf = np.zeros((4, 6))
            sf[3, :2] = 1.0  # the top-left corner solid
            f = fields(np.ones((4, 6)), solid_fraction=sf, dx=0.01)
            case = os.path.join(t, "case.toml")
            run = io.Run(path=t, summary={}, fields=f, particles=[], case_path=case,
                         case={"packing": {"source": "image", "image": "section.png", "pixel_size": 0.02,
                                           "solid_is_dark": True}})
            # the case's image (dark solid, rows top-down: the solid in row 0) at its pixel size
            img = np.full((2, 3), 255, np.uint8)
            img[0, 0] = 0
            Image.fromarray(img).save(os.path.join(t, "section.png"))
            pore, pixel, note, path = report._choose_image(run, self.options())
            self.assertEqual(pixel, 0.02)
            self.assertEqual(path, os.path.join(t, "section.png"))
            self.assertIn("[packing] image", note)
            np.testing.assert_array_equal(pore, [[True, True, True], [False, True, True]])  # row 0 = bottom
            # --image wins, with the pixel size fitting its width to the domain by default
            other = os.path.join(t, "other.png")
            Image.fromarray(np.zeros((2, 12), np.uint8) + np.uint8(255) * (np.arange(12) < 1)).save(other)
            pore, pixel, note, path = report._choose_image(run, self.options(image=other))
            self.assertAlmostEqual(pixel, 6 * 0.01 / 12, delta=1e-15)  # the domain's width / the image's, to rounding
            self.assertEqual(pore.sum(), 22)  # the bright column is solid
            # without any image: the run's own solid field, at dx
            run.case = None
            pore, pixel, note, path = report._choose_image(run, self.options())
            self.assertIsNone(path)
            self.assertEqual(pixel, 0.01)
            np.testing.assert_array_equal(pore, sf < 0.5)


class Pictures(unittest.TestCase):
    """What the pictures show, read from the matplotlib objects the plots functions return."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_plots_")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        y = (np.arange(20) + 0.5)[:, None] * np.ones((1, 10))
        self.f = fields(1e-4 * y / 20, dx=1e-3)  # 0 to 0.01 cm/s, straight down
        self.disks = [disk(0, 0.005, 0.01, 0.002)]

    def path(self, name):
        return os.path.join(self.tmp, name)

    @staticmethod
    def legend_texts(ax):
        leg = ax.get_legend()
        return [t.get_text() for t in leg.get_texts()] if leg is not None else []

    def test_distribution_draws_the_papers_peak_and_maximum(self):
        from lbdem_post import distribution, plots
        d = distribution.distribution(self.f.speed, self.f.fluid, bins=10)
        rows = paper.paper_cases(0.5, 0.35)  # Fig. 10: 0.336 / 1.99; Fig. 12: 0.341 / 2.00 cm/s
        pic = plots.distribution_plot([("run", d)], self.path("d.png"), paper=rows)
        self.assertTrue(os.path.isfile(pic))
        lines = {a.get_label(): a for ax in pic.figure.axes for a in ax.get_lines()}
        xs = sorted(float(a.get_xdata()[0]) for k, a in lines.items() if k.startswith("paper's peak"))
        self.assertEqual(xs, [0.336, 0.341])
        xs = sorted(float(a.get_xdata()[0]) for k, a in lines.items() if k.startswith("paper's maximum"))
        self.assertEqual(xs, [1.99, 2.00])
        for k, a in lines.items():  # every line of the paper lies inside the axes that draws it
            if k.startswith("paper's"):
                lo, hi = a.axes.get_xlim()
                self.assertTrue(lo < a.get_xdata()[0] < hi, (k, lo, hi))
        texts = [t for ax in pic.figure.axes for t in self.legend_texts(ax)]
        self.assertIn("paper's peak 0.336 cm/s (section 5.3, Fig. 10)", texts)
        self.assertIn("paper's maximum 2 cm/s (section 5.4, Figs. 11-12)", texts)
        # no paper case: no paper line
        pic = plots.distribution_plot([("run", d)], self.path("d2.png"))
        self.assertFalse([a for ax in pic.figure.axes for a in ax.get_lines() if a.get_label().startswith("paper")])

    def test_channel_legend_names_the_pore_space_it_came_from(self):
        from lbdem_post import plots
        pts = {"points_m": np.array([[0.005, 0.02], [0.005, 0.0]])}
        pore = self.f.solid_fraction < 0.5
        pic = plots.channel_plot(self.f, self.disks, pts, pts, pore, self.f.dx, self.path("c.png"),
                                 image_label="channel of the run's solid field")
        texts = [t.get_text() for leg in pic.figure.legends for t in leg.get_texts()]  # one legend, both panels
        self.assertEqual(texts, ["channel of the run's solid field", "channel of the field"])
        for ax in pic.figure.axes[:2]:
            self.assertEqual([a.get_label() for a in ax.get_lines()],
                             ["channel of the run's solid field", "channel of the field"])
        # on the jet map, neither channel is red (the fast throats are)
        jet = pic.figure.axes[1]
        for a in jet.get_lines():
            self.assertNotIn(a.get_color(), ("red", "r", "#ff0000", "C3"), a.get_label())
        pic = plots.channel_plot(self.f, self.disks, pts, pts, pore, self.f.dx, self.path("c2.png"),
                                 image_label="channel of the image section.png")
        self.assertIn("channel of the image section.png", [t.get_text() for t in pic.figure.legends[0].get_texts()])

    def test_zoom_has_an_arrow_key_in_cm_per_s(self):
        from matplotlib.quiver import QuiverKey
        from lbdem_post import plots
        pic = plots.zoom_vectors(self.f, self.disks, (0.005, 0.01), 0.005, self.path("z.png"))
        keys = [a for a in pic.figure.axes[0].get_children() if isinstance(a, QuiverKey)]
        self.assertEqual(len(keys), 1)
        k = keys[0]
        self.assertTrue(k.label.endswith(" cm/s"), k.label)
        self.assertAlmostEqual(float(k.label.split()[0]) / 100, k.U, places=12)  # the label is the key's speed
        self.assertLessEqual(k.U, float(self.f.speed.max()) * (1 + 1e-12))
        self.assertGreater(k.U, 0.1 * float(self.f.speed.max()))

    def test_maxima_log_axis_ticks_and_cases_without_a_porosity(self):
        from lbdem_post import plots
        cases = [{"rate": 0.3, "porosity": None, "max": 4.7e-4, "mode": 1.3e-4},
                 {"rate": 0.5, "porosity": None, "max": 7.9e-4, "mode": 2.2e-4},
                 {"rate": 0.3, "porosity": 0.3, "max": 7.9e-4, "mode": 2.2e-4, "name": "Q0.3n30"}]
        pic = plots.maxima_plot(cases, paper.PAPER_FIG10 + paper.PAPER_FIG12, self.path("m.png"))
        for ax in pic.figure.axes:
            lo, hi = ax.get_ylim()
            labelled = [t for t, lab in zip(ax.get_yticks(), ax.get_yticklabels())
                        if lab.get_text() and lo <= t <= hi]
            self.assertGreaterEqual(len(labelled), 3, [lab.get_text() for lab in ax.get_yticklabels()])
        notes = " ".join(t.get_text() for ax in pic.figure.axes for t in ax.texts) + " ".join(
            t.get_text() for t in pic.figure.texts)
        self.assertIn("no lbdem case with a porosity", notes)  # the porosity panel holds only the paper's
        self.assertIn("Q0.3n30", notes)  # the case in neither panel is named as left out
        # a case without a Q (driven by a pressure difference) is drawn against its porosity, and said so
        cases = [{"rate": None, "porosity": p, "max": 1e-3 * p, "mode": 3e-4 * p} for p in (0.25, 0.3, 0.35)]
        pic = plots.maxima_plot(cases, paper.PAPER_FIG10 + paper.PAPER_FIG12, self.path("m2.png"))
        rate_ax, por_ax = pic.figure.axes
        self.assertIn("max (lbdem)", self.legend_texts(por_ax))
        self.assertIn("without a Q", por_ax.get_title())
        self.assertIn("no lbdem case with an irrigation rate", " ".join(t.get_text() for t in rate_ax.texts))


if __name__ == "__main__":
    unittest.main()
