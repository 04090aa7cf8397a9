"""Render a longitudinal slice of a 3D lbdem run, coloured by speed with the cut spheres outlined, to PNG, with ParaView.

    pvpython postprocess/paraview_slice3d.py RUN_DIR [--out slice_paraview.png] [--time T]
                                            [--size W H] [--radius hydraulic_radius|radius]
                                            [--normal y|x] [--origin P] [--resolution 64]
                                            [--colormap viridis|cividis|plasma|inferno|magma|jet]

The picture an MRI slice of the leaching column gives: the plane through the column's axis (normal
y by default, --normal x for the other one), coloured by the cell array `speed` (m/s) of
RUN_DIR/fields.pvd in the --colormap map (viridis by default, perceptually uniform; jet for the
paper's look of Figs. 8, 9 and 11), with the circles where the plane cuts the
spheres of RUN_DIR/particles.pvd drawn in white. The spheres are ParaView Glyphs (sphere source of
radius 0.5, --resolution facets each way, scaled by 2 x the --radius array: the hydraulic radius by
default, what the fluid sees) and the circles are their surfaces cut by the same plane (a Slice of
the glyphs), so the picture shows what ParaView computes, not a redrawing.

The axis is summary.json's radial_porosity axis_m (a cylinder column) or the box's middle. Without
--origin the plane goes through the centre of the cell layer that holds the axis (at most dx/2 off
it; where the axis lies on a cell face, as for an even cell count, the layer above), so that the
slice shows one layer's cells exactly; --origin P (m, along the normal) puts it anywhere (on a cell
face ParaView takes one of the two layers beside it). The camera looks along the normal (parallel
projection; x or y to the right, z up), the slice filling the picture's height, the colour bar to
its right, at the last time step (or the one nearest --time).

Prints the slice's place in the picture, "domain at pixels x0 x1 y0 y1" (columns, rows from the
top) as paraview_speed.py does, and one line "slice3d: {json}": the plane (normal, origin, the
cell layers it shows), the spheres it cuts with each circle's centre in plane coordinates (u, v),
its half-extents along u and v and their mean as the radius (from the bounds of each sphere's cut,
grouped by the particles' `id`), and the speed range on the slice. A 2D run (one cell or none along
z), a missing folder or file: one line on stderr, exit status 2.

Run it with `postprocess/pvpython postprocess/paraview_slice3d.py RUN_DIR` (headless under
xvfb-run where there is no display; see paraview_speed.py).
"""
import json
import math
import os
import sys

from paraview import servermanager
from paraview.simple import Calculator, Connectivity, Glyph, PVDReader, Show, Slice

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pv_picture  # noqa: E402 (postprocess/pv_picture.py, beside this script)

AXES = "xyz"


def fail(path, message):
    pv_picture.fail("paraview_slice3d", path, message)


def fetch(proxy, t):
    proxy.UpdatePipeline(t)
    data = servermanager.Fetch(proxy)
    return data.GetBlock(0) if data is not None and data.IsA("vtkMultiBlockDataSet") else data


def column_axis(run_dir, bounds):
    """(x, y) of the column's axis [m] and where it came from."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            axis = json.load(f)["radial_porosity"]["axis_m"]
        return [float(axis[0]), float(axis[1])], "summary.json radial_porosity axis_m"
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        return [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3])], "the box's middle"


def cut_circles(cut, iu, iv):
    """Each sphere's cut: {id, centre (u, v), half_extents, radius}, from the bounds of its points."""
    if cut is None:
        return []
    ids = cut.GetPointData().GetArray("sphere_id") or cut.GetPointData().GetArray("RegionId")
    boxes = {}
    for i in range(cut.GetNumberOfPoints() if ids is not None else 0):
        k = int(round(ids.GetTuple1(i)))
        p = cut.GetPoint(i)
        b = boxes.setdefault(k, [math.inf, -math.inf, math.inf, -math.inf])
        b[0], b[1] = min(b[0], p[iu]), max(b[1], p[iu])
        b[2], b[3] = min(b[2], p[iv]), max(b[3], p[iv])
    circles = []
    for k in sorted(boxes):
        b = boxes[k]
        half = [0.5 * (b[1] - b[0]), 0.5 * (b[3] - b[2])]
        circles.append({"id": k, "centre": [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])], "half_extents": half,
                        "radius": 0.5 * (half[0] + half[1])})
    return circles


