#!/usr/bin/python3
"""Pictures of a run: the speed field with the particles outlined (as in Figs. 8, 9 and 11 of
the paper), from the run folder's last fields_<step>.h5 (or fields.pvd) and summary.json; for a
3D run its longitudinal section through the axis (the x-z plane, as postprocess/report draws it).

    postprocess/plot_fields.py RUN_DIR [--out speed.png] [--colormap viridis|cividis|plasma|inferno|magma|jet]

Reads what lbdem wrote and recomputes no physics: speed in m/s, positions in m. Runs with
Debian's python3 (numpy, h5py, matplotlib). The whole analysis of section 5 (distributions,
channel, zones, throats, report) is `postprocess/report RUN_DIR`, which draws this picture too.
The colour map is viridis (perceptually uniform) unless --colormap names another; `--colormap jet`
gives the paper's look. A bad name: one line on stderr, exit status 2.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

from lbdem_post import InputError, geometry, io, plots  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--out", default=None, help="PNG to write (default RUN_DIR/speed.png)")
    parser.add_argument("--colormap", default=plots.DEFAULT_COLORMAP, metavar="NAME",
                        help=f"colour map of the speed: {', '.join(plots.COLORMAPS)} (default "
                             f"{plots.DEFAULT_COLORMAP}; jet is the paper's look)")
    args = parser.parse_args()
    try:
        plots.check_colormap(args.colormap)
    except ValueError as e:
        print(f"plot_fields: --colormap: {e}", file=sys.stderr)
        return 2
    try:
        run = io.load_run(args.run_dir)
    except InputError as e:
        print(f"plot_fields: {e}", file=sys.stderr)
        return 2
    f = run.fields
    title = f"t = {f.time:.4g} s"
    if "max_speed_m_per_s" in run.summary:
        title += f", max {100 * run.summary['max_speed_m_per_s']:.3g} cm/s"
    sec = geometry.of(run).section()  # a 3D run: its x-z plane through the axis
    if f.dim == 3:
        title += f"; the x-z plane at y = {sec.y:.4g} m"
    out = args.out or os.path.join(args.run_dir, "speed.png")
    plots.speed_map(sec.fields, sec.particles, out, title=title,
                    max_label="max" if f.dim == 2 else "max in this plane", cmap=args.colormap)
    print(f"plot_fields: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
