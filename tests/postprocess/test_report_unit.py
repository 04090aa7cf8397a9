"""Pieces of the report: matching a run to the paper's cases, choosing the image."""
import argparse
import os
import tempfile
import unittest

import numpy as np
from PIL import Image

from lbdem_post import io, report
from synthetic import fields


class PaperCases(unittest.TestCase):
    def test_by_rate_and_porosity(self):
        m = report.paper_cases(0.5, 0.35)
        self.assertEqual([(s, r["max_cm"], r["peak_cm"]) for s, r in m],
                         [("section 5.3, Fig. 10", 1.99, 0.336), ("section 5.4, Figs. 11-12", 2.00, 0.341)])
        m = report.paper_cases(0.5, 0.2501)
        self.assertEqual([(r["max_cm"], r["peak_cm"]) for _, r in m], [(1.70, 0.147)])
        self.assertEqual([r["max_cm"] for _, r in report.paper_cases(0.4, 0.35)], [1.73])
        self.assertEqual([r["max_cm"] for _, r in report.paper_cases(0.3, None)], [1.68])  # Fig. 10's row
        self.assertEqual(report.paper_cases(0.4, 0.30), [])
        self.assertEqual(report.paper_cases(None, 0.35), [])
        self.assertEqual(report.paper_cases(0.7, 0.35), [])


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
            self.assertAlmostEqual(pixel, 6 * 0.01 / 12)
            self.assertEqual(pore.sum(), 22)  # the bright column is solid
            # without any image: the run's own solid field, at dx
            run.case = None
            pore, pixel, note, path = report._choose_image(run, self.options())
            self.assertIsNone(path)
            self.assertEqual(pixel, 0.01)
            np.testing.assert_array_equal(pore, sf < 0.5)


if __name__ == "__main__":
    unittest.main()
