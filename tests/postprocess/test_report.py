"""postprocess/report end to end on lbdem's own output.

Environment: LBDEM_POST_REPORT (the report executable), LBDEM_POST_RUN (a run folder of
cases/fixed_bed.toml with HDF5 and VTK output), LBDEM_POST_SWEEP (a sweep folder of two
fixed-bed cases). The run folder is copied before the report writes into it.
"""
import csv
import os
import re
import shutil
import tempfile
import unittest

import h5py
import numpy as np
from PIL import Image

from report_client import REPORT, copy_run, last_h5, load, read_distribution, report

RUN = os.environ.get("LBDEM_POST_RUN", "")
SWEEP = os.environ.get("LBDEM_POST_SWEEP", "")


@unittest.skipUnless(REPORT and RUN, "LBDEM_POST_REPORT and LBDEM_POST_RUN not set")
class RunReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_report_")
        cls.dir = copy_run(RUN, os.path.join(cls.tmp, "run"))
        cls.measured = os.path.join(cls.tmp, "measured.csv")
        with open(cls.measured, "w") as f:
            f.write("# a made-up measurement\nspeed_cm_per_s,percent\n0.002,10\n0.006,50\n0.012,30\n0.02,10\n")
        cls.result = report(cls.dir, "--measured", cls.measured)
        cls.summary = load(os.path.join(cls.dir, "summary.json"))
        with h5py.File(last_h5(cls.dir), "r") as f:
            cls.speed = f["speed"][...]
            cls.solid = f["solid_fraction"][...]
            cls.dx = float(f.attrs["dx"])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_exit_status_and_files(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertIn("report: wrote", self.result.stdout)
        for name in ("speed_distribution.csv", "speed_distribution.json", "channel.json", "zones.json",
                     "throats.json", "report.md"):
            self.assertTrue(os.path.getsize(os.path.join(self.dir, name)) > 0, name)
        for name in ("speed.png", "speed_distribution.png", "velocity_zoom.png", "channel.png", "zones.png"):
            with open(os.path.join(self.dir, name), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
        # every picture and file the report links exists
        with open(os.path.join(self.dir, "report.md")) as f:
            md = f.read()
        links = re.findall(r"\]\(([^)]+)\)", md)
        self.assertGreaterEqual(len(links), 8)
        for link in links:
            self.assertTrue(os.path.isfile(os.path.join(self.dir, link)), link)

    def test_distribution_csv(self):
        header, a = read_distribution(os.path.join(self.dir, "speed_distribution.csv"))
        self.assertEqual(header, ["bin_lower_m_per_s", "bin_upper_m_per_s", "percent_of_fluid_area"])
        self.assertEqual(len(a), 100)
        self.assertAlmostEqual(a[:, 2].sum(), 100.0, delta=1e-9)
        np.testing.assert_array_equal(a[1:, 0], a[:-1, 1])  # contiguous bins
        vmax = self.summary["max_speed_m_per_s"]
        # the last bin holds summary.json's maximum (and is not empty)
        self.assertLessEqual(a[-1, 0], vmax)
        self.assertAlmostEqual(a[-1, 1], vmax, delta=1e-12 * vmax)
        self.assertGreater(a[-1, 2], 0.0)
        # the bins equal a brute-force histogram of the HDF5 field
        w = 1 - self.solid
        hist = np.array([w[(self.speed >= lo) & ((self.speed < hi) if j < 99 else (self.speed <= hi))].sum()
                         for j, (lo, hi) in enumerate(a[:, :2])])
        np.testing.assert_allclose(a[:, 2], 100 * hist / w.sum(), atol=1e-9)

    def test_bed_distribution_leaves_out_the_clear_layer(self):
        # the bed: from the bottom to the top of the highest particle (contact radii), the one compared
        # with the paper; the whole fluid's numbers stay at the top level of the json
        j = load(os.path.join(self.dir, "speed_distribution.json"))
        top = max(p["position_m"][1] + p["radius_m"] for p in self.summary["particles"])
        self.assertEqual(j["bed"]["band_m"][0], 0.0)
        # the top of the highest particle, y + r, computed again here: to rounding (dx is 2e-4 m)
        self.assertAlmostEqual(j["bed"]["band_m"][1], top, delta=1e-12 * top)
        self.assertEqual(j["compared_with_the_paper"], "bed")
        ny = self.speed.shape[0]
        rows = (np.arange(ny) + 0.5) * self.dx <= top
        w = (1 - self.solid) * rows[:, None]
        self.assertAlmostEqual(j["bed"]["fluid_area_m2"], w.sum() * self.dx ** 2, delta=1e-12)
        self.assertLess(j["bed"]["share_of_the_fluid_area"], 0.9)  # fixed_bed: a clear layer above the bed
        self.assertAlmostEqual(j["bed"]["mean_speed_m_per_s"], (w * self.speed).sum() / w.sum(), delta=1e-15)
        self.assertAlmostEqual(j["bed"]["max_speed_m_per_s"], self.speed[rows][w[rows] > 0].max(), delta=0)
        header, a = read_distribution(os.path.join(self.dir, "speed_distribution_bed.csv"))
        self.assertAlmostEqual(a[:, 2].sum(), 100.0, delta=1e-9)
        k = int(np.argmax(a[:, 2]))
        self.assertAlmostEqual(j["bed"]["mode_speed_m_per_s"], 0.5 * (a[k, 0] + a[k, 1]), delta=1e-15)
        with open(os.path.join(self.dir, "report.md")) as f:
            md = f.read()
        self.assertIn("Over the bed alone", md)
        self.assertIn("Over the whole fluid (bed and clear layer)", md)
        # cases/fixed_bed.toml is not the paper's column (20 mm x 40 mm, not irrigated): no paper number
        self.assertFalse(j["paper_comparison"]["applies"])
        self.assertIn("The comparison with the paper does not apply: this run is not the paper's column "
                      "(the section's width is 20 mm, the paper's column 60 mm)", md)
        self.assertNotIn("lbdem / paper", md)

    def test_band_option(self):
        d = copy_run(RUN, os.path.join(self.tmp, "band"))
        r = report(d, "--band", "0.01", "0.02")
        self.assertEqual(r.returncode, 0, r.stderr)
        j = load(os.path.join(d, "speed_distribution.json"))
        self.assertEqual(j["bed"]["band_m"], [0.01, 0.02])
        self.assertIn("--band", j["bed"]["band"])
        ny = self.speed.shape[0]
        y = (np.arange(ny) + 0.5) * self.dx
        w = (1 - self.solid) * ((y >= 0.01) & (y <= 0.02))[:, None]
        self.assertAlmostEqual(j["bed"]["fluid_area_m2"], w.sum() * self.dx ** 2, delta=1e-12)
        r = report(d, "--band", "0.02", "0.01")
        self.assertEqual(r.returncode, 2)
        self.assertRegex(r.stderr.strip(), r"^report: --band: 0.02 0.01: 0 <= YMIN < YMAX expected")

    def test_manifest_lists_every_file_the_report_wrote(self):
        d = copy_run(RUN, os.path.join(self.tmp, "manifest"))
        with open(os.path.join(d, "MANIFEST"), "w") as f:  # as lbdem writes it
            f.write("# lbdem run\nsummary.json\n" + os.path.basename(last_h5(RUN)) + "\n")
        before = set(os.listdir(d))
        r = report(d)
        self.assertEqual(r.returncode, 0, r.stderr)
        wrote = set(os.listdir(d)) - before
        self.assertGreaterEqual(len(wrote), 12)  # report.md, 5 pictures, csv and json files
        for name in ("report.md", "speed.png", "speed_distribution_bed.csv", "throats.json"):
            self.assertIn(name, wrote)

        def entries():
            with open(os.path.join(d, "MANIFEST")) as f:
                return [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]

        listed = entries()
        self.assertEqual(listed[:2], ["summary.json", os.path.basename(last_h5(RUN))])  # lbdem's lines kept
        self.assertEqual(set(listed[2:]), wrote)
        self.assertEqual(len(listed), len(set(listed)))
        self.assertFalse([n for n in os.listdir(d) if n.endswith(".tmp")])
        # a second report adds nothing twice; a folder without MANIFEST gets one
        self.assertEqual(report(d).returncode, 0)
        self.assertEqual(entries(), listed)
        os.remove(os.path.join(d, "MANIFEST"))
        self.assertEqual(report(d).returncode, 0)
        self.assertEqual(set(entries()), wrote)

    def test_zones_json(self):
        z = load(os.path.join(self.dir, "zones.json"))
        w = 1 - self.solid
        vmax = self.speed[w > 0].max()
        self.assertEqual(z["basis"], "max")
        self.assertAlmostEqual(z["stagnant_below_m_per_s"], 0.05 * vmax, delta=1e-15)
        self.assertAlmostEqual(z["flow_from_m_per_s"], 0.5 * vmax, delta=1e-15)
        f = {k: v["fraction"] for k, v in z["zones"].items()}
        self.assertAlmostEqual(sum(f.values()), 1.0, delta=1e-12)
        self.assertAlmostEqual(f["stagnant"], w[self.speed < 0.05 * vmax].sum() / w.sum(), delta=1e-12)
        self.assertAlmostEqual(f["flow"], w[self.speed >= 0.5 * vmax].sum() / w.sum(), delta=1e-12)

    def test_channel_json(self):
        c = load(os.path.join(self.dir, "channel.json"))
        self.assertEqual((c["inlet"], c["outlet"]), ("top", "bottom"))
        ny, nx = self.speed.shape
        for key in ("field", "image"):
            p = np.array(c[key]["points_m"])
            self.assertGreater(p[0, 1], (ny - 1) * self.dx, key)  # starts on the inlet row
            self.assertLess(p[-1, 1], self.dx, key)               # ends on the outlet row
            i = np.floor(p[:, 0] / self.dx).astype(int)
            j = np.floor(p[:, 1] / self.dx).astype(int)
            self.assertTrue(np.all(self.solid[j, i] < 0.5), key)  # through the pore space only
            steps = np.hypot(*np.diff(p, axis=0).T)
            self.assertLessEqual(steps.max(), np.sqrt(2) * self.dx * (1 + 1e-12), key)
        # the field's channel: its travel time is the sum over its steps of length / speed
        p = np.array(c["field"]["points_m"])
        i = np.floor(p[:, 0] / self.dx).astype(int)
        j = np.floor(p[:, 1] / self.dx).astype(int)
        cost = 1 / (self.speed[j, i] + c["field"]["eps_m_per_s"])
        t = (np.hypot(*np.diff(p, axis=0).T) * 0.5 * (cost[1:] + cost[:-1])).sum()
        self.assertAlmostEqual(c["field"]["travel_time_s"], t, delta=1e-9 * t)
        cmp_ = c["comparison"]
        self.assertGreaterEqual(cmp_["hausdorff_m"], cmp_["mean_distance_m"])
        self.assertGreater(cmp_["mean_distance_m"], 0.0)
        self.assertTrue(0.0 <= cmp_["fraction_within"] <= 1.0)
        radii = [q["radius_m"] for q in self.summary["particles"]]
        self.assertAlmostEqual(cmp_["within_m"], np.mean(radii), delta=1e-15)

    def test_throats_json(self):
        t = load(os.path.join(self.dir, "throats.json"))
        self.assertGreater(t["count_open"], 0)
        parts = {q["id"]: q for q in self.summary["particles"]}
        for th in t["throats"]:
            if th["kind"] != "particles":
                continue
            a, b = parts[th["particles"][0]], parts[th["particles"][1]]
            d = np.hypot(a["position_m"][0] - b["position_m"][0], a["position_m"][1] - b["position_m"][1])
            self.assertAlmostEqual(th["gap_m"], d - a["hydraulic_radius_m"] - b["hydraulic_radius_m"], delta=1e-15)
            self.assertAlmostEqual(th["contact_gap_m"], d - a["radius_m"] - b["radius_m"], delta=1e-15)
        # section 5.2: the fastest cell lies at the centre of a pore throat (within its gap)
        m = t["max_speed_cell"]
        self.assertAlmostEqual(m["speed_m_per_s"], self.summary["max_speed_m_per_s"], delta=1e-15)
        self.assertLess(m["distance_to_nearest_throat_centre_m"], 0.5 * m["nearest_throat_gap_m"])

    def test_measured_in_report(self):
        d = load(os.path.join(self.dir, "speed_distribution.json"))
        self.assertAlmostEqual(d["measured"]["peak_speed_m_per_s"], 6e-5, delta=1e-18)
        with open(os.path.join(self.dir, "report.md")) as f:
            self.assertIn("Measured (", f.read())

    def test_channel_caption_names_the_pore_space_without_an_image(self):
        # no --image and no [packing] image: the channel of the pore space is the run's own solid field's
        with open(os.path.join(self.dir, "report.md")) as f:
            md = f.read()
        self.assertIn("white, dashed: the channel of the run's own solid field's pore space (no image was given)", md)
        self.assertIn("The arrow key above the plot", md)

    def test_image_of_the_solid_field_gives_the_same_channel(self):
        # the run's own solid field as a PNG (solid bright, rows top-down, one pixel per cell):
        # the image channel must come out exactly as the default one, which uses that field
        d = copy_run(RUN, os.path.join(self.tmp, "image"))
        png = os.path.join(self.tmp, "section.png")
        Image.fromarray(np.where(self.solid[::-1] >= 0.5, 255, 0).astype(np.uint8)).save(png)
        r = report(d, "--image", png)
        self.assertEqual(r.returncode, 0, r.stderr)
        a = load(os.path.join(d, "channel.json"))
        b = load(os.path.join(self.dir, "channel.json"))
        self.assertIn("--image", a["image_source"])
        self.assertAlmostEqual(a["image_pixel_size_m"], self.dx, delta=1e-18)
        np.testing.assert_allclose(a["image"]["points_m"], b["image"]["points_m"], rtol=0, atol=1e-15)
        # (the dark-solid convention, --solid-dark, is checked by test_channel on the same reader)

    def test_vtk_only_run(self):
        # a run without HDF5 files is read from its VTK series: same numbers
        d = copy_run(RUN, os.path.join(self.tmp, "vtk"), h5=False, vtk=True)
        r = report(d)
        self.assertEqual(r.returncode, 0, r.stderr)
        a = load(os.path.join(d, "speed_distribution.json"))
        b = load(os.path.join(self.dir, "speed_distribution.json"))
        self.assertTrue(a["field_file"].endswith(".vti"))
        # exactly: lbdem writes the same doubles into the .vti (Float64) and the .h5, and the report
        # computes the same sums over them in the same order
        for k in ("max_speed_m_per_s", "mode_speed_m_per_s", "mean_speed_m_per_s"):
            self.assertEqual(a[k], b[k], k)


TRACER = os.environ.get("LBDEM_POST_TRACER", "")


@unittest.skipUnless(REPORT and TRACER, "LBDEM_POST_REPORT and LBDEM_POST_TRACER not set")
class TracerReport(unittest.TestCase):
    """A fixed bed with a tracer test: the report's tracer section and its picture."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbdem_report_tracer_")
        cls.dir = os.path.join(cls.tmp, "run")
        os.makedirs(cls.dir)
        copy_run(TRACER, cls.dir, extra=("breakthrough.csv",))
        cls.result = report(cls.dir)
        cls.summary = load(os.path.join(cls.dir, "summary.json"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_section_and_picture(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        text = open(os.path.join(self.dir, "report.md")).read()
        self.assertIn("## Tracer test (residence time distribution)", text)
        t = self.summary["tracer"]
        # The report quotes lbdem's figures (4 significant digits), it does not recompute them.
        self.assertIn(f"| hydraulic residence time (pore volume / flow rate) | "
                      f"{t['hydraulic_residence_time_s']:.4g} s |", text)
        self.assertIn(f"| mean residence time of E(t) | {t['mean_residence_time_s']:.4g} s |", text)
        self.assertIn("![breakthrough](breakthrough.png)", text)
        with Image.open(os.path.join(self.dir, "breakthrough.png")) as im:
            self.assertGreater(im.size[0], 300)
        manifest = open(os.path.join(self.dir, "MANIFEST")).read().split()
        self.assertIn("breakthrough.png", manifest)

    def test_breakthrough_csv(self):
        rows = np.genfromtxt(os.path.join(self.dir, "breakthrough.csv"), delimiter=",", skip_header=1,
                             names=True)
        self.assertGreater(len(rows), 100)
        self.assertTrue(np.all(np.diff(rows["time_s"]) > 0))
        # E(t) of a pulse integrates to 1 (trapezoidal rule on the written samples).
        self.assertAlmostEqual(float(np.trapz(rows["E_per_s"], rows["time_s"])), 1.0, places=6)


@unittest.skipUnless(REPORT and SWEEP, "LBDEM_POST_REPORT and LBDEM_POST_SWEEP not set")
class SweepReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.result = report(SWEEP)
        with open(os.path.join(SWEEP, "sweep.csv")) as f:
            cls.rows = list(csv.DictReader(ln for ln in f if not ln.startswith("#")))

    def test_per_case_and_overlay(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        names = [r["case"] for r in self.rows]
        self.assertGreaterEqual(len(names), 2)
        for n in names:
            for f in ("report.md", "speed_distribution.csv", "channel.json", "zones.json", "throats.json"):
                self.assertTrue(os.path.isfile(os.path.join(SWEEP, n, f)), (n, f))
        header, a = read_distribution(os.path.join(SWEEP, "speed_distribution.csv"))
        self.assertEqual(header, ["bin_lower_m_per_s", "bin_upper_m_per_s"] + [f"percent_{n}" for n in names])
        for k in range(len(names)):
            self.assertAlmostEqual(a[:, 2 + k].sum(), 100.0, delta=1e-9)
        # common bins up to the largest maximum of the cases
        vmax = max(float(r["max_speed_m_per_s"]) for r in self.rows)
        self.assertAlmostEqual(a[-1, 1], vmax, delta=1e-5 * vmax)  # sweep.csv has 6 digits
        for f in ("speed_distribution.png", "speed_maxima.png", "report.md", "sweep_summary.json"):
            self.assertTrue(os.path.isfile(os.path.join(SWEEP, f)), f)
        # the sweep folder's and every case folder's MANIFEST list what the report wrote there
        with open(os.path.join(SWEEP, "MANIFEST")) as f:
            listed = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
        for f in ("speed_distribution.csv", "speed_distribution.png", "speed_maxima.png", "report.md",
                  "sweep_summary.json"):
            self.assertIn(f, listed)
        self.assertEqual(len(listed), len(set(listed)))
        for n in names:
            with open(os.path.join(SWEEP, n, "MANIFEST")) as f:
                listed = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
            for f in ("report.md", "speed.png", "speed_distribution.json", "zones.png"):
                self.assertIn(f, listed)

    def test_tracer_columns_and_table(self):
        # The Q0.5 case has a tracer test (tests/postprocess/CMakeLists.txt), Q0.3 none: sweep.csv's
        # tracer columns are its summary's figures, empty for the other; the report tabulates it.
        by_case = {r["case"]: r for r in self.rows}
        self.assertEqual(by_case["Q0.3"]["tracer_mean_residence_time_s"], "")
        tracer = load(os.path.join(SWEEP, "Q0.5", "summary.json"))["tracer"]
        row = by_case["Q0.5"]
        for column, value in (("tracer_hydraulic_residence_time_s", tracer["hydraulic_residence_time_s"]),
                              ("tracer_mean_residence_time_s", tracer["mean_residence_time_s"]),
                              ("tracer_peclet", tracer["advection_dispersion_fit"]["peclet"]),
                              ("tracer_mobile_fraction", tracer["mobile_immobile_fit"]["mobile_fraction"]),
                              ("tracer_recovered_fraction", tracer["recovered_fraction"])):
            self.assertAlmostEqual(float(row[column]), value, delta=1e-5 * abs(value), msg=column)
        s = load(os.path.join(SWEEP, "sweep_summary.json"))
        cases = {c["case"]: c for c in s["cases"]}
        self.assertNotIn("tracer", cases["Q0.3"])
        self.assertEqual(cases["Q0.5"]["tracer"]["mean_residence_time_s"], tracer["mean_residence_time_s"])
        with open(os.path.join(SWEEP, "report.md")) as f:
            text = f.read()
        self.assertIn("## Tracer tests (residence time distributions)", text)
        self.assertIn(f"| {tracer['hydraulic_residence_time_s']:.4g} | {tracer['mean_residence_time_s']:.4g} |", text)

    def test_not_the_papers_column_not_compared(self):
        # The sweep's cases are the fixed bed irrigated at the paper's rates, 0.3 and 0.5 mL/s: not the
        # paper's column (20 mm x 40 mm), so no row of the paper's (lbdem_post.paper.paper_column).
        s = load(os.path.join(SWEEP, "sweep_summary.json"))
        by_case = {c["case"]: c for c in s["cases"]}
        for r in self.rows:
            c = by_case[r["case"]]
            self.assertAlmostEqual(c["rate_ml_per_s"], float(r["rate_ml_per_s"]), delta=1e-12)  # sweep.csv: 6 digits
            self.assertAlmostEqual(c["max_speed_m_per_s"], float(r["max_speed_m_per_s"]),
                                   delta=1e-5 * float(r["max_speed_m_per_s"]))
            self.assertFalse(c["paper_column"])
            self.assertIn("the section's width is 20 mm, the paper's column 60 mm", c["paper_column_note"])
            self.assertEqual(c["paper"], [])
        with open(os.path.join(SWEEP, "report.md")) as f:
            md = f.read()
        for r in self.rows:
            self.assertIn(f"[{r['case']}]({r['case']}/report.md)", md)
        self.assertIn("The comparison with the paper does not apply: no case is the paper's column", md)
        for number in ("| 1.68 |", "| 1.99 |", "| 0.142 |", "| 0.336 |"):
            self.assertNotIn(number, md)


@unittest.skipUnless(REPORT and RUN, "LBDEM_POST_REPORT and LBDEM_POST_RUN not set")
class BadInputs(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="lbdem_report_bad_")
        self.addCleanup(shutil.rmtree, self.tmp, True)

    def refused(self, pattern, *args):
        r = report(*args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertRegex(lines[0], pattern)
        return lines[0]

    def test_neither_run_nor_sweep(self):
        self.refused(f"^report: {re.escape(self.tmp)}: neither a run folder .* nor a sweep folder", self.tmp)
        self.refused("nope: no such folder", os.path.join(self.tmp, "nope"))

    def test_missing_fields(self):
        d = copy_run(RUN, os.path.join(self.tmp, "run"), h5=False)
        self.refused("no fields: neither fields_<step>.h5 nor fields.pvd", d)
        shutil.copy(os.path.join(RUN, "fields.pvd"), d)  # the collection without its files
        self.refused(r"fields_\d+\.vti: missing", d)

    def test_malformed_measured(self):
        d = copy_run(RUN, os.path.join(self.tmp, "run"))
        bad = os.path.join(self.tmp, "m.csv")
        with open(bad, "w") as f:
            f.write("speed,percent\n0.1,5\n0.2,five\n")
        self.refused(f"{re.escape(bad)}: line 3: ", d, "--measured", bad)
        self.refused("missing.csv: cannot read", d, "--measured", os.path.join(self.tmp, "missing.csv"))
        self.refused("--bins: 0", d, "--bins", "0")
        self.refused("cannot open the image", d, "--image", os.path.join(self.tmp, "none.png"))

    def test_sweep_with_missing_and_failed_cases(self):
        s = os.path.join(self.tmp, "sweep")
        copy_run(RUN, os.path.join(s, "good"))
        header = "case,status,rate_ml_per_s,target_porosity\n"
        with open(os.path.join(s, "sweep.csv"), "w") as f:
            f.write("# made up\n" + header + "good,0,,\ngone,0,,\n")
        self.refused(r"sweep/gone: missing: the case folder of 'gone'", s)
        with open(os.path.join(s, "sweep.csv"), "w") as f:
            f.write("# made up\n" + header + "good,0,,\nfailed,1,,\n")
        r = report(s)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(s, "report.md")) as f:
            self.assertIn("Skipped: `failed` (status 1 in sweep.csv)", f.read())
        with open(os.path.join(s, "sweep.csv"), "w") as f:
            f.write("# made up\n" + header + "failed,1,,\n")
        self.refused("sweep.csv: no case to report", s)


if __name__ == "__main__":
    unittest.main()
