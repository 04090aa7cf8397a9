"""The pieces paraview_speed.py and paraview_slice3d.py share (pvpython, paraview.simple): their common
options, the run's fields.pvd at the chosen time step, the picture's size and scale, the white render
view, the speed in the chosen colour map (--colormap; viridis by default, jet the paper's) with its colour bar, white outlines, the parallel-projection camera
fitted to the domain and the picture saved with its "domain at pixels" line.

The picture: the domain fills its height less a margin of MARGIN on each side, the colour bar takes
BAR pixels on the right. Both scripts import it from their own folder (postprocess/pv_run.py, which
postprocess/pvpython runs them with, puts that folder on the path; so does a plain pvpython).
"""
import argparse
import os
import sys

from paraview.simple import ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, PVDReader, Render, SaveScreenshot

BAR, MARGIN = 150, 0.03  # the colour bar's pixels right of the domain, the margin about the domain

# The colour maps (--colormap): ParaView's presets of the names postprocess/report takes. The default
# is perceptually uniform (equal steps in speed look like equal steps in colour, and it reads in grey
# and to colour-blind eyes); jet is the paper's look (Figs. 8, 9 and 11).
COLORMAPS = {"viridis": "Viridis (matplotlib)", "cividis": "Cividis", "plasma": "Plasma (matplotlib)",
             "inferno": "Inferno (matplotlib)", "magma": "Magma (matplotlib)", "jet": "Jet"}
DEFAULT_COLORMAP = "viridis"


def fail(prog, path, message):
    """One line "PROG: PATH: MESSAGE" on stderr, exit status 2."""
    print(f"{prog}: {path}: {message}", file=sys.stderr)
    sys.exit(2)


def arguments(description, default_png):
    """The command line both scripts take: RUN_DIR, --out (default RUN_DIR/DEFAULT_PNG), --time,
    --size W H and --radius; the caller adds its own options."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("run_dir")
    p.add_argument("--out", help=f"PNG to write (default RUN_DIR/{default_png})")
    p.add_argument("--time", type=float, help="simulated time [s] to show (default: the last step)")
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="picture size in pixels")
    p.add_argument("--radius", choices=("hydraulic_radius", "radius"), default="hydraulic_radius")
    p.add_argument("--colormap", default=DEFAULT_COLORMAP, metavar="NAME",
                   help=f"colour map of the speed: {', '.join(COLORMAPS)} (default {DEFAULT_COLORMAP}, perceptually "
                        "uniform; jet is the paper's look)")
    return p


def check_colormap(prog, name):
    """The --colormap name, or one line "PROG: --colormap: NAME: ..." and exit status 2."""
    if name not in COLORMAPS:
        fail(prog, "--colormap", f"{name}: not a colour map of these pictures ({', '.join(COLORMAPS)})")
    return name


def bar_font(size):
    """The colour bar's title and label font size for a picture `size` [W, H] pixels: 1/75 of its
    height (16 for the default 1200 pixels), 10 to 18 so that the labels stay inside the BAR pixels."""
    return int(min(18, max(10, round(size[1] / 75.0))))


def time_steps(reader):
    """The reader's time steps [s], as a list (none, one or many)."""
    reader.UpdatePipelineInformation()
    values = reader.TimestepValues
    try:
        return [float(x) for x in values]
    except TypeError:  # a single step comes as a number
        return [] if values is None else [float(values)]


def open_fields(prog, run_dir, wanted=None):
    """RUN_DIR/fields.pvd updated at the last step, or the one nearest `wanted` [s]:
    (its path, the reader, the time t, its data information). Fails where it is missing."""
    fields_pvd = os.path.join(run_dir, "fields.pvd")
    if not os.path.isfile(fields_pvd):
        fail(prog, fields_pvd, "missing (was output.vtk off?)")
    fields = PVDReader(FileName=fields_pvd)
    times = time_steps(fields)
    t = times[-1] if times else 0.0
    if wanted is not None and times:
        t = min(times, key=lambda x: abs(x - wanted))
    fields.UpdatePipeline(t)
    return fields_pvd, fields, t, fields.GetDataInformation()


def picture_size(width, height, size=None):
    """The picture's [W, H] in pixels and its world units per pixel, for a domain of `width` by
    `height`: 1200 (or 800 where it is wider than high) pixels high and the colour bar to its
    right, or `size` (--size W H), the domain fitting inside W - BAR by H."""
    if size:
        size = list(size)
    else:
        h = 1200 if height >= width else 800
        size = [int(round(h * width / height)) + BAR, h]
    usable_w, usable_h = size[0] - BAR, size[1]
    # world units per pixel: the tighter of the two fits
    upp = max(width * (1 + 2 * MARGIN) / max(usable_w, 1), height * (1 + 2 * MARGIN) / usable_h)
    return size, upp


