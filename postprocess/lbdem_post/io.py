"""Reading what lbdem wrote: a run folder (summary.json, fields_<step>.h5 or the VTK series),
a sweep folder (sweep.csv and one run folder per case), the case file, and binary images.

Conventions (those of lbdem): SI units; field arrays are [ny][nx] with row 0 at y = 0 (the
bottom) and cell (i, j) centred at ((i + 1/2) dx, (j + 1/2) dx); images have rows top-down,
pixel (i, j) centred at ((i + 1/2) s, (H - j - 1/2) s) for a pixel size s and H rows (the
image's lower-left corner is the origin, as in coupling/image_packing.cpp).
"""
import csv
import glob
import json
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from . import InputError

SIDES = ("left", "right", "bottom", "top")
OPPOSITE = {"left": "right", "right": "left", "bottom": "top", "top": "bottom"}
OPEN_TYPES = ("pressure", "velocity")


@dataclass
class Fields:
    """One output step of the fields, SI units, arrays [ny][nx] (velocity [ny][nx][2])."""
    speed: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    density: np.ndarray
    solid_fraction: np.ndarray
    dx: float
    time: float
    step: int
    source: str

    @property
    def ny(self):
        return self.speed.shape[0]

    @property
    def nx(self):
        return self.speed.shape[1]

    @property
    def fluid(self):
        """Fluid fraction of every cell, 1 - solid_fraction, in [0, 1]."""
        return np.clip(1.0 - self.solid_fraction, 0.0, 1.0)

    def speed_at(self, x, y):
        """Bilinear interpolation of the speed between cell centres (clamped at the edges)."""
        fx = np.clip(np.asarray(x, float) / self.dx - 0.5, 0.0, self.nx - 1.0)
        fy = np.clip(np.asarray(y, float) / self.dx - 0.5, 0.0, self.ny - 1.0)
        i0 = np.minimum(np.floor(fx).astype(int), self.nx - 2) if self.nx > 1 else np.zeros_like(fx, int)
        j0 = np.minimum(np.floor(fy).astype(int), self.ny - 2) if self.ny > 1 else np.zeros_like(fy, int)
        i1 = np.minimum(i0 + 1, self.nx - 1)
        j1 = np.minimum(j0 + 1, self.ny - 1)
        tx, ty = fx - i0, fy - j0
        s = self.speed
        return ((1 - tx) * (1 - ty) * s[j0, i0] + tx * (1 - ty) * s[j0, i1]
                + (1 - tx) * ty * s[j1, i0] + tx * ty * s[j1, i1])


@dataclass
class Particle:
    id: int
    x: float
    y: float
    radius: float            # contact radius [m]
    hydraulic_radius: float  # radius the fluid sees, R_h r [m]


@dataclass
class Run:
    path: str
    summary: dict
    fields: Fields
    particles: list
    inlet: str = None    # side names, or None when the run has no inlet/outlet pair
    outlet: str = None
    case: dict = None    # the parsed case file, when it could be read
    case_path: str = None
    extra: dict = field(default_factory=dict)

    @property
    def name(self):
        return os.path.basename(os.path.normpath(self.path))

    @property
    def rate_ml_per_s(self):
        return (self.summary.get("irrigation") or {}).get("rate_ml_per_s")

    @property
    def porosity(self):
        """The bed's porosity as the case set it (target) or measured it (contact radii)."""
        packing = self.summary.get("packing") or {}
        if packing.get("target_porosity") is not None:
            return packing["target_porosity"]
        return packing.get("porosity_contact")


def is_run(path):
    return os.path.isfile(os.path.join(path, "summary.json"))


