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
