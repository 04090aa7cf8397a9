#!/usr/bin/python3
"""Pictures of a run: the speed field with the particles outlined (as in Figs. 8, 9 and 11 of
the paper), from the run folder's last fields_<step>.h5 and summary.json.

    postprocess/plot_fields.py RUN_DIR [--out speed.png]

Reads what lbdem wrote and recomputes no physics: speed in m/s, positions in m. Runs with
Debian's python3 (numpy, h5py, matplotlib).
"""
import argparse
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--out", default=None, help="PNG to write (default RUN_DIR/speed.png)")
    args = parser.parse_args()
    fields = sorted(glob.glob(os.path.join(args.run_dir, "fields_*.h5")))
    if not fields:
        sys.exit(f"plot_fields: no fields_*.h5 in {args.run_dir} (was output.hdf5 off?)")
    with h5py.File(fields[-1], "r") as f:
        speed = f["speed"][...]
        dx = float(f.attrs["dx"])
        time = float(f.attrs["time"])
        units = f["speed"].attrs["units"]
        if isinstance(units, bytes):
            units = units.decode()
    ny, nx = speed.shape
    summary = {}
    summary_path = os.path.join(args.run_dir, "summary.json")
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)

    fig, ax = plt.subplots(figsize=(4.0 * nx / max(nx, ny) + 1.5, 4.0 * ny / max(nx, ny) + 0.5), dpi=150)
    image = ax.imshow(speed * 100.0, origin="lower", extent=(0, nx * dx, 0, ny * dx), cmap="jet",
                      interpolation="nearest")
    for p in summary.get("particles", []):
        x, y = p["position_m"]
        ax.add_patch(Circle((x, y), p["hydraulic_radius_m"], fill=False, lw=0.5, color="white"))
    bar = fig.colorbar(image, ax=ax, shrink=0.85)
    bar.set_label(f"speed [cm/s] (file: {units})")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = f"t = {time:.4g} s"
    if "max_speed_m_per_s" in summary:
        title += f", max {100 * summary['max_speed_m_per_s']:.3g} cm/s"
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    out = args.out or os.path.join(args.run_dir, "speed.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, out)
    print(f"plot_fields: wrote {out}")


if __name__ == "__main__":
    main()
