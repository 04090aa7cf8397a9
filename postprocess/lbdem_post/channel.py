"""The main seepage channel (the red line of Fig. 6c, the high-speed path of Fig. 8).

Method (our choice; the paper draws its line by eye):

* Through a simulated field: the path from the inlet row to the outlet row of least travel time,
  i.e. the minimum over paths of the integral of ds / (u + eps), where u is the speed, on the
  graph of cells that are mostly fluid (fluid fraction >= 1/2) joined to their 8 neighbours (a
  diagonal step is allowed when at least one of the two cells beside it is passable). A step
  between cells a and b costs |ab| (c_a + c_b) / 2 with c = 1 / (u + eps), eps = 1e-3 of the
  maximum speed (so that stagnant cells are costly but finite). Solved with Dijkstra's algorithm
  (scipy.sparse.csgraph) from all inlet-row cells at once. The path follows the fast lanes: in a
  field with one fast lane it is that lane.
* Through a binary image of the section (pore space alone, no flow): the same search with the
  speed replaced by the proxy d^p, d the Euclidean distance of a pore pixel to the nearest solid
  (scipy.ndimage.distance_transform_edt; the side walls of the run count as solid), p = 2 by
  default (the centre-line speed of a Poiseuille gap grows as its half-width squared), so that
  the path keeps to the middle of the widest pores.
* Comparison: both paths as polylines in metres, resampled every 1/10 of the finer grid spacing;
  for each point of one path the distance to the nearest point of the other. Reported: the mean
  distance each way and their average, the (symmetric) Hausdorff distance, and the fraction of
  the field channel's length that lies within a tolerance of the image channel (default: the mean
  contact radius of the particles, else 10 lattice spacings).
"""
import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

EPS_FRACTION = 1e-3

_STEPS = ((1, 0, 1.0), (0, 1, 1.0), (1, 1, np.sqrt(2.0)), (1, -1, np.sqrt(2.0)))


def side_cells(shape, side):
    """Mask of the row or column of cells along a side of an [ny][nx] grid (row 0 = bottom)."""
    m = np.zeros(shape, bool)
    if side == "bottom":
        m[0, :] = True
    elif side == "top":
        m[-1, :] = True
    elif side == "left":
        m[:, 0] = True
    elif side == "right":
        m[:, -1] = True
    else:
        raise ValueError(f"unknown side {side!r}")
    return m


