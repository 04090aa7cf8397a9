"""Render the speed field of an lbdem run with the particles outlined, to PNG, with ParaView.

    pvpython postprocess/paraview_speed.py RUN_DIR [--out speed_paraview.png] [--time T]
                                          [--size 800 1200] [--radius hydraulic_radius|radius]

Opens RUN_DIR/fields.pvd (one .vti per step, or .pvti with a piece per MPI rank) and, when the
run has particles, RUN_DIR/particles.pvd (.vtp: one vertex per disk with its radius,
hydraulic_radius, velocity, omega, force and torque). Colours the cell array `speed` (m/s) with
the Jet map of Figs. 8, 9 and 11, draws every disk as a circle of its hydraulic radius (what the
fluid sees; --radius radius for the contact radius), at the last time step (or the step nearest
--time), and saves the picture. The camera is fitted to the domain's bounds (parallel projection,
the domain filling the picture's height, the colour bar to its right) and each disk is drawn as a
smooth circle (a polyline of --segments points). Prints the domain's place in the picture:
"domain at pixels x0 x1 y0 y1" (columns, rows from the top).

Needs ParaView's pvpython (paraview.simple). Run it with `postprocess/pvpython
postprocess/paraview_speed.py RUN_DIR`: that wrapper finds the pvpython scripts/install_deps.sh
installs (Debian 12's python3-paraview conflicts with python3-vtk9, so it is unpacked into
/opt/lbdem-paraview) and, without a display, runs it under a virtual one (xvfb-run -a -s "-screen 0
1920x1600x24 -noreset"; Debian 12's ParaView 5.11 crashes with --force-offscreen-rendering).
"""
import argparse
import os
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, ProgrammableFilter,
                             PVDReader, Render, SaveScreenshot, Show)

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
    print(f"paraview_speed: {path}: {message}", file=sys.stderr)
    sys.exit(2)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--out", help="PNG to write (default RUN_DIR/speed_paraview.png)")
    p.add_argument("--time", type=float, help="simulated time [s] to show (default: the last step)")
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="picture size in pixels")
    p.add_argument("--radius", choices=("hydraulic_radius", "radius"), default="hydraulic_radius")
    p.add_argument("--segments", type=int, default=256, help="points per circle (default 256)")
    a = p.parse_args()

    fields_pvd = os.path.join(a.run_dir, "fields.pvd")
    if not os.path.isfile(fields_pvd):
        fail(fields_pvd, "missing (was output.vtk off?)")
    fields = PVDReader(FileName=fields_pvd)
    fields.UpdatePipelineInformation()
    values = fields.TimestepValues
    try:
        times = [float(x) for x in values]
    except TypeError:  # a single step comes as a number
        times = [] if values is None else [float(values)]
    t = times[-1] if times else 0.0
    if a.time is not None and times:
        t = min(times, key=lambda x: abs(x - a.time))
    fields.UpdatePipeline(t)
    info = fields.GetDataInformation()
    bounds = info.GetBounds()  # xmin, xmax, ymin, ymax, zmin, zmax [m]
    if "speed" not in fields.CellData.keys():
        fail(fields_pvd, "no cell array 'speed'")
    width, height = bounds[1] - bounds[0], bounds[3] - bounds[2]
    if width <= 0 or height <= 0:
        fail(fields_pvd, f"empty domain (bounds {bounds[:4]})")
    # The domain fills the picture's height less a margin; the colour bar takes `bar` pixels on the
    # right. --size W H: the domain fits inside W - bar by H.
    bar, margin = 150, 0.03
    if a.size:
        size = list(a.size)
    else:
        h = 1200 if height >= width else 800
        size = [int(round(h * width / height)) + bar, h]
    usable_w, usable_h = size[0] - bar, size[1]
    # world units per pixel: the tighter of the two fits
    upp = max(width * (1 + 2 * margin) / max(usable_w, 1), height * (1 + 2 * margin) / usable_h)
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(size)
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView >= 5.10
    except AttributeError:
        pass

    shown = Show(fields, view)
    shown.Representation = "Surface"
    shown.Ambient, shown.Diffuse, shown.Specular = 1.0, 0.0, 0.0  # the map's colours, unshaded
    ColorBy(shown, ("CELLS", "speed"))
    lut = GetColorTransferFunction("speed")
    for preset in ("Jet", "jet", "Rainbow Uniform"):
        if lut.ApplyPreset(preset, True):
            break
    shown.RescaleTransferFunctionToDataRange(False, True)
    shown.SetScalarBarVisibility(view, True)
    try:
        from paraview.simple import GetScalarBar
        sb = GetScalarBar(lut, view)
        sb.Title = "speed [m/s]"
        sb.ComponentTitle = ""
        sb.TitleColor = sb.LabelColor = [0.0, 0.0, 0.0]
        sb.WindowLocation = "Any Location"  # in the `bar` pixels right of the domain
        sb.Orientation = "Vertical"
        sb.Position = [(size[0] - bar + 20) / size[0], 0.1]
        sb.ScalarBarLength = 0.8
        sb.TitleFontSize = sb.LabelFontSize = 16
    except Exception:  # noqa: BLE001 (the bar's looks are optional)
        pass

    particles_pvd = os.path.join(a.run_dir, "particles.pvd")
    if os.path.isfile(particles_pvd):
        particles = PVDReader(FileName=particles_pvd)
        circles = ProgrammableFilter(Input=particles)
        circles.OutputDataSetType = "vtkPolyData"
        circles.Script = CIRCLES.replace("RADIUS_ARRAY", repr(a.radius)).replace("SEGMENTS",
                                                                                 str(max(8, a.segments)))
        outline = Show(circles, view)
        outline.ColorArrayName = ["POINTS", ""]  # a solid colour (ColorBy(rep, None) fails in 5.11)
        outline.AmbientColor = outline.DiffuseColor = [1.0, 1.0, 1.0]
        outline.LineWidth = 2.0

    # Camera fitted to the domain: parallel projection, the domain centred in the picture's left
    # usable_w pixels, the colour bar in the `bar` pixels to its right.
    Render(view)  # paraview.simple resets the camera on a view's first render: set it after
    view.InteractionMode = "2D"
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.5 * usable_h * upp  # half the picture's height, world units
    cx = bounds[0] + 0.5 * width + 0.5 * bar * upp
    cy = 0.5 * (bounds[2] + bounds[3])
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraPosition = [cx, cy, 10.0 * (width + height)]  # (not max(): the filter's script may shadow it)
    view.CameraViewUp = [0.0, 1.0, 0.0]
    Render(view)
    # The domain's pixels (columns from the left, rows from the top), for the caller's checks.
    x0 = 0.5 * size[0] + (bounds[0] - cx) / upp
    x1 = 0.5 * size[0] + (bounds[1] - cx) / upp
    y0 = 0.5 * size[1] - (bounds[3] - cy) / upp
    y1 = 0.5 * size[1] - (bounds[2] - cy) / upp
    out = a.out or os.path.join(a.run_dir, "speed_paraview.png")
    SaveScreenshot(out, view, ImageResolution=list(size))
    print(f"paraview_speed: wrote {out} (t = {t:g} s, {size[0]} x {size[1]} pixels, "
          f"domain at pixels {x0:.2f} {x1:.2f} {y0:.2f} {y1:.2f}, {upp:.6g} m per pixel)")


if __name__ == "__main__":
    main()
