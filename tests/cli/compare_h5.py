#!/usr/bin/python3
"""compare_h5.py A B: every dataset of A is in B with bitwise equal values (exit 1 otherwise)."""
import sys

import h5py
import numpy as np

with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    ok = True
    for name in a:
        x, y = a[name][...], b[name][...] if name in b else None
        same = y is not None and x.shape == y.shape and np.array_equal(x, y)
        diff = "" if same or y is None else f" (max |difference| {np.max(np.abs(x - y)):.3e})"
        print(f"{name} {x.shape}: {'identical' if same else 'DIFFERENT' + diff}")
        ok = ok and same
sys.exit(0 if ok else 1)
