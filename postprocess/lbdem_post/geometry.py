"""What differs between a 2D run and a 3D run in the report, in one place: the words and units
(fluid area per unit depth of disks, or pore volume of spheres), the vertical axis (y, or z), the
walls the throats see (the box's sides, or the column's cylinder), and the plane the pictures show.

A 2D run's pictures show its field. A 3D run's show its longitudinal section through the axis:
the x-z plane of the layer of nodes nearest the column's axis (the plane an MRI slice along the
column shows; the box's middle y without a cylinder), the spheres drawn as the circles that plane
cuts from them (the hydraulic radius's and the contact radius's), the velocity's in-plane
components (u_x, u_z). Nothing is interpolated: the section is a layer of nodes as lbdem wrote it.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import io


@dataclass
class Section:
    """A plane of the run as 2D fields (axes named in fields.axes) with its particles as disks."""
    fields: io.Fields
    particles: list
    note: str = None   # where the plane lies (3D); None for a 2D run's own field
    layer: int = None  # the node layer j of a 3D run's x-z plane
    y: float = None    # its centre's y [m]
    origin: np.ndarray = None     # a vertical plane's (section_along): the (x, y) where s = 0
    direction: np.ndarray = None  # and its horizontal unit vector e


class Plane:
    """A 2D run: fields [ny][nx], disks, quantities per unit depth."""
    dim = 2
    lattice = "D2Q9"
    vertical = "y"
    sides = io.SIDES
    measure = "fluid area"
    measure_key = "fluid_area_m2"
    zone_key = "area_m2"
    zone_unit = "m^2 per m depth"
    csv_column = "percent_of_fluid_area"
    cells = "cells"
    particle = "disk"

    def __init__(self, run):
        self.run = run
        self.cylinder = None

    def height(self):
        f = self.run.fields
        return f.vertical_nodes * f.dx

    def section(self):
        return Section(self.run.fields, self.run.particles)

    def section_through(self, point):
        return self.section()

    def section_of_throat(self, throat):
        """The plane of a throat's zoomed picture and the throat's centre in it: a 2D run's field."""
        return self.section(), tuple(throat["centre_m"])

    def project(self, points):
        return np.asarray(points, float)

    def walls(self):
        b = self.run.summary.get("boundaries") or {}
        return [side for side in self.sides if (b.get(side) or {}).get("type") == "wall"]


