#!/usr/bin/python3
"""voxel_bed.py LBDEM MPIEXEC CASES SCRATCH: a bed taken straight from a scan's voxels.

packing.source = "voxels" (coupling/bed/voxel_bed.h) on stacks written here with nibabel, not by
lbdem: cases/fixed_bed3d.toml's 15 spheres at their hydraulic radii (0.8 r), as a segmented scan
shows them (solid where a voxel's centre is inside a sphere), at 2 and 4 voxels per lattice
spacing. Checked:
  - the permeability (the outlet flux at the same pressure drop) of the voxel bed against the
    sphere bed's at the same lattice: within 2 % at 2 voxels per spacing (the binarised surface
    lies up to half a voxel off the sphere's, a quarter of a node here: -0.95 % measured), and
    closer at 4 than at 2 (the staircase's error falls as the voxels shrink: -0.14 %);
  - porosity_scan is the stack's own (1 - solid voxels / voxels, counted here), and the lattice
    holds the same solid volume (porosity_lattice) to float rounding: the resampling conserves it;
  - levels = "solid_fraction" on a float stack of each lattice cell's share of the fine binary
    voxels (the mean of its 4 x 4 x 4) gives the 4-voxel run's flux bit for bit (both are the
    same k/64 fractions);
  - the solid dark (255 - levels, packing.solid_is_dark = true) gives the bright run's flux bit
    for bit;
  - 2 ranks give 1 rank's flux bit for bit; a run stopped at step 1000 and restarted ends where
    the uninterrupted run does, bit for bit;
  - a tracer through the voxel bed: its pore volume is porosity_lattice times the box's volume,
    and the pulse comes out (recovered fraction over 0.99);
  - a stack with no solid, one with no pore, and one wider than the domain are refused (exit 2,
    one line naming the stack).
"""
import json
import os
import subprocess
import sys

import nibabel
import numpy as np

lbdem, mpiexec, cases, scratch = sys.argv[1:5]
os.makedirs(scratch, exist_ok=True)
failures = []
BOX = (0.008, 0.008, 0.016)  # cases/fixed_bed3d.toml
DX = 2.5e-4
RATIO = 0.8                  # particles.hydraulic_radius_ratio


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(case, out, *sets, ranks=1, restart=None, expect=0):
    cmd = [lbdem, "run", os.path.join(cases, case), "--out", out, "--overwrite", "--quiet"]
    if ranks > 1:
        cmd = [mpiexec, "-n", str(ranks)] + cmd
    if restart:
        cmd = [c for c in cmd if c != "--overwrite"] + ["--restart", restart]
    if sets:
        cmd += ["--set", *sets]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != expect:
        print(r.stdout, r.stderr)
        sys.exit(f"voxel_bed.py: {' '.join(cmd)} exited {r.returncode}, expected {expect}")
    if expect:
        return r.stderr
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def spheres():
    rows = []
    with open(os.path.join(cases, "fixed_bed3d_particles.csv")) as f:
        for line in f:
            if line.strip() and line[0].isdigit():
                rows.append([float(v) for v in line.split(",")[1:5]])
    return rows


def binary(voxel):
    """The spheres of R_h as a segmented scan: voxel (i, j, k) solid where its centre is inside."""
    n = [int(round(b / voxel)) for b in BOX]
    c = [(np.arange(m) + 0.5) * voxel for m in n]
    solid = np.zeros(n, dtype=bool)
    for x, y, z, r in spheres():
        rh = RATIO * r
        solid |= ((c[0][:, None, None] - x) ** 2 + (c[1][None, :, None] - y) ** 2 +
                  (c[2][None, None, :] - z) ** 2) < rh * rh
    return solid


def save(levels, voxel, name):
    path = os.path.join(scratch, name)
    image = nibabel.Nifti1Image(levels, np.diag([voxel * 1e3] * 3 + [1]))
    image.header.set_zooms([voxel * 1e3] * 3)
    image.header.set_xyzt_units("mm")
    nibabel.save(image, path)
    return path


def flux(summary):
    return summary["outlet_flux_m3_per_s"]


CASE = "fixed_bed_voxels3d.toml"
spheres_run = run("fixed_bed3d.toml", os.path.join(scratch, "voxel_spheres"))
q_spheres = flux(spheres_run)