def is_sweep(path):
    return os.path.isfile(os.path.join(path, "sweep.csv"))


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputError(path, f"cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        raise InputError(path, f"not valid JSON (line {e.lineno}: {e.msg})")


def _step_of(path):
    m = re.search(r"_(\d+)\.(?:h5|vti|pvti)$", os.path.basename(path))
    return int(m.group(1)) if m else None


def h5_steps(run_dir):
    """{step: path} of the run's fields_<step>.h5."""
    out = {}
    for p in glob.glob(os.path.join(run_dir, "fields_*.h5")):
        s = _step_of(p)
        if s is not None:
            out[s] = p
    return out


def pvd_datasets(pvd):
    """[(time, path)] of a .pvd collection, paths made absolute."""
    try:
        root = ET.parse(pvd).getroot()
    except OSError as e:
        raise InputError(pvd, f"cannot read: {e.strerror}")
    except ET.ParseError as e:
        raise InputError(pvd, f"not a valid VTK collection ({e})")
    out = []
    for d in root.iter("DataSet"):
        f = d.get("file")
        if f is None:
            raise InputError(pvd, "a DataSet without a file attribute")
        out.append((float(d.get("timestep", "nan")), os.path.join(os.path.dirname(pvd), f)))
    return out


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_fields_h5(path):
    import h5py
    try:
        with h5py.File(path, "r") as f:
            missing = [k for k in ("speed", "velocity") if k not in f]
            if missing:
                raise InputError(path, f"no dataset {missing[0]!r} (datasets: {', '.join(f)})")
            speed = f["speed"][...]
            shape = speed.shape

            def get(name):
                return f[name][...] if name in f else np.zeros(shape)

            vel = f["velocity"][...][..., :2]
            fields = Fields(speed=speed, velocity=vel, pressure=get("pressure"), density=get("density"),
                            solid_fraction=get("solid_fraction"), dx=float(f.attrs["dx"]),
                            time=float(f.attrs.get("time", np.nan)), step=int(f.attrs.get("step", -1)),
                            source=path)
    except InputError:
        raise
    except (OSError, KeyError) as e:
        raise InputError(path, f"cannot read the HDF5 fields ({e})")
    return fields


def read_fields_vtk(path, time=np.nan):
    """A .vti or .pvti of lbdem's fields, with VTK's own readers."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    if not os.path.isfile(path):
        raise InputError(path, "missing (named in fields.pvd)")
    reader = vtk.vtkXMLPImageDataReader() if path.endswith(".pvti") else vtk.vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    ex = image.GetExtent()
    nx, ny = ex[1] - ex[0], ex[3] - ex[2]
    cd = image.GetCellData()
    if nx <= 0 or ny <= 0 or cd.GetArray("speed") is None:
        raise InputError(path, "not an lbdem field file (no cell array 'speed')")

    def get(name, comps=1):
        a = cd.GetArray(name)
        if a is None:
            return np.zeros((ny, nx) if comps == 1 else (ny, nx, comps))
        v = vtk_to_numpy(a).astype(float)
        return v.reshape((ny, nx) if comps == 1 else (ny, nx, -1))

    vel = get("velocity", 3)[..., :2]
    return Fields(speed=get("speed"), velocity=vel, pressure=get("pressure"), density=get("density"),
                  solid_fraction=get("solid_fraction"), dx=float(image.GetSpacing()[0]), time=time,
                  step=_step_of(path) if _step_of(path) is not None else -1, source=path)


def read_fields(run_dir, step=None):
    """The fields of one step (default: the last): HDF5 when written, else the VTK series."""
    h5 = h5_steps(run_dir)
    if h5:
        if step is None:
            step = max(h5)
        if step not in h5:
            raise InputError(os.path.join(run_dir, f"fields_{step:08d}.h5"),
                             f"missing (steps written: {', '.join(str(s) for s in sorted(h5))})")
        return read_fields_h5(h5[step])
    pvd = os.path.join(run_dir, "fields.pvd")
    if os.path.isfile(pvd):
        sets = [(t, p) for t, p in pvd_datasets(pvd)]
        if not sets:
            raise InputError(pvd, "the collection names no data set")
        if step is not None:
            sets = [(t, p) for t, p in sets if _step_of(p) == step]
            if not sets:
                raise InputError(pvd, f"no data set of step {step}")
        t, p = max(sets, key=lambda tp: (_step_of(tp[1]) or 0, tp[0]))
        return read_fields_vtk(p, t)
    raise InputError(run_dir, "no fields: neither fields_<step>.h5 nor fields.pvd "
                              "(were output.hdf5 and output.vtk both off?)")


def flow_sides(summary):
    """(inlet, outlet) side names of a run, or (None, None) without an inlet/outlet pair.

    The irrigation block names the inlet; otherwise the open sides (pressure or velocity) that
    face each other: the inlet is the one the fluid enters (negative outward flux), or the one
    at the higher pressure."""
    irr = summary.get("irrigation") or {}
    if irr.get("inlet_side") in OPPOSITE:
        return irr["inlet_side"], OPPOSITE[irr["inlet_side"]]
    b = summary.get("boundaries") or {}
    open_sides = [s for s in SIDES if (b.get(s) or {}).get("type") in OPEN_TYPES]
    for a in open_sides:
        o = OPPOSITE[a]
        if o not in open_sides or SIDES.index(a) > SIDES.index(o):
            continue
        fa, fo = b[a].get("outward_flux_m2_per_s"), b[o].get("outward_flux_m2_per_s")
        if fa is not None and fo is not None and fa != fo:
            return (a, o) if fa < fo else (o, a)
        pa, po = b[a].get("mean_pressure_pa", 0.0), b[o].get("mean_pressure_pa", 0.0)
        return (a, o) if pa >= po else (o, a)
    return None, None


def read_case(path):
    """The case file (TOML) as a dict, or None when it cannot be read (it is only a hint)."""
    import tomllib
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError, TypeError):
        return None


def load_run(run_dir, step=None):
    summary_path = os.path.join(run_dir, "summary.json")
    if not os.path.isfile(summary_path):
        raise InputError(run_dir, "not a run folder: no summary.json")
    summary = read_json(summary_path)
    if not isinstance(summary, dict):
        raise InputError(summary_path, "not an lbdem summary (a JSON object expected)")
    fields = read_fields(run_dir, step)
    lat = summary.get("lattice") or {}
    if lat and (lat.get("nx"), lat.get("ny")) != (fields.nx, fields.ny):
        raise InputError(fields.source, f"lattice {fields.nx} x {fields.ny} differs from summary.json's "
                                        f"{lat.get('nx')} x {lat.get('ny')}")
    particles = []
    for k, p in enumerate(summary.get("particles") or []):
        try:
            r = float(p["radius_m"])
            particles.append(Particle(id=int(p.get("id", k + 1)), x=float(p["position_m"][0]),
                                      y=float(p["position_m"][1]), radius=r,
                                      hydraulic_radius=float(p.get("hydraulic_radius_m", r))))
        except (KeyError, TypeError, IndexError, ValueError):
            raise InputError(summary_path, f"particle {k + 1}: position_m and radius_m expected")
    inlet, outlet = flow_sides(summary)
    case_path = summary.get("case")
    case = read_case(case_path) if isinstance(case_path, str) else None
    return Run(path=run_dir, summary=summary, fields=fields, particles=particles, inlet=inlet,
               outlet=outlet, case=case, case_path=case_path)


def read_sweep_csv(path):
    """Rows of sweep.csv as dicts (comment lines starting with '#' skipped)."""
    try:
        with open(path, newline="") as f:
            lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    except OSError as e:
        raise InputError(path, f"cannot read: {e.strerror}")
    if not lines:
        raise InputError(path, "empty: no header line")
    reader = csv.DictReader(lines)
    if "case" not in (reader.fieldnames or []):
        raise InputError(path, "no 'case' column in the header")
    return list(reader)


# -- binary images ---------------------------------------------------------------------------

def _otsu(grey):
    hist, edges = np.histogram(grey, bins=256, range=(0.0, 1.0))
    centres = 0.5 * (edges[:-1] + edges[1:])
    w = hist.astype(float)
    omega = np.cumsum(w)
    mu = np.cumsum(w * centres)
    total, mu_t = omega[-1], mu[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        between = (mu_t * omega - mu * total) ** 2 / (omega * (total - omega))
    between[~np.isfinite(between)] = -1
    best = np.flatnonzero(between == between.max())
    # The middle of the stretch of levels that separates the two classes (as lbdem does).
    k = best[len(best) // 2]
    lo = np.flatnonzero(hist[: k + 1])
    hi = np.flatnonzero(hist[k + 1:])
    if len(lo) and len(hi):
        return 0.5 * (centres[lo[-1]] + centres[k + 1 + hi[0]])
    return centres[k]


def read_grey_image(path):
    """Grey levels in [0, 1] of the full scale, rows top-down."""
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(path) as img:
            mode = img.mode
            if mode == "P":
                img = img.convert("RGBA")
                mode = img.mode
            a = np.asarray(img)
    except FileNotFoundError:
        raise InputError(path, "cannot open the image: no such file")
    except (OSError, UnidentifiedImageError) as e:
        raise InputError(path, f"cannot read the image ({e})")
    if a.ndim == 3:
        rgb = a[..., :3].astype(float)
        a = 0.299 * rgb[..., 0] + 0.587 * rgb[..., 1] + 0.114 * rgb[..., 2]
        scale = 255.0
    elif a.dtype == bool:
        return a.astype(float)
    elif a.dtype == np.uint8:
        scale = 255.0
    elif a.dtype in (np.uint16, np.int32, np.int16) or mode.startswith("I"):
        scale = 65535.0
    else:  # float images are taken as [0, 1]
        scale = 1.0
    g = a.astype(float) / scale
    if g.size == 0:
        raise InputError(path, "empty image (no pixels)")
    return g


def read_pore_image(path, threshold=None, solid_is_dark=False):
    """Pore mask (True = pore, rows top-down) of an image of the section.

    As lbdem's image packings: the solid is the brighter phase unless solid_is_dark; the level is
    `threshold` in [0, 1] of the full scale, or Otsu's (half-way for a two-level image)."""
    g = read_grey_image(path)
    s = 1.0 - g if solid_is_dark else g
    if threshold is None:
        lo, hi = float(s.min()), float(s.max())
        if hi - lo <= 1e-9:
            raise InputError(path, "uniform image: no pore space and solid to tell apart")
        two_level = np.all((s == lo) | (s == hi))
        level = 0.5 * (lo + hi) if two_level else _otsu(s)
    else:
        if not 0.0 <= threshold <= 1.0:
            raise InputError(path, f"threshold {threshold} must lie in [0, 1]")
        level = 1.0 - threshold if solid_is_dark else threshold
    pore = ~(s > level)
    if not pore.any():
        raise InputError(path, "no pore pixel after thresholding (all solid)")
    if pore.all():
        raise InputError(path, "no solid pixel after thresholding (all pore)")
    return pore
