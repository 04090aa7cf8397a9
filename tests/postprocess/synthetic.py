"""Synthetic fields and packings for the post-processing unit tests."""
import numpy as np

from lbdem_post.io import Fields, Particle


def fields(speed, solid_fraction=None, dx=1.0, velocity=None):
    speed = np.asarray(speed, float)
    ny, nx = speed.shape
    if velocity is None:
        velocity = np.zeros((ny, nx, 2))
        velocity[..., 1] = -speed  # straight down
    sf = np.zeros((ny, nx)) if solid_fraction is None else np.asarray(solid_fraction, float)
    return Fields(speed=speed, velocity=velocity, pressure=np.zeros((ny, nx)), density=np.ones((ny, nx)),
                  solid_fraction=sf, dx=dx, time=0.0, step=0, source="synthetic")


def disk(id, x, y, r, rh=None):
    return Particle(id=id, x=x, y=y, radius=r, hydraulic_radius=r if rh is None else rh)


def fields3d(speed, solid_fraction=None, dx=1.0, velocity=None):
    """3D fields [nz][ny][nx]; the velocity straight down (-z) at the speed unless given."""
    speed = np.asarray(speed, float)
    if velocity is None:
        velocity = np.zeros(speed.shape + (3,))
        velocity[..., 2] = -speed
    sf = np.zeros(speed.shape) if solid_fraction is None else np.asarray(solid_fraction, float)
    return Fields(speed=speed, velocity=velocity, pressure=np.zeros(speed.shape), density=np.ones(speed.shape),
                  solid_fraction=sf, dx=dx, time=0.0, step=0, source="synthetic")


def sphere(id, x, y, z, r, rh=None):
    return Particle(id=id, x=x, y=y, z=z, radius=r, hydraulic_radius=r if rh is None else rh)


def write_run3d(folder, speed, solid_fraction, dx, spheres=(), velocity=None, step=10, summary_extra=None):
    """A 3D run folder as lbdem writes one (summary.json and fields_<step>.h5, datasets [nz][ny][nx]
    with units, root attributes step, time, dx, nx, ny, nz, dt, tau, nu): a pressure inlet on the
    front (z = depth), the outlet on the back, walls on the four other sides."""
    import json
    import os

    import h5py
    f = fields3d(speed, solid_fraction, dx, velocity)
    nz, ny, nx = f.speed.shape
    w = 1.0 - f.solid_fraction
    summary = {
        "lattice": {"descriptor": "D3Q19", "nx": nx, "ny": ny, "nz": nz},
        "max_speed_m_per_s": float(f.speed[w > 0].max()),
        "mean_speed_m_per_s": float((w * f.speed).sum() / w.sum()),
        "boundaries": {"front": {"type": "pressure", "mean_pressure_pa": 1e-3, "outward_flux_m3_per_s": -1e-9},
                       "back": {"type": "pressure", "mean_pressure_pa": 0.0, "outward_flux_m3_per_s": 1e-9},
                       **{s: {"type": "wall", "outward_flux_m3_per_s": 0.0}
                          for s in ("left", "right", "bottom", "top")}},
        "particles": [{"id": p.id, "position_m": [p.x, p.y, p.z], "radius_m": p.radius,
                       "hydraulic_radius_m": p.hydraulic_radius} for p in spheres],
    }
    summary.update(summary_extra or {})
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "summary.json"), "w") as out:
        json.dump(summary, out)
    with h5py.File(os.path.join(folder, f"fields_{step:08d}.h5"), "w") as h:
        for name, data, unit in (("speed", f.speed, "m/s"), ("velocity", f.velocity, "m/s"),
                                 ("pressure", f.pressure, "Pa (gauge)"), ("density", 1000.0 * f.density, "kg/m^3"),
                                 ("solid_fraction", f.solid_fraction, "1")):
            h.create_dataset(name, data=data).attrs["units"] = unit
        for k, v in (("step", step), ("time", 1.0), ("dx", dx), ("nx", nx), ("ny", ny), ("nz", nz), ("dt", 1.0),
                     ("tau", 0.8), ("nu", 1e-6)):
            h.attrs[k] = v
    return folder


def write_run2d(folder, speed, solid_fraction, dx, disks=(), velocity=None, step=10, summary_extra=None):
    """A 2D run folder as lbdem writes one (summary.json and fields_<step>.h5, datasets [ny][nx]):
    pressure sides at the top (inlet) and the bottom, walls left and right; summary_extra adds to
    (or replaces) summary.json's keys, e.g. an irrigation or packing block."""
    import json
    import os

    import h5py
    f = fields(speed, solid_fraction, dx, velocity)
    ny, nx = f.speed.shape
    w = 1.0 - f.solid_fraction
    summary = {
        "lattice": {"nx": nx, "ny": ny},
        "max_speed_m_per_s": float(f.speed[w > 0].max()),
        "mean_speed_m_per_s": float((w * f.speed).sum() / w.sum()),
        "boundaries": {"top": {"type": "pressure", "mean_pressure_pa": 1e-3, "outward_flux_m2_per_s": -1e-7},
                       "bottom": {"type": "pressure", "mean_pressure_pa": 0.0, "outward_flux_m2_per_s": 1e-7},
                       **{s: {"type": "wall", "outward_flux_m2_per_s": 0.0} for s in ("left", "right")}},
        "particles": [{"id": p.id, "position_m": [p.x, p.y], "radius_m": p.radius,
                       "hydraulic_radius_m": p.hydraulic_radius} for p in disks],
    }
    summary.update(summary_extra or {})
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "summary.json"), "w") as out:
        json.dump(summary, out)
    with h5py.File(os.path.join(folder, f"fields_{step:08d}.h5"), "w") as h:
        for name, data, unit in (("speed", f.speed, "m/s"), ("velocity", f.velocity, "m/s"),
                                 ("pressure", f.pressure, "Pa (gauge)"), ("density", 1000.0 * f.density, "kg/m^3"),
                                 ("solid_fraction", f.solid_fraction, "1")):
            h.create_dataset(name, data=data).attrs["units"] = unit
        for k, v in (("step", step), ("time", 1.0), ("dx", dx), ("nx", nx), ("ny", ny), ("dt", 1.0), ("tau", 0.8),
                     ("nu", 1e-6)):
            h.attrs[k] = v
    return folder
