#!/usr/bin/python3
"""Checks a 3D snapshot written by test_field_output_3d as h5py sees it: datasets of shape
[nz][ny][nx] (density) and [nz][ny][nx][3] (velocity) holding x + 100 y + 10000 z + 0.25 c +
0.125 f exactly. Exit status 0 when it does, 1 when not, 77 when h5py is missing."""
import sys

try:
    import h5py
    import numpy as np
except ImportError:
    sys.exit(77)

NX, NY, NZ = 6, 5, 8


def expected(components, field):
    """The pattern of the test at every node, indexed [z][y][x][c]."""
    z, y, x, c = np.meshgrid(np.arange(NZ), np.arange(NY), np.arange(NX), np.arange(components),
                             indexing="ij")
    return x + 100.0 * y + 10000.0 * z + 0.25 * c + 0.125 * field


def main(path):
    with h5py.File(path, "r") as f:
        ok = int(f.attrs["nz"]) == NZ and int(f.attrs["nx"]) == NX and int(f.attrs["ny"]) == NY
        density, velocity = f["density"][...], f["velocity"][...]
    ok = ok and density.shape == (NZ, NY, NX) and velocity.shape == (NZ, NY, NX, 3)
    ok = ok and np.array_equal(density, expected(1, 0)[..., 0])
    ok = ok and np.array_equal(velocity, expected(3, 1))
    # A known node read by index, as a user would: (x, y, z) = (4, 3, 6), component 2.
    ok = ok and velocity[6, 3, 4, 2] == 4 + 300 + 60000 + 0.5 + 0.125
    print("ok" if ok else "mismatch")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
