"""Render the speed field of an lbdem run with the particles outlined, to PNG, with ParaView.

    pvpython postprocess/paraview_speed.py RUN_DIR [--out speed_paraview.png] [--time T]
                                          [--size 800 1200] [--radius hydraulic_radius|radius]

Opens RUN_DIR/fields.pvd (one .vti per step, or .pvti with a piece per MPI rank) and, when the
run has particles, RUN_DIR/particles.pvd (.vtp: one vertex per disk with its radius,
hydraulic_radius, velocity, omega, force and torque). Colours the cell array `speed` (m/s) with
the Jet map of Figs. 8, 9 and 11, draws every disk as a circle of its hydraulic radius (what the
fluid sees; --radius radius for the contact radius), at the last time step (or the step nearest
--time), and saves the picture. Needs ParaView's pvpython (paraview.simple); use
`pvpython --force-offscreen-rendering ...` on a machine without a display.
"""
import argparse
import os
import sys

from paraview.simple import (ColorBy, GetColorTransferFunction, Glyph, GetActiveViewOrCreate, PVDReader,
                             Render, ResetCamera, SaveScreenshot, Show)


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
    if a.size:
        size = list(a.size)
    elif width > 0:
        size = [800, max(200, int(800 * height / width))]
    else:
        size = [800, 800]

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
    except Exception:  # noqa: BLE001 (the bar's looks are optional)
        pass

    particles_pvd = os.path.join(a.run_dir, "particles.pvd")
    if os.path.isfile(particles_pvd):
        particles = PVDReader(FileName=particles_pvd)
        circles = Glyph(Input=particles, GlyphType="2D Glyph")
        circles.GlyphType.GlyphType = "Circle"
        circles.GlyphType.Filled = 0
        circles.OrientationArray = ["POINTS", "No orientation array"]
        circles.ScaleArray = ["POINTS", a.radius]
        circles.ScaleFactor = 2.0  # the 2D glyph's circle has a diameter of 1
        circles.GlyphMode = "All Points"
        outline = Show(circles, view)
        ColorBy(outline, None)
        outline.AmbientColor = outline.DiffuseColor = [1.0, 1.0, 1.0]
        outline.LineWidth = 1.5

    view.InteractionMode = "2D"
    cx, cy = 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3])
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraPosition = [cx, cy, 10.0 * max(width, height)]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    ResetCamera(view)
    Render(view)
    out = a.out or os.path.join(a.run_dir, "speed_paraview.png")
    SaveScreenshot(out, view, ImageResolution=list(size))
    print(f"paraview_speed: wrote {out} (t = {t:g} s)")


if __name__ == "__main__":
    main()