class Space(Plane):
    """A 3D run: fields [nz][ny][nx] with z vertical, spheres, absolute quantities; the column's
    wall a cylinder along z where the run has one."""
    dim = 3
    lattice = "D3Q19"
    vertical = "z"
    sides = io.SIDES_3D
    measure = "pore volume"
    measure_key = "pore_volume_m3"
    zone_key = "volume_m3"
    zone_unit = "m^3"
    csv_column = "percent_of_pore_volume"
    cells = "nodes"
    particle = "sphere"

    def __init__(self, run):
        super().__init__(run)
        self.cylinder = cylinder_of(run)

    def axis(self):
        """(x, y) of the column's axis: the cylinder's, else the box's middle."""
        f = self.run.fields
        if self.cylinder is not None:
            return self.cylinder[0], self.cylinder[1]
        return 0.5 * f.nx * f.dx, 0.5 * f.ny * f.dx

    def section(self):
        x, y = self.axis()
        s = section_at(self.run.fields, self.run.particles, y)
        what = "the column's axis" if self.cylinder is not None else "the box's middle"
        s.note = (f"the longitudinal section through {what} (y = {y:.4g} m): the x-z plane of the node layer "
                  f"j = {s.layer}, centred at y = {s.y:.4g} m")
        return s

    def section_through(self, point):
        s = section_at(self.run.fields, self.run.particles, point[1])
        s.note = f"the x-z plane of the node layer j = {s.layer} (y = {s.y:.4g} m)"
        return s

    def section_of_throat(self, throat):
        """The vertical plane through a throat's line (docs/outputs.md, velocity_zoom.png): through the
        centres of its two spheres, or through its sphere's centre along the wall's normal, so that it
        cuts its sphere(s) through the centre; and the throat's centre in that plane's (s, z).

        The line's horizontal direction e (made to point along +x, or +y where it has no x part;
        (1, 0) for a vertical line) and z span the plane; s = (x, y) . e from where the plane enters
        the box, so s is x in an x-z plane and y in a y-z plane. The plane is sampled every dx along
        s and at the node layers along z, trilinear between node centres (exact along z) as the
        throats' speeds are (zones.throats); the velocity shown is (u . e, u_z)."""
        f = self.run.fields
        centre = np.asarray(throat["centre_m"], float)
        by_id = {p.id: p for p in self.run.particles}
        first = by_id.get(throat["particles"][0])
        line = centre - np.asarray(first.centre, float) if first is not None else np.array([0.0, 0.0, 1.0])
        h = line[:2]
        norm = float(np.hypot(h[0], h[1]))
        e = h / norm if norm > 1e-9 * max(float(np.linalg.norm(line)), 1e-300) else np.array([1.0, 0.0])
        if e[0] < -1e-15 or (abs(e[0]) <= 1e-15 and e[1] < 0):
            e = -e
        if abs(e[1]) < 1e-12:
            e = np.array([1.0, 0.0])
        elif abs(e[0]) < 1e-12:
            e = np.array([0.0, 1.0])
        plane = section_along(f, self.run.particles, centre[:2], e)
        s_c = float((centre[:2] - plane.origin) @ e)
        ids = [i for i in throat["particles"] if i in by_id]
        through = f"the centres of spheres {ids[0]} and {ids[1]}" if len(ids) == 2 else (
            f"the centre of sphere {ids[0]} along the {throat['particles'][1]} wall's normal" if ids else "its centre")
        if abs(e[1]) == 0.0:
            where = f"the x-z plane y = {centre[1]:.4g} m"
        elif abs(e[0]) == 0.0:
            where = f"the y-z plane x = {centre[0]:.4g} m"
        else:
            where = (f"the vertical plane through ({centre[0]:.4g}, {centre[1]:.4g}) m along "
                     f"({e[0]:.3f}, {e[1]:.3f}) in x-y")
        plane.note = f"{where}, through {through} (trilinear between node centres)"
        return plane, (s_c, float(centre[2]))

    def project(self, points):
        """Points (n, 3) onto the x-z plane: (n, 2) of (x, z)."""
        return np.asarray(points, float)[:, [0, 2]]

    def walls(self):
        """The box's wall sides; none with a cylinder (the box's sides lie outside it)."""
        return [] if self.cylinder is not None else super().walls()


def of(run):
    return Space(run) if run.fields.dim == 3 else Plane(run)


def cylinder_of(run):
    """(axis x, axis y, radius) [m] of a 3D run's cylindrical wall: summary.json's radial porosity
    (a run with spheres), else the case's domain.cylinder_diameter about the box's axis; None in
    a box."""
    rp = run.summary.get("radial_porosity") or {}
    try:
        return float(rp["axis_m"][0]), float(rp["axis_m"][1]), float(rp["radius_m"])
    except (KeyError, TypeError, IndexError, ValueError):
        pass
    d = ((run.case or {}).get("domain") or {}).get("cylinder_diameter")
    if isinstance(d, (int, float)) and d > 0:
        f = run.fields
        return 0.5 * f.nx * f.dx, 0.5 * f.ny * f.dx, 0.5 * float(d)
    return None


def section_at(fields, particles, y):
    """The x-z plane of a 3D field at the node layer whose centre is nearest y, as 2D fields
    [nz][nx] (axes x, z; velocity (u_x, u_z)), with the circles it cuts from the spheres as disks
    (x, z; radius sqrt(r^2 - dy^2) of the contact and of the hydraulic sphere, 0 where the plane
    misses that sphere)."""
    f = fields
    j = int(min(max(math.floor(y / f.dx), 0), f.ny - 1))
    yj = (j + 0.5) * f.dx

    def cut(a):
        return np.ascontiguousarray(a[:, j, :])

    plane = io.Fields(speed=cut(f.speed), velocity=np.ascontiguousarray(f.velocity[:, j, :, :][..., [0, 2]]),
                      pressure=cut(f.pressure), density=cut(f.density), solid_fraction=cut(f.solid_fraction),
                      dx=f.dx, time=f.time, step=f.step, source=f.source, axes=("x", "z"))
    disks = []
    for p in particles:
        dy = p.y - yj
        if abs(dy) >= p.radius:
            continue
        disks.append(io.Particle(id=p.id, x=p.x, y=p.z, radius=math.sqrt(p.radius ** 2 - dy ** 2),
                                 hydraulic_radius=math.sqrt(max(p.hydraulic_radius ** 2 - dy ** 2, 0.0))))
    return Section(plane, disks, layer=j, y=yj)


