#!/usr/bin/python3
"""The velocity written inside the particles (docs/outputs.md, "The velocity inside a particle").

solid_velocity.py LBDEM CASES SCRATCH

A cell wholly inside a particle (solid_fraction 1) is solid, and lbdem writes there the particle's
own velocity, V + omega x r at the cell centre; a partly covered cell keeps the fluid's. Checked
with h5py on the HDF5 fields and with VTK's reader on the .vti of the same step:
  - the fixed spheres of cases/fixed_bed3d.toml and the fixed disks of cases/fixed_bed.toml: zero
    in every solid cell, exactly (it was 1-1.8e-5 m/s, ~3 % of the maximum, at the spheres'
    centres), while the fluid moves;
  - the sphere settling with LIGGGHTS (cases/settling_sphere.toml): its velocity in every solid
    cell, to round-off, against the velocity and angular velocity of the particle file of the same
    step; and output.vtk = false keeps the particle files (they hold the loads at every output).
"""
import glob
import json
import os
import subprocess
import sys

import h5py
import numpy as np

lbdem, cases, scratch = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(case, out, *sets):
    cmd = [lbdem, "run", os.path.join(cases, case), "--out", out, "--overwrite", "--quiet"]
    if sets:
        cmd += ["--set", *sets]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"solid_velocity.py: {case} exited {r.returncode}")


def last_fields(out):
    return sorted(glob.glob(os.path.join(out, "fields_*.h5")))[-1]


# Fixed beds, 3D and 2D: zero inside the solid, the fluid moving.
for case, sets in (("fixed_bed3d.toml", ()), ("fixed_bed.toml", ("run.max_steps=3000",))):
    out = os.path.join(scratch, "solid_velocity_" + case.replace(".toml", ""))
    run(case, out, "output.hdf5=true", *sets)
    with h5py.File(last_fields(out), "r") as f:
        v = f["velocity"][...]
        eps = f["solid_fraction"][...]
    speed = np.linalg.norm(v, axis=-1)
    solid = eps >= 1 - 1e-12
    check(solid.sum() > 100, f"{case}: {solid.sum()} cells wholly inside the particles")
    check(float(speed[solid].max()) == 0.0,
          f"{case}: speed in the solid {speed[solid].max():.3e} m/s (fixed particles: 0)")
    check(float(speed[eps == 0].max()) > 0.0, f"{case}: fluid speed {speed[eps == 0].max():.3e} m/s")
    # The .vti the user opens in ParaView carries the same field.
    vti = last_fields(out).replace(".h5", ".vti")
    check(os.path.exists(vti), f"{case}: {os.path.basename(vti)} written beside the HDF5 fields")
    if os.path.exists(vti):
        from vtkmodules.vtkIOXML import vtkXMLImageDataReader
        from vtkmodules.util.numpy_support import vtk_to_numpy
        reader = vtkXMLImageDataReader()
        reader.SetFileName(vti)
        reader.Update()
        cells = reader.GetOutput().GetCellData()
        vv = vtk_to_numpy(cells.GetArray("velocity"))
        ee = vtk_to_numpy(cells.GetArray("solid_fraction"))
        check(float(np.abs(vv[ee >= 1 - 1e-12]).max()) == 0.0, f"{case}: the .vti's solid cells at rest")

# A sphere settling with LIGGGHTS: its rigid motion in its solid cells; particle files kept
# without VTK output.
out = os.path.join(scratch, "solid_velocity_settling")
run("settling_sphere.toml", out, "run.end_time=0.05", "output.vtk=false", "output.hdf5=true")
fields = last_fields(out)
step = os.path.basename(fields)[len("fields_"):-len(".h5")]
vtp = os.path.join(out, f"particles_{step}.vtp")
check(os.path.exists(vtp), f"output.vtk = false keeps particles_{step}.vtp")
if failures:
    sys.exit(f"solid_velocity.py: {len(failures)} failed")
summary = json.load(open(os.path.join(out, "summary.json")))
dx = summary["units"]["dx_m"]
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
reader = vtkXMLPolyDataReader()
reader.SetFileName(vtp)
reader.Update()
poly = reader.GetOutput()
centre = vtk_to_numpy(poly.GetPoints().GetData())[0]
data = poly.GetPointData()
V = vtk_to_numpy(data.GetArray("velocity"))[0]
W = vtk_to_numpy(data.GetArray("omega"))[0]
check(abs(V[2]) > 1e-5, f"the sphere settles: v_z = {V[2]:.3e} m/s")
with h5py.File(fields, "r") as f:
    v = f["velocity"][...]
    eps = f["solid_fraction"][...]
nz, ny, nx = eps.shape
z, y, x = np.nonzero(eps >= 1 - 1e-12)
r = np.stack([(x + 0.5) * dx, (y + 0.5) * dx, (z + 0.5) * dx], axis=1) - centre
expected = V + np.cross(W, r)
error = np.abs(v[z, y, x] - expected).max()
check(len(z) > 50 and error <= 1e-12 * max(1e-3, np.abs(V).max()),
      f"{len(z)} solid cells of the settling sphere at V + omega x r to {error:.1e} m/s")

if failures:
    sys.exit(f"solid_velocity.py: {len(failures)} failed")
print("solid_velocity.py: passed")