stacks, errors, fluxes = {}, {}, {}
for per_dx in (2, 4):
    voxel = DX / per_dx
    solid = binary(voxel)
    stacks[per_dx] = solid
    path = save((solid * 255).astype(np.uint8), voxel, f"voxels_{per_dx}.nii.gz")
    s = run(CASE, os.path.join(scratch, f"voxel_bed_{per_dx}"), f"packing.image={path}")
    fluxes[per_dx] = flux(s)
    errors[per_dx] = flux(s) / q_spheres - 1
    check(abs(errors[per_dx]) < 0.02 if per_dx == 2 else True,
          f"{per_dx} voxels per dx: permeability {errors[per_dx]:+.4%} from the sphere bed's")
    pk = s["packing"]
    scan = 1 - solid.mean()
    check(abs(pk["porosity_scan"] - scan) < 1e-7,
          f"{per_dx} voxels per dx: porosity_scan {pk['porosity_scan']:.7f}, the stack's {scan:.7f}")
    check(abs(pk["porosity_lattice"] - pk["porosity_scan"]) < 1e-6,
          f"{per_dx} voxels per dx: porosity_lattice {pk['porosity_lattice']:.7f} holds the "
          f"scan's solid")
    if per_dx == 2:
        q2 = flux(s)
        dark = save((255 - solid * 255).astype(np.uint8), voxel, "voxels_2_dark.nii.gz")
        d = run(CASE, os.path.join(scratch, "voxel_bed_dark"), f"packing.image={dark}",
                "packing.solid_is_dark=true")
        check(flux(d) == q2, f"solid dark: flux {flux(d):.12e} against bright {q2:.12e}")
        two = run(CASE, os.path.join(scratch, "voxel_bed_ranks"), f"packing.image={path}",
                  ranks=2)
        check(flux(two) == q2, f"2 ranks: flux {flux(two):.12e} against 1 rank's {q2:.12e}")
        part = os.path.join(scratch, "voxel_bed_part")
        run(CASE, part, f"packing.image={path}", "run.max_steps=1000")
        cont = run(CASE, part, f"packing.image={path}", "run.max_steps=32000", restart=part)
        check(flux(cont) == q2 and cont["steps"] == s["steps"],
              f"restarted at step 1000: {cont['steps']} steps, flux {flux(cont):.12e} against "
              f"{s['steps']}, {q2:.12e}")
        tracer = run(CASE, os.path.join(scratch, "voxel_bed_tracer"), f"packing.image={path}",
                     "tracer.side=front", "tracer.diffusivity=2e-8", "tracer.pulse_duration=20")
        t = tracer["tracer"]
        pore = pk["porosity_lattice"] * BOX[0] * BOX[1] * BOX[2]
        check(abs(t["pore_volume_m3"] / pore - 1) < 1e-6,
              f"tracer: pore volume {t['pore_volume_m3']:.6e} m^3, the lattice's {pore:.6e}")
        check(t["recovered_fraction"] > 0.99,
              f"tracer: recovered fraction {t['recovered_fraction']:.5f}")
check(abs(errors[4]) < abs(errors[2]),
      f"closer at 4 voxels per dx ({errors[4]:+.4%}) than at 2 ({errors[2]:+.4%})")

# The same fractions as solid fractions of voxels of dx: each the mean of its 64 fine voxels.
fine = stacks[4].astype(np.float32)
n = [m // 4 for m in fine.shape]
share = fine.reshape(n[0], 4, n[1], 4, n[2], 4).mean(axis=(1, 3, 5)).astype(np.float32)
path = save(share, DX, "voxels_fraction.nii")
s = run(CASE, os.path.join(scratch, "voxel_bed_fraction"), f"packing.image={path}",
        "packing.levels=solid_fraction")
q4 = fluxes[4]
check(flux(s) == q4,
      f"levels = solid_fraction: flux {flux(s):.12e} against the 4-voxel stack's {q4:.12e}")

# Refused: no solid, no pore, wider than the domain.
for name, levels, voxel, pattern in (
        ("empty", np.zeros((32, 32, 64), np.uint8), DX, "no solid"),
        ("full", np.full((32, 32, 64), 255, np.uint8), DX, "no pore"),
        ("wide", (stacks[2] * 255).astype(np.uint8), DX, "beyond the domain")):
    path = save(levels, voxel, f"voxels_{name}.nii.gz")
    err = run(CASE, os.path.join(scratch, f"voxel_bed_{name}"), f"packing.image={path}",
              "packing.threshold=0.5" if name != "wide" else "packing.levels=threshold",
              expect=2)
    lines = [l for l in err.splitlines() if l.strip()]
    check(len(lines) == 1 and pattern in lines[0] and path in lines[0],
          f"{name} stack refused: {lines[-1] if lines else '(nothing)'}")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all passed")
