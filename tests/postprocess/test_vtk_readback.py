"""lbdem's VTK files read back with VTK's own readers, checked against the HDF5 file of the same
step and against summary.json: what ParaView will show is what lbdem computed.

Environment: LBDEM_POST_RUN, a run folder with fields.pvd (.vti for one rank, .pvti and its
pieces for several), particles.pvd (.vtp), fields_<step>.h5 and summary.json.
"""
import glob
import json
import os
import re
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

RUN = os.environ.get("LBDEM_POST_RUN", "")
ARRAYS = ("velocity", "speed", "pressure", "density", "solid_fraction")


def collection(pvd):
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection", pvd
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(pvd), d.get("file"))) for d in root.iter("DataSet")]


def step_of(path):
    return int(re.search(r"_(\d+)\.\w+$", path).group(1))


def read_image(path):
    reader = vtk.vtkXMLPImageDataReader() if path.endswith(".pvti") else vtk.vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def read_poly(path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class FieldsReadBack(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(os.path.join(RUN, "summary.json")) as f:
            cls.summary = json.load(f)
        cls.sets = collection(os.path.join(RUN, "fields.pvd"))

    def test_every_step_matches_its_hdf5_file(self):
        self.assertGreaterEqual(len(self.sets), 2)
        ranks = self.summary["parallel"]["ranks"]
        for time, path in self.sets:
            with self.subTest(file=os.path.basename(path)):
                self.assertTrue(path.endswith(".pvti" if ranks > 1 else ".vti"), path)
                with h5py.File(os.path.join(RUN, f"fields_{step_of(path):08d}.h5"), "r") as h5:
                    nx, ny, dx = int(h5.attrs["nx"]), int(h5.attrs["ny"]), float(h5.attrs["dx"])
                    self.assertAlmostEqual(time, float(h5.attrs["time"]), delta=1e-12 * max(1.0, time))
                    image = read_image(path)
                    self.assertEqual(image.GetExtent(), (0, nx, 0, ny, 0, 0))
                    self.assertEqual(image.GetNumberOfCells(), nx * ny)
                    self.assertEqual(image.GetOrigin(), (0.0, 0.0, 0.0))
                    self.assertAlmostEqual(image.GetSpacing()[0], dx, delta=1e-15 * dx)
                    self.assertAlmostEqual(image.GetSpacing()[1], dx, delta=1e-15 * dx)
                    cd = image.GetCellData()
                    for name in ARRAYS:
                        a = cd.GetArray(name)
                        self.assertIsNotNone(a, name)
                        v = vtk_to_numpy(a).astype(float)
                        ref = h5[name][...]
                        v = v.reshape(ref.shape)  # VTK cells run x fastest, then y: [ny][nx]
                        scale = max(1e-300, float(np.abs(ref).max()))
                        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * scale, err_msg=name)
                    vel = vtk_to_numpy(cd.GetArray("velocity")).astype(float)
                    speed = vtk_to_numpy(cd.GetArray("speed")).astype(float)
                    self.assertEqual(vel.shape, (nx * ny, 3))
                    self.assertTrue(np.all(vel[:, 2] == 0.0))
                    np.testing.assert_allclose(speed, np.hypot(vel[:, 0], vel[:, 1]), rtol=0,
                                               atol=1e-12 * max(1e-300, speed.max()))
                    if ranks > 1:  # the pieces the .pvti names exist, one per rank
                        pieces = ET.parse(path).getroot().iter("Piece")
                        sources = [p.get("Source") for p in pieces]
                        self.assertEqual(len(sources), ranks)
                        for s in sources:
                            self.assertTrue(os.path.isfile(os.path.join(RUN, s)), s)

    def test_last_step_matches_summary(self):
        time, path = max(self.sets, key=lambda s: step_of(s[1]))
        self.assertEqual(step_of(path), self.summary["steps"])
        self.assertAlmostEqual(time, self.summary["physical_time_s"], delta=1e-9)
        speed = vtk_to_numpy(read_image(path).GetCellData().GetArray("speed"))
        sf = vtk_to_numpy(read_image(path).GetCellData().GetArray("solid_fraction"))
        vmax = self.summary["max_speed_m_per_s"]
        self.assertAlmostEqual(float(speed[sf < 1].max()), vmax, delta=1e-12 * vmax)


@unittest.skipUnless(RUN, "LBDEM_POST_RUN not set")
class ParticlesReadBack(unittest.TestCase):
    def test_particles_match_summary(self):
        with open(os.path.join(RUN, "summary.json")) as f:
            summary = json.load(f)
        parts = summary["particles"]
        sets = collection(os.path.join(RUN, "particles.pvd"))
        fields = collection(os.path.join(RUN, "fields.pvd"))
        self.assertEqual([t for t, _ in sets], [t for t, _ in fields])  # one particle file per field step
        self.assertEqual(len(sets), len(glob.glob(os.path.join(RUN, "particles_*.vtp"))))
        for time, path in sets:
            poly = read_poly(path)
            self.assertEqual(poly.GetNumberOfPoints(), len(parts), path)
            self.assertEqual(poly.GetNumberOfVerts(), len(parts), path)
        _, last = max(sets, key=lambda s: step_of(s[1]))
        self.assertEqual(step_of(last), summary["steps"])
        poly = read_poly(last)
        pd = poly.GetPointData()
        pts = vtk_to_numpy(poly.GetPoints().GetData()).astype(float)
        ids = vtk_to_numpy(pd.GetArray("id")).astype(int)
        self.assertEqual(sorted(ids), sorted(p["id"] for p in parts))
        by_id = {p["id"]: p for p in parts}
        checks = {"radius": "radius_m", "hydraulic_radius": "hydraulic_radius_m", "velocity": "velocity_m_per_s",
                  "omega": "omega_rad_per_s", "force": "force_N_per_m", "torque": "torque_N"}
        arrays = {k: vtk_to_numpy(pd.GetArray(k)).astype(float) for k in checks}
        for n, pid in enumerate(ids):
            p = by_id[pid]
            np.testing.assert_allclose(pts[n, :2], p["position_m"], rtol=1e-14, atol=0)
            self.assertEqual(pts[n, 2], 0.0)
            for k, key in checks.items():
                v = np.atleast_1d(arrays[k][n])
                ref = np.atleast_1d(np.asarray(p[key], float))
                np.testing.assert_allclose(v[: len(ref)], ref, rtol=1e-12, atol=1e-300, err_msg=f"{pid} {k}")
        rh = summary["immersed_boundary"]["hydraulic_radius_ratio"]
        np.testing.assert_allclose(arrays["hydraulic_radius"], rh * arrays["radius"], rtol=1e-14)


if __name__ == "__main__":
    unittest.main()
