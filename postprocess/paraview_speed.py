"""Render the speed field of an lbdem run with the particles outlined, to PNG, with ParaView.

    pvpython postprocess/paraview_speed.py RUN_DIR [--out speed_paraview.png] [--time T]
                                          [--size 800 1200] [--radius hydraulic_radius|radius]
                                          [--colormap viridis|cividis|plasma|inferno|magma|jet]

Opens RUN_DIR/fields.pvd (one .vti per step, or .pvti with a piece per MPI rank) and, when the
run has particles, RUN_DIR/particles.pvd (.vtp: one vertex per disk with its radius,
hydraulic_radius, velocity, omega, force and torque). Colours the cell array `speed` (m/s) with
the --colormap map (viridis by default, perceptually uniform; `--colormap jet` for the paper's
look, Figs. 8, 9 and 11; another name is refused in one line, exit status 2), draws every disk as
a circle of its hydraulic radius (what the
fluid sees; --radius radius for the contact radius), at the last time step (or the step nearest
--time), and saves the picture. The camera is fitted to the domain's bounds (parallel projection,
the domain filling the picture's height, the colour bar to its right) and each disk is drawn as a
smooth circle (a polyline of --segments points). Prints the domain's place in the picture:
"domain at pixels x0 x1 y0 y1" (columns, rows from the top). A 3D run (more than one cell along z)
is refused, one line on stderr and exit status 2: postprocess/paraview_slice3d.py draws its slice.

Needs ParaView's pvpython (paraview.simple). Run it with `postprocess/pvpython
postprocess/paraview_speed.py RUN_DIR`: that wrapper finds the pvpython scripts/install_deps.sh
installs (Debian 12's python3-paraview conflicts with python3-vtk9, so it is unpacked into
/opt/lbdem-paraview) and, without a display, runs it under a virtual one (xvfb-run -a -s "-screen 0
1920x1600x24 -noreset"; Debian 12's ParaView 5.11 crashes with --force-offscreen-rendering).
"""
import os
import sys

from paraview.simple import ProgrammableFilter, PVDReader, Show

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pv_picture  # noqa: E402 (postprocess/pv_picture.py, beside this script)

# The Programmable Filter's script: one closed polyline of `segments` points per disk, of the radius
# in the point array `radius_array`, about the disk's centre (z = 0).
CIRCLES = """
import math
import vtk
src = self.GetInputDataObject(0, 0)
out = self.GetOutputDataObject(0)
radii = src.GetPointData().GetArray(RADIUS_ARRAY)
pts = vtk.vtkPoints()
lines = vtk.vtkCellArray()
n = SEGMENTS
for i in range(src.GetNumberOfPoints() if radii is not None else 0):
    x, y, _ = src.GetPoint(i)
    r = radii.GetValue(i)
    first = pts.GetNumberOfPoints()
    for k in range(n):
        a = 2.0 * math.pi * k / n
        pts.InsertNextPoint(x + r * math.cos(a), y + r * math.sin(a), 0.0)
    lines.InsertNextCell(n + 1)
    for k in range(n):
        lines.InsertCellPoint(first + k)
    lines.InsertCellPoint(first)
out.SetPoints(pts)
out.SetLines(lines)
"""


def fail(path, message):
    pv_picture.fail("paraview_speed", path, message)


def main():
    p = pv_picture.arguments(__doc__.splitlines()[0], "speed_paraview.png")
    p.add_argument("--segments", type=int, default=256, help="points per circle (default 256)")
    a = p.parse_args()
    pv_picture.check_colormap("paraview_speed", a.colormap)

    fields_pvd, fields, t, info = pv_picture.open_fields("paraview_speed", a.run_dir, a.time)
    bounds = info.GetBounds()  # xmin, xmax, ymin, ymax, zmin, zmax [m]
    extent = info.GetExtent()
    if extent[5] - extent[4] > 1:  # as paraview_slice3d.py tells a 2D run (at most one cell along z)
        fail(fields_pvd, f"a 3D run ({extent[5] - extent[4]} cells along z): this script draws a 2D run's field "
                         "(looking down z it would show the box's top face); postprocess/paraview_slice3d.py draws "
                         "a 3D run's longitudinal slice")
    if "speed" not in fields.CellData.keys():
        fail(fields_pvd, "no cell array 'speed'")
    width, height = bounds[1] - bounds[0], bounds[3] - bounds[2]
    if width <= 0 or height <= 0:
        fail(fields_pvd, f"empty domain (bounds {bounds[:4]})")
    # The domain fills the picture's height less a margin; the colour bar takes pv_picture.BAR pixels
    # on the right. --size W H: the domain fits inside W - BAR by H.
    size, upp = pv_picture.picture_size(width, height, a.size)
    view = pv_picture.render_view(size, t)
    pv_picture.colour_by_speed(Show(fields, view), view, size, a.colormap, "paraview_speed")

    particles_pvd = os.path.join(a.run_dir, "particles.pvd")
    if os.path.isfile(particles_pvd):
        particles = PVDReader(FileName=particles_pvd)
        circles = ProgrammableFilter(Input=particles)
        circles.OutputDataSetType = "vtkPolyData"
        circles.Script = CIRCLES.replace("RADIUS_ARRAY", repr(a.radius)).replace("SEGMENTS",
                                                                                 str(max(8, a.segments)))
        pv_picture.white_lines(Show(circles, view))

    # Camera fitted to the domain: parallel projection, looking down z, the domain centred in the
    # picture's left W - BAR pixels, the colour bar to its right; the domain's pixels (columns from
    # the left, rows from the top), for the caller's checks.
    pixels = pv_picture.fit_camera(view, bounds, 0, 1, [0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], size,
                                   upp, interaction="2D")
    out = a.out or os.path.join(a.run_dir, "speed_paraview.png")
    pv_picture.save("paraview_speed", view, out, t, size, pixels, upp)


if __name__ == "__main__":
    main()