def render_view(size, t):
    """The render view, `size` pixels at time t: white background, no orientation axes."""
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(size)
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView >= 5.10
    except AttributeError:
        pass
    return view


def colour_by_speed(shown, view, size, colormap=DEFAULT_COLORMAP, prog="pv_picture"):
    """The representation `shown` as an unshaded surface coloured by the cell array `speed` in the
    colour map `colormap` (a name of COLORMAPS) over its range, with the colour bar "speed [m/s]" in
    the BAR pixels on the right, its fonts sized to the picture (bar_font)."""
    shown.Representation = "Surface"
    shown.Ambient, shown.Diffuse, shown.Specular = 1.0, 0.0, 0.0  # the map's colours, unshaded
    ColorBy(shown, ("CELLS", "speed"))
    lut = GetColorTransferFunction("speed")
    if not lut.ApplyPreset(COLORMAPS[check_colormap(prog, colormap)], True):
        fail(prog, "--colormap", f"{colormap}: ParaView has no preset {COLORMAPS[colormap]!r}")
    shown.RescaleTransferFunctionToDataRange(False, True)
    shown.SetScalarBarVisibility(view, True)
    try:
        from paraview.simple import GetScalarBar
        sb = GetScalarBar(lut, view)
        sb.Title = "speed [m/s]"
        sb.ComponentTitle = ""
        sb.TitleColor = sb.LabelColor = [0.0, 0.0, 0.0]
        sb.WindowLocation = "Any Location"  # in the BAR pixels right of the domain
        sb.Orientation = "Vertical"
        sb.Position = [(size[0] - BAR + 20) / size[0], 0.1]
        sb.ScalarBarLength = 0.8
        sb.TitleFontSize = sb.LabelFontSize = bar_font(size)
    except Exception:  # noqa: BLE001 (the bar's looks are optional)
        pass


def white_lines(outline):
    """The representation `outline` in solid white lines 2 pixels wide."""
    outline.ColorArrayName = ["POINTS", ""]  # a solid colour (ColorBy(rep, None) fails in 5.11)
    outline.AmbientColor = outline.DiffuseColor = [1.0, 1.0, 1.0]
    outline.LineWidth = 2.0


def fit_camera(view, bounds, iu, iv, focal, view_dir, view_up, size, upp, interaction=None):
    """Parallel projection along `view_dir` (world axis iu to the right, iv up), the domain's
    `bounds` centred in the picture's left W - BAR pixels at `upp` world units per pixel; `focal`
    gives the focal point's other coordinate. Returns the domain's pixels (x0, x1, y0, y1): columns
    from the left, rows from the top."""
    Render(view)  # paraview.simple resets the camera on a view's first render: set it after
    if interaction is not None:
        view.InteractionMode = interaction
    width, height = bounds[2 * iu + 1] - bounds[2 * iu], bounds[2 * iv + 1] - bounds[2 * iv]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.5 * size[1] * upp  # half the picture's height, world units
    focal = list(focal)
    focal[iu] = bounds[2 * iu] + 0.5 * width + 0.5 * BAR * upp
    focal[iv] = 0.5 * (bounds[2 * iv] + bounds[2 * iv + 1])
    distance = 10.0 * (width + height)
    view.CameraFocalPoint = focal
    view.CameraPosition = [focal[k] - distance * view_dir[k] for k in range(3)]
    view.CameraViewUp = list(view_up)
    Render(view)
    x0 = 0.5 * size[0] + (bounds[2 * iu] - focal[iu]) / upp
    x1 = 0.5 * size[0] + (bounds[2 * iu + 1] - focal[iu]) / upp
    y0 = 0.5 * size[1] - (bounds[2 * iv + 1] - focal[iv]) / upp
    y1 = 0.5 * size[1] - (bounds[2 * iv] - focal[iv]) / upp
    return x0, x1, y0, y1


def save(prog, view, out, t, size, pixels, upp):
    """The picture to the PNG `out`, and the line "PROG: wrote OUT (t = ..., domain at pixels x0 x1
    y0 y1, ... m per pixel)" on stdout."""
    SaveScreenshot(out, view, ImageResolution=list(size))
    x0, x1, y0, y1 = pixels
    print(f"{prog}: wrote {out} (t = {t:g} s, {size[0]} x {size[1]} pixels, "
          f"domain at pixels {x0:.2f} {x1:.2f} {y0:.2f} {y1:.2f}, {upp:.6g} m per pixel)")