def trilinear(a, dx, x, y, z):
    """Array `a` [nz][ny][nx](...) at the points (x, y, z) [m], trilinear between node centres
    ((i + 1/2) dx, ...), clamped at the edges, as io.Fields.speed_at."""
    lower, frac = [], []
    for axis, c in zip((2, 1, 0), (x, y, z)):
        n = a.shape[axis]
        t = np.clip(np.asarray(c, float) / dx - 0.5, 0.0, n - 1.0)
        i0 = np.minimum(np.floor(t).astype(int), n - 2) if n > 1 else np.zeros(np.shape(t), int)
        lower.append((i0, np.minimum(i0 + 1, n - 1)))
        frac.append(t - i0)
    (ix, jx), (iy, jy), (iz, jz) = lower
    fx, fy, fz = frac
    extra = (None,) * (a.ndim - 3)
    out = 0.0
    for kz, wz in ((iz, 1 - fz), (jz, fz)):
        for ky, wy in ((iy, 1 - fy), (jy, fy)):
            for kx, wx in ((ix, 1 - fx), (jx, fx)):
                out = out + (wz * wy * wx)[(...,) + extra] * a[kz, ky, kx]
    return out


def section_along(fields, particles, point, e):
    """The vertical plane through `point` (x, y) along the horizontal unit vector `e` as 2D fields
    [nz][ns] (axes s, z; velocity (u . e, u_z)): samples every dx along s from where the line
    point + t e enters the box, at the node layers' centres along z, trilinear between node centres;
    with the circles the plane cuts from the spheres (x = s, y = z; radius sqrt(r^2 - d^2), d the
    centre's distance to the plane, 0 where it misses the hydraulic sphere) as disks."""
    f = fields
    lx, ly = f.nx * f.dx, f.ny * f.dx
    p = np.asarray(point, float)
    t0, t1 = -np.inf, np.inf
    for k, length in ((0, lx), (1, ly)):
        if abs(e[k]) > 0:
            a, b = sorted(((0.0 - p[k]) / e[k], (length - p[k]) / e[k]))
            t0, t1 = max(t0, a), min(t1, b)
    ns = max(1, int(math.floor((t1 - t0) / f.dx + 1e-9)))
    start = t0 + 0.5 * (t1 - t0 - ns * f.dx)  # the samples centred in the box's chord; s = 0 there
    t = start + (np.arange(ns) + 0.5) * f.dx
    origin = p + start * np.asarray(e, float)
    z = (np.arange(f.nz) + 0.5) * f.dx
    X = np.broadcast_to(p[0] + t * e[0], (f.nz, ns))
    Y = np.broadcast_to(p[1] + t * e[1], (f.nz, ns))
    Z = np.broadcast_to(z[:, None], (f.nz, ns))

    def at(a):
        return trilinear(a, f.dx, X, Y, Z)

    vel = at(f.velocity)
    u_plane = np.stack([vel[..., 0] * e[0] + vel[..., 1] * e[1], vel[..., 2]], axis=-1)
    horizontal = "x" if e[1] == 0 else ("y" if e[0] == 0 else f"s along ({e[0]:.3f}, {e[1]:.3f}) in x-y")
    plane = io.Fields(speed=at(f.speed), velocity=u_plane, pressure=at(f.pressure), density=at(f.density),
                      solid_fraction=at(f.solid_fraction), dx=f.dx, time=f.time, step=f.step, source=f.source,
                      axes=(horizontal, "z"))
    normal = np.array([-e[1], e[0]])
    disks = []
    for q in particles:
        c = np.array([q.x, q.y])
        d = float((c - p) @ normal)
        if abs(d) >= q.radius:
            continue
        disks.append(io.Particle(id=q.id, x=float((c - origin) @ e), y=q.z, radius=math.sqrt(q.radius ** 2 - d ** 2),
                                 hydraulic_radius=math.sqrt(max(q.hydraulic_radius ** 2 - d ** 2, 0.0))))
    return Section(plane, disks, origin=origin, direction=np.asarray(e, float))
