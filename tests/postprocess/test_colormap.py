"""The pictures' colour map (docs/outputs.md): perceptually uniform (viridis) by default, jet (the
paper's look) with --colormap jet, any other name refused in one line with exit status 2; the
colour bars' labels sized to the figure (plots.bar_font: 2 pt per inch of its smaller side, 7-11 pt).

The matplotlib figures that lbdem_post.plots returns are inspected; postprocess/report and
postprocess/plot_fields.py are run on a synthetic 2D run (test_paper_column.column_run).
Environment: LBDEM_POST_REPORT (the report executable, beside plot_fields.py).
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import synthetic
from lbdem_post import plots
from report_client import REPORT, report
from test_paper_column import column_run


def images(pic):
    """The colour-mapped artists of a picture's axes: images and scatter collections."""
    out = []
    for ax in pic.figure.axes:
        out += [a for a in ax.get_images() if a.get_cmap().name != "gray"]
        out += [c for c in ax.collections if c.get_array() is not None]
    return out


class Figures(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_colormap_")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        y = (np.arange(20) + 0.5)[:, None] * np.ones((1, 10))
        self.f = synthetic.fields(1e-4 * y / 20, dx=1e-3)
        self.disks = [synthetic.disk(1, 0.005, 0.01, 0.002)]

    def pictures(self, **kw):
        f, t = self.f, self.tmp
        labels = np.zeros((20, 10), int)
        throat = {"open": True, "centre_m": [0.002, 0.01], "speed_m_per_s": 5e-5}
        return {
            "speed": plots.speed_map(f, self.disks, os.path.join(t, "s.png"), **kw),
            "zoom": plots.zoom_vectors(f, self.disks, (0.005, 0.01), 0.004, os.path.join(t, "z.png"), **kw),
            "channel": plots.channel_plot(f, self.disks, None, None, np.ones((20, 10), bool), 1e-3,
                                          os.path.join(t, "c.png"), **kw),
            "zones": plots.zones_plot(f, self.disks, labels, [throat], os.path.join(t, "zo.png"), **kw),
        }

    def test_default_is_viridis_and_jet_on_request(self):
        for name, pic in self.pictures().items():
            maps = [a.get_cmap().name for a in images(pic)]
            self.assertTrue(maps, name)
            if name == "zones":  # the zones' own four colours, and the throats' speeds in the map
                maps = [m for m in maps if m != "from_list"]
            self.assertEqual(set(maps), {"viridis"}, name)
        for name, pic in self.pictures(cmap="jet").items():
            maps = {a.get_cmap().name for a in images(pic)} - {"from_list"}
            self.assertEqual(maps, {"jet"}, name)
        with self.assertRaisesRegex(ValueError, r"^rainbow: not a colour map of these pictures \(viridis, "):
            plots.speed_map(self.f, self.disks, os.path.join(self.tmp, "bad.png"), cmap="rainbow")
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad.png")))

    def test_colour_bar_labels_sized_to_the_figure(self):
        for name, pic in self.pictures().items():
            fig = pic.figure
            size = min(11.0, max(7.0, 2.0 * min(fig.get_size_inches())))
            bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
            self.assertTrue(bars, name)
            for bar in bars:
                ticks = [t for t in bar.get_yticklabels() if t.get_text()]
                self.assertTrue(ticks, name)
                for t in ticks:  # the formula computed again here: to rounding, in points
                    self.assertAlmostEqual(t.get_fontsize(), size, delta=1e-9, msg=name)
                self.assertAlmostEqual(bar.yaxis.label.get_fontsize(), size + 1, delta=1e-9, msg=name)
        # a figure twice as large gets larger labels, up to 11 pt
        import matplotlib.pyplot as plt
        small, large = plt.figure(figsize=(3.0, 4.0)), plt.figure(figsize=(6.0, 8.0))
        self.assertEqual((plots.bar_font(small), plots.bar_font(large)), (7.0, 11.0))  # the bounds, copied
        self.assertAlmostEqual(plots.bar_font(plt.figure(figsize=(4.2, 4.6))), 8.4, delta=1e-9)  # 2 pt x 4.2 in
        plt.close("all")


@unittest.skipUnless(REPORT, "LBDEM_POST_REPORT not set")
class CommandLines(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_colormap_cli_")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        self.run_dir = column_run(os.path.join(self.tmp, "run"), ny=40)

    def md(self):
        with open(os.path.join(self.run_dir, "report.md")) as f:
            return f.read()

    def refused(self, r, prog):
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertRegex(lines[0], rf"^{prog}: --colormap: nope: not a colour map of these pictures \(viridis, "
                                   r"cividis, plasma, inferno, magma, jet\)$")

    def test_report(self):
        r = report(self.run_dir, "--bins", "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("| colour map of the speed | viridis (perceptually uniform; `--colormap jet` gives the paper's "
                      "look) |", self.md())
        r = report(self.run_dir, "--bins", "10", "--colormap", "jet")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("| colour map of the speed | jet (the paper's look) |", self.md())
        os.remove(os.path.join(self.run_dir, "report.md"))
        self.refused(report(self.run_dir, "--colormap", "nope"), "report")
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "report.md")))  # refused before any work

    def test_plot_fields(self):
        script = os.path.join(os.path.dirname(REPORT), "plot_fields.py")
        out = os.path.join(self.tmp, "p.png")
        r = subprocess.run([sys.executable, script, self.run_dir, "--out", out, "--colormap", "nope"],
                           capture_output=True, text=True, timeout=120)
        self.refused(r, "plot_fields")
        self.assertFalse(os.path.exists(out))
        r = subprocess.run([sys.executable, script, self.run_dir, "--out", out, "--colormap", "cividis"],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.isfile(out))


if __name__ == "__main__":
    unittest.main()