def min_cost_path(cost, passable, sources, targets):
    """Least-cost 8-connected path of cells from any source cell to any target cell.

    cost [ny][nx]: cost per unit length of each cell (> 0); the step between neighbours a, b
    costs |ab| (cost_a + cost_b) / 2 (|ab| = 1 or sqrt 2 cells). Returns (cells [(j, i)] from
    source to target, total cost in cell lengths), or (None, inf) when no path exists."""
    ny, nx = cost.shape
    ok = passable & np.isfinite(cost)
    idx = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, w = [], [], []
    for dj, di, length in _STEPS:
        # cells a = (j, i), b = (j + dj, i + di), both inside the grid
        j0, j1 = max(0, -dj), ny - max(0, dj)
        i0, i1 = max(0, -di), nx - max(0, di)
        a = (slice(j0, j1), slice(i0, i1))
        b = (slice(j0 + dj, j1 + dj), slice(i0 + di, i1 + di))
        both = ok[a] & ok[b]
        if dj and di:  # no corner cutting between two blocked cells
            side1 = ok[(slice(j0 + dj, j1 + dj), slice(i0, i1))]
            side2 = ok[(slice(j0, j1), slice(i0 + di, i1 + di))]
            both &= side1 | side2
        ia, ib = idx[a][both], idx[b][both]
        c = length * 0.5 * (cost[a][both] + cost[b][both])
        rows += [ia, ib]
        cols += [ib, ia]
        w += [c, c]
    rows, cols, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
    graph = coo_matrix((w, (rows, cols)), shape=(ny * nx, ny * nx)).tocsr()
    src = idx[sources & ok]
    dst = idx[targets & ok]
    if len(src) == 0 or len(dst) == 0:
        return None, np.inf
    dist, pred, _ = dijkstra(graph, directed=False, indices=src, min_only=True, return_predecessors=True)
    k = dst[np.argmin(dist[dst])]
    if not np.isfinite(dist[k]):
        return None, np.inf
    total = float(dist[k])
    path = [k]
    while pred[k] >= 0:
        k = pred[k]
        path.append(k)
    path.reverse()
    return [(int(p // nx), int(p % nx)) for p in path], total


def cells_to_points(cells, spacing):
    """Cell centres ((i + 1/2) h, (j + 1/2) h) of a path of (j, i) cells, as an (n, 2) array."""
    a = np.asarray(cells, float)
    return np.column_stack(((a[:, 1] + 0.5) * spacing, (a[:, 0] + 0.5) * spacing))


def polyline_length(points):
    p = np.asarray(points, float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def field_channel(speed, fluid, inlet, outlet, dx, eps_fraction=EPS_FRACTION):
    """Channel through a speed field: dict with cells, points_m, length, travel time, speeds."""
    smax = float(speed[fluid > 0].max()) if np.any(fluid > 0) else 0.0
    eps = max(eps_fraction * smax, 1e-300)
    passable = fluid >= 0.5
    cost = 1.0 / (np.maximum(speed, 0.0) + eps)
    cells, total = min_cost_path(cost, passable, side_cells(speed.shape, inlet), side_cells(speed.shape, outlet))
    if cells is None:
        return None
    pts = cells_to_points(cells, dx)
    along = np.array([speed[j, i] for j, i in cells])
    length = polyline_length(pts)
    time = total * dx
    return {
        "cells": cells,
        "points_m": pts,
        "length_m": length,
        "travel_time_s": time,
        "mean_speed_m_per_s": length / time if time > 0 else 0.0,
        "min_speed_m_per_s": float(along.min()),
        "max_speed_m_per_s": float(along.max()),
        "eps_m_per_s": eps,
    }


def pore_distance(pore_up, walls=()):
    """Distance of every pore pixel to the nearest solid, in pixels (0 in the solid); the sides in
    `walls` count as solid just outside the image. pore_up is [rows][cols] with row 0 at the
    bottom."""
    pad = {s: 1 if s in walls else 0 for s in ("left", "right", "bottom", "top")}
    a = np.pad(pore_up, ((pad["bottom"], pad["top"]), (pad["left"], pad["right"])), constant_values=False)
    d = ndimage.distance_transform_edt(a)
    return d[pad["bottom"]: d.shape[0] - pad["top"], pad["left"]: d.shape[1] - pad["right"]]


def image_channel(pore_up, pixel, inlet, outlet, walls=(), power=2.0, eps_fraction=EPS_FRACTION):
    """Channel through the pore space of a binary image (row 0 = bottom) of pixel size `pixel`."""
    d = pore_distance(pore_up, walls)
    proxy = d ** power
    eps = max(eps_fraction * float(proxy.max()), 1e-300)
    cost = 1.0 / (proxy + eps)
    cells, total = min_cost_path(cost, pore_up, side_cells(d.shape, inlet), side_cells(d.shape, outlet))
    if cells is None:
        return None
    pts = cells_to_points(cells, pixel)
    width = np.array([d[j, i] for j, i in cells]) * pixel
    return {
        "cells": cells,
        "points_m": pts,
        "length_m": polyline_length(pts),
        "narrowest_half_width_m": float(width.min()),
        "mean_half_width_m": float(width.mean()),
        "cost_power": power,
        "distance": d * pixel,
    }


def resample(points, step):
    """Points along a polyline every `step` (or closer), vertices included."""
    p = np.asarray(points, float)
    if len(p) < 2:
        return p.copy()
    out = [p[:1]]
    for a, b in zip(p[:-1], p[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step)))
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(a + t * (b - a))
    return np.vstack(out)


def compare(a_points, b_points, step, within):
    """Distances between two polylines (m): means each way, their average, Hausdorff, and the
    fraction of a's length within `within` of b."""
    a = resample(a_points, step)
    b = resample(b_points, step)
    dab = cKDTree(b).query(a)[0]
    dba = cKDTree(a).query(b)[0]
    return {
        "mean_distance_m": 0.5 * (float(dab.mean()) + float(dba.mean())),
        "mean_field_to_image_m": float(dab.mean()),
        "mean_image_to_field_m": float(dba.mean()),
        "hausdorff_m": float(max(dab.max(), dba.max())),
        "within_m": float(within),
        "fraction_within": float(np.mean(dab <= within)),
        "resample_step_m": float(step),
    }
