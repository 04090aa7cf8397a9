"""ParaView, the real client, on a 3D run: cases/duct3d.toml's fields.pvd (a .pvti of pieces split
along z when the run had several ranks) opened with ParaView's own reader: a 3D image of the
duct's extent with one cell per node, the documented arrays and units, and the axial speed at the
duct's centre against the analytic series for a square duct.

Environment: LBDEM_POST_RUN (the duct run's folder).
"""
import json
import math
import os
import subprocess
import unittest

RUN = os.environ.get("LBDEM_POST_RUN", "")
HERE = os.path.dirname(os.path.abspath(__file__))
PVPYTHON = os.path.normpath(os.path.join(HERE, "..", "..", "postprocess", "pvpython"))


def centre_speed(g, mu, a):
    """Axial speed at the centre of a square duct of half-width a under a pressure gradient g:
    u_c = 16 g a^2 / (mu pi^3) sum over odd n of (-1)^((n-1)/2) (1 - 1 / cosh(n pi / 2)) / n^3."""
    s = sum((-1) ** ((n - 1) // 2) * (1.0 - 1.0 / math.cosh(n * math.pi / 2)) / n**3 for n in range(1, 400, 2))
    return 16.0 * g * a * a / (mu * math.pi**3) * s


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class ParaViewReadsTheDuct(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        env = dict(os.environ)
        env.pop("DISPLAY", None)
        cls.run_pv = subprocess.run([PVPYTHON, os.path.join(HERE, "pv_arrays.py"), RUN], capture_output=True,
                                    text=True, timeout=180, env=env)
        line = [x for x in cls.run_pv.stdout.splitlines() if x.startswith("pv_arrays: ")]
        cls.seen = json.loads(line[-1][len("pv_arrays: "):])["fields"] if line else None
        with open(os.path.join(RUN, "summary.json")) as f:
            cls.summary = json.load(f)

    def test_a_3d_image_of_the_duct(self):
        self.assertIsNotNone(self.seen, self.run_pv.stdout[-2000:] + self.run_pv.stderr[-2000:])
        lat = self.summary["lattice"]
        dx = self.summary["units"]["dx_m"]
        self.assertEqual(self.seen["class"], "vtkImageData")
        self.assertEqual(self.seen["cells"], lat["nx"] * lat["ny"] * lat["nz"])
        expected = [0.0, lat["nx"] * dx, 0.0, lat["ny"] * dx, 0.0, lat["nz"] * dx]
        for got, want in zip(self.seen["bounds"], expected):
            self.assertAlmostEqual(got, want, delta=1e-9)

    def test_documented_arrays_and_units(self):
        arrays = self.seen["arrays"]
        for name, comps in [("velocity", 3), ("speed", 1), ("pressure", 1), ("density", 1), ("solid_fraction", 1)]:
            self.assertIn(name, arrays)
            self.assertEqual(arrays[name]["components"], comps, name)
            self.assertEqual(arrays[name]["tuples"], self.seen["cells"], name)
        self.assertEqual(self.seen["field_data"].get("velocity_units"), "m/s")
        self.assertEqual(self.seen["field_data"].get("pressure_units"), "Pa (gauge)")

    def test_centre_speed_against_the_series(self):
        # The duct of cases/duct3d.toml: 0.02 Pa over the 19.75 mm between the first and last node
        # planes, half-width 2.5 mm, water. The nodes nearest the axis sit half a spacing off it
        # in y and z (an even number of nodes across): u there is below u_c by about
        # (pi dx / 2 h)^2 / 2 ~ 0.8 % for 20 nodes across; 2 % covers that and the scheme's error.
        dx = self.summary["units"]["dx_m"]
        g = 0.02 / (0.02 - dx)
        uc = centre_speed(g, 1e-3, 2.5e-3)
        self.assertLess(abs(self.seen["arrays"]["speed"]["max"] / uc - 1.0), 0.02)


if __name__ == "__main__":
    unittest.main()
