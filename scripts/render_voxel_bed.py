#!/usr/bin/python3
"""render_voxel_bed.py PARTICLES OUT.nii.gz --box LX LY LZ --voxel S [--radius-ratio F]

Renders a particle file's spheres (id,x,y,z,r in metres, lbdem's particle file) into a binary
8-bit NIfTI stack, as a segmented scan of that bed would be: a voxel is solid (255) where its
centre lies inside a sphere of radius F r (F = 0.8 by default: the hydraulic radius the fluid
sees, particles.hydraulic_radius_ratio), pore (0) elsewhere. Voxel (i, j, k) spans
[i s, (i + 1) s] x ... from the box's corner (0, 0, 0), i along x; the voxel size goes into the
header in millimetres, as NIfTI readers expect. Prints the stack's size and solid fraction.

cases/fixed_bed3d_voxels.nii.gz is this script's output for cases/fixed_bed3d_particles.csv:
    scripts/render_voxel_bed.py cases/fixed_bed3d_particles.csv cases/fixed_bed3d_voxels.nii.gz \\
        --box 0.008 0.008 0.016 --voxel 1.25e-4
"""
import argparse
import sys

import nibabel
import numpy as np


def spheres(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#") or line[0].isalpha():
                continue
            rows.append([float(v) for v in line.split(",")[1:5]])
    return np.array(rows)


def render(balls, box, voxel, ratio):
    n = [int(round(b / voxel)) for b in box]
    centres = [(np.arange(m) + 0.5) * voxel for m in n]
    solid = np.zeros(n, dtype=bool)  # indexed [i, j, k]: x, y, z
    for x, y, z, r in balls:
        rh = ratio * r
        lo = [max(0, int(np.floor((c - rh) / voxel))) for c in (x, y, z)]
        hi = [min(m, int(np.ceil((c + rh) / voxel)) + 1) for c, m in zip((x, y, z), n)]
        cx, cy, cz = (centres[a][lo[a]:hi[a]] for a in range(3))
        d2 = ((cx[:, None, None] - x) ** 2 + (cy[None, :, None] - y) ** 2 +
              (cz[None, None, :] - z) ** 2)
        solid[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] |= d2 < rh * rh
    return solid


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("particles")
    p.add_argument("out")
    p.add_argument("--box", type=float, nargs=3, required=True, metavar=("LX", "LY", "LZ"))
    p.add_argument("--voxel", type=float, required=True)
    p.add_argument("--radius-ratio", type=float, default=0.8)
    a = p.parse_args()
    solid = render(spheres(a.particles), a.box, a.voxel, a.radius_ratio)
    image = nibabel.Nifti1Image((solid * 255).astype(np.uint8), np.diag([a.voxel * 1e3] * 3 + [1]))
    image.header.set_zooms([a.voxel * 1e3] * 3)
    image.header.set_xyzt_units("mm")
    nibabel.save(image, a.out)
    print(f"{a.out}: {solid.shape[0]} x {solid.shape[1]} x {solid.shape[2]} voxels of "
          f"{a.voxel:g} m, solid fraction {solid.mean():.6f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