def main():
    p = pv_picture.arguments(__doc__.splitlines()[0], "slice_paraview.png")
    p.add_argument("--normal", choices=("y", "x"), default="y", help="the plane's normal (default y)")
    p.add_argument("--origin", type=float, help="the plane's place along the normal [m] (default: the axis' cell layer)")
    p.add_argument("--resolution", type=int, default=64, help="sphere glyph facets, theta and phi (default 64)")
    a = p.parse_args()
    pv_picture.check_colormap("paraview_slice3d", a.colormap)

    if not os.path.isdir(a.run_dir):
        fail(a.run_dir, "no such run folder")
    fields_pvd, fields, t, info = pv_picture.open_fields("paraview_slice3d", a.run_dir, a.time)
    bounds = info.GetBounds()  # xmin, xmax, ymin, ymax, zmin, zmax [m]
    extent = info.GetExtent()
    cells = [max(0, extent[2 * k + 1] - extent[2 * k]) for k in range(3)]
    if cells[2] <= 1:
        fail(fields_pvd, f"a 2D run ({cells[2]} cell(s) along z): postprocess/paraview_speed.py draws it")
    if "speed" not in fields.CellData.keys():
        fail(fields_pvd, "no cell array 'speed'")

    # The plane: normal along axis `n`, the picture's axes u (right) and v = z (up).
    n = AXES.index(a.normal)
    iu, iv = 1 - n, 2
    axis, axis_from = column_axis(a.run_dir, bounds)
    lo, hi = bounds[2 * n], bounds[2 * n + 1]
    dx = (hi - lo) / cells[n]
    if a.origin is None:
        j = min(cells[n] - 1, max(0, math.floor((axis[n] - lo) / dx + 1e-9)))
        along = lo + (j + 0.5) * dx
    else:
        along = a.origin
        if not lo <= along <= hi:
            fail(fields_pvd, f"--origin {along:g} m outside the domain's [{lo:g}, {hi:g}] along {a.normal}")
    s = (along - lo) / dx
    if abs(s - round(s)) < 1e-6:  # on a cell face: ParaView takes one of the layers beside it
        layers = [k for k in (round(s) - 1, round(s)) if 0 <= k < cells[n]]
    else:
        layers = [min(cells[n] - 1, int(math.floor(s)))]
    origin = [axis[0], axis[1], 0.5 * (bounds[4] + bounds[5])]
    origin[n] = along
    normal = [0.0, 0.0, 0.0]
    normal[n] = 1.0

    width, height = bounds[2 * iu + 1] - bounds[2 * iu], bounds[5] - bounds[4]
    size, upp = pv_picture.picture_size(width, height, a.size)  # as paraview_speed.py
    view = pv_picture.render_view(size, t)

    # Slicing the cell data directly: each cut polygon keeps its cell's speed (no interpolation).
    plane = Slice(Input=fields)
    plane.SliceType = "Plane"
    plane.SliceType.Origin = origin
    plane.SliceType.Normal = normal
    plane.Triangulatetheslice = 0
    plane.UpdatePipeline(t)
    speed_range = list(plane.GetDataInformation().GetCellDataInformation().GetArrayInformation("speed")
                       .GetComponentRange(0))
    pv_picture.colour_by_speed(Show(plane, view), view, size, a.colormap, "paraview_slice3d")

    # Looking along `view_dir`, u to the right and z up (view_dir x z = u).
    view_dir = [0.0, 1.0, 0.0] if n == 1 else [-1.0, 0.0, 0.0]
    circles, n_spheres = [], 0
    particles_pvd = os.path.join(a.run_dir, "particles.pvd")
    if os.path.isfile(particles_pvd):
        particles = PVDReader(FileName=particles_pvd)
        particles.UpdatePipeline(t)
        n_spheres = particles.GetDataInformation().GetNumberOfPoints()
        if a.radius not in particles.PointData.keys():
            fail(particles_pvd, f"no point array '{a.radius}'")
        source = particles
        if "id" in particles.PointData.keys():
            # the ids as doubles, which the cutter interpolates (it drops vtkIdType arrays): constant
            # over each glyph, so each point of the cut knows its sphere
            source = Calculator(Input=particles, AttributeType="Point Data", ResultArrayName="sphere_id",
                                Function="id", ResultArrayType="Double")
        glyph = Glyph(Input=source, GlyphType="Sphere")
        glyph.OrientationArray = ["POINTS", "No orientation array"]
        glyph.ScaleArray = ["POINTS", a.radius]
        glyph.ScaleFactor = 2.0  # the sphere source's radius is 0.5
        glyph.GlyphMode = "All Points"
        glyph.GlyphType.Radius = 0.5
        glyph.GlyphType.ThetaResolution = max(8, a.resolution)
        glyph.GlyphType.PhiResolution = max(8, a.resolution)
        cut = Slice(Input=glyph)
        cut.SliceType = "Plane"
        cut.SliceType.Origin = origin
        cut.SliceType.Normal = normal
        data = fetch(cut, t)
        if data is not None and data.GetPointData().GetArray("sphere_id") is None:
            data = fetch(Connectivity(Input=cut), t)  # no ids: the connected pieces of the cut
        circles = cut_circles(data, iu, iv)
        outline = Show(cut, view)
        pv_picture.white_lines(outline)
        outline.Ambient, outline.Diffuse, outline.Specular = 1.0, 0.0, 0.0  # white, not lit by the glyphs' normals
        outline.RenderLinesAsTubes = 1  # the cut's many short segments: wide GL lines leave gaps between them
        # a tenth of a cell towards the camera, above the slice (no shift in a parallel projection)
        lift = [-0.1 * dx * c for c in view_dir]
        for name in ("Translation", "Position"):  # ParaView 5.12 renamed Position
            try:
                setattr(outline, name, lift)
                break
            except AttributeError:
                continue

    pixels = pv_picture.fit_camera(view, bounds, iu, iv, origin, view_dir, [0.0, 0.0, 1.0], size, upp)
    out = a.out or os.path.join(a.run_dir, "slice_paraview.png")
    pv_picture.save("paraview_slice3d", view, out, t, size, pixels, upp)
    print("slice3d: " + json.dumps({
        "time_s": t, "normal": normal, "origin": origin, "axis_m": axis, "axis_from": axis_from,
        "layers": layers, "plane_axes": [AXES[iu], AXES[iv]], "radius_array": a.radius,
        "resolution": max(8, a.resolution), "spheres": n_spheres, "spheres_cut": len(circles),
        "circles": circles, "speed_range_m_per_s": speed_range}))


if __name__ == "__main__":
    main()
