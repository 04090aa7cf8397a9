#!/usr/bin/python3
"""clump_bed.py LBDEM CASES SCRATCH: a fixed bed with a clump, through the command line.

cases/fixed_bed3d.toml's box with a particle file of a doublet (two touching spheres sharing
clump 0) and a lone sphere (clump -1):
  - summary.json's clumps: the doublet's centre midway, its force the sum of its spheres' and its
    torque about the centre their torques plus their forces' moments from R_h of the way out
    (recomputed here from the particles' own figures);
  - the checkpoint's particles.csv keeps the clump column, and a run stopped at step 2000 and
    restarted ends with the uninterrupted run's loads, bit for bit;
  - the doublet's spheres stay one body at R_h: the fluid sees them touch (the cells at their
    contact point more than half solid, 0.91 measured, where two spheres shrunk each about its own
    centre would leave 0.4 r, two cells, of fluid between them).
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np

lbdem, cases, scratch = sys.argv[1:4]
os.makedirs(scratch, exist_ok=True)
failures = []
R, RH = 0.0012, 0.8


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(out, *sets, restart=None):
    cmd = [lbdem, "run", os.path.join(cases, "fixed_bed3d.toml"), "--out", out, "--quiet",
           "--set", f"particles.file={bed}", "output.hdf5=true", *sets]
    cmd += ["--restart", restart] if restart else ["--overwrite"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        print(r.stdout, r.stderr)
        sys.exit(f"clump_bed.py: {' '.join(cmd)} exited {r.returncode}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


bed = os.path.join(scratch, "clump_bed.csv")
with open(bed, "w") as f:
    f.write("id,x,y,z,r,clump\n"
            f"1,0.0028,0.004,0.008,{R},0\n2,{0.0028 + 2 * R},0.004,0.008,{R},0\n"
            "3,0.004,0.004,0.004,0.001,-1\n")
full = run(os.path.join(scratch, "clump_full"))
clumps = full["clumps"]
check(len(clumps) == 1 and clumps[0]["particles"] == [1, 2], f"one clump of particles 1 and 2")
c = clumps[0]
centre = np.array([0.0028 + R, 0.004, 0.008])
check(np.allclose(c["centre_m"], centre, rtol=0, atol=1e-15), f"centre {c['centre_m']}")
parts = [p for p in full["particles"] if p["id"] in (1, 2)]
force = sum(np.array(p["force_N"]) for p in parts)
torque = sum(np.array(p["torque_N_m"]) + np.cross(RH * (np.array(p["position_m"]) - centre),
                                                   p["force_N"]) for p in parts)
check(np.allclose(c["force_N"], force, rtol=1e-12, atol=0), f"force {c['force_N']}")
scale = np.abs(force).max() * R
check(np.allclose(c["torque_N_m"], torque, rtol=0, atol=1e-12 * scale),
      f"torque {c['torque_N_m']} against {torque.tolist()}")

part = os.path.join(scratch, "clump_part")
run(part, "run.max_steps=2000")
with open(os.path.join(part, "checkpoint_00002000", "particles.csv")) as f:
    header = [l for l in f if not l.startswith("#")][0].strip()
check(header.endswith(",clump"), f"the checkpoint's particle file: {header}")
cont = run(part, restart=part)
check(cont["steps"] == full["steps"] and cont["clumps"] == full["clumps"],
      f"restarted: {cont['steps']} steps, clumps as the uninterrupted run's")

# The contact point, midway between the spheres, a corner of 8 cells: more than half solid at
# R_h about the clump's centre; none at R_h about each sphere's own.
last = sorted(n for n in os.listdir(os.path.join(scratch, "clump_full")) if n.endswith(".h5"))[-1]
with h5py.File(os.path.join(scratch, "clump_full", last)) as f:
    eps = f["solid_fraction"][...]
dx = full["units"]["dx_m"]
i, j, k = (int(v / dx) for v in centre)
around = eps[k - 1:k + 1, j - 1:j + 1, i - 1:i + 1]
check(around.min() > 0.5, f"solid_fraction at the contact point {around.min():.3f} (one body)")
if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("all passed")
