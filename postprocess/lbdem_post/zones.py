"""Flow zones and pore throats (section 5.2 of the paper): see ZONES_DEFINITION and
THROATS_DEFINITION below (also written into zones.json and throats.json)."""
import numpy as np
from scipy.spatial import Delaunay, QhullError

ZONES = ("stagnant", "transition", "flow")

ZONES_DEFINITION = """\
Zones. The paper names a fluid stagnant zone, a fluid transition zone and a fluid flow zone
(section 5.2) but gives no thresholds; ours are options, as fractions of a reference speed
u_ref, by default the maximum speed over the fluid (basis "max"; basis "mean" takes the mean
speed over the fluid, weighted by fluid fraction):
  stagnant    u <  a u_ref            (default a = 0.05)
  transition  a u_ref <= u < b u_ref  (default b = 0.5)
  flow        u >= b u_ref
Area fractions are of the fluid area: each cell counts with its fluid fraction
1 - solid_fraction, so the three add up to 1."""

THROATS_DEFINITION = """\
Pore throats. For each pair of neighbouring disks (an edge of the Delaunay triangulation of the
centres, scipy.spatial; all pairs for fewer than three disks or centres on a line), and for each
disk and each side wall of the run, the gap between the surfaces the fluid sees (hydraulic
radii, R_h r) along the line of centres (the narrowest passage between the two), its centre
(the midpoint of the gap) and the speed there (bilinear between cell centres). A pair is a
throat when the circle on the gap as diameter holds and touches no third disk (then the gap's
midpoint is a saddle of the distance to the solid: a constriction between two pore bodies); a pair with a gap <= 0 is closed (overlapping hydraulic disks). The gap
between the contact radii is given as well. Along each open gap the speed is sampled every dx/4
to find where it peaks (peak_offset_from_centre, a fraction of the gap; 0 = at the centre;
section 5.2: "the maximum fluid velocity is obtained at the centre of the pore throat")."""


def thresholds(speed, fluid, stagnant=0.05, flow=0.5, basis="max"):
    """(lower, upper) zone thresholds in m/s and the reference speed."""
    w = np.clip(fluid, 0.0, 1.0)
    if basis == "mean":
        ref = float((w * speed).sum() / w.sum())
    elif basis == "max":
        ref = float(speed[w > 0].max())
    else:
        raise ValueError(f"basis must be 'mean' or 'max', not {basis!r}")
    if not 0 <= stagnant <= flow:
        raise ValueError("zone thresholds: 0 <= stagnant <= flow expected")
    return stagnant * ref, flow * ref, ref


def classify(speed, lower, upper):
    """0 stagnant, 1 transition, 2 flow for every cell."""
    return np.where(speed < lower, 0, np.where(speed < upper, 1, 2))


def zone_fractions(speed, fluid, lower, upper, dx=1.0):
    labels = classify(speed, lower, upper)
    w = np.clip(fluid, 0.0, 1.0)
    total = w.sum()
    out = {}
    for k, name in enumerate(ZONES):
        a = float(w[labels == k].sum())
        out[name] = {"fraction": a / total, "area_m2": a * dx * dx}
    return out, labels


def _pairs(centres):
    n = len(centres)
    if n < 2:
        return set()
    if n >= 3:
        try:
            tri = Delaunay(centres)
            pairs = set()
            for s in tri.simplices:
                for a, b in ((s[0], s[1]), (s[1], s[2]), (s[0], s[2])):
                    pairs.add((min(a, b), max(a, b)))
            return pairs
        except QhullError:
            pass  # collinear centres
    return {(a, b) for a in range(n) for b in range(a + 1, n)}


def _empty(centre, half, centres, radii, skip, tol):
    d = np.hypot(centres[:, 0] - centre[0], centres[:, 1] - centre[1]) - radii
    d[list(skip)] = np.inf
    # strictly: where a third disk touches the circle the gap is no constriction (degenerate)
    return bool(np.all(d > half + tol))


def _profile(fields, p, q):
    """Speed sampled along segment p -> q every dx/4: (fraction along of the peak, peak speed)."""
    length = float(np.hypot(*(q - p)))
    n = max(2, int(np.ceil(length / (0.25 * fields.dx))) + 1)
    t = np.linspace(0.0, 1.0, n)
    pts = p[None, :] + t[:, None] * (q - p)[None, :]
    s = fields.speed_at(pts[:, 0], pts[:, 1])
    k = int(np.argmax(s))
    return float(t[k]), float(s[k])


def throats(particles, fields, walls=(), width=None, height=None):
    """List of throats (dicts) between neighbouring disks and between disks and side walls."""
    if not particles:
        return []
    dx = fields.dx
    width = fields.nx * dx if width is None else width
    height = fields.ny * dx if height is None else height
    centres = np.array([[p.x, p.y] for p in particles], float)
    rh = np.array([p.hydraulic_radius for p in particles], float)
    rc = np.array([p.radius for p in particles], float)
    tol = 1e-9 * max(width, height)
    out = []

    def record(kind, ids, a_pt, u, ra, gap, contact_gap, skip):
        centre = a_pt + u * (ra + 0.5 * gap)
        item = {
            "kind": kind,
            "particles": ids,
            "gap_m": float(gap),
            "contact_gap_m": float(contact_gap),
            "open": bool(gap > 0),
            "centre_m": [float(centre[0]), float(centre[1])],
        }
        if gap > 0:
            if not _empty(centre, 0.5 * gap, centres, rh, skip, tol):
                return
            item["speed_m_per_s"] = float(fields.speed_at(centre[0], centre[1]))
            p = a_pt + u * ra
            t, smax = _profile(fields, p, p + u * gap)
            item["peak_speed_m_per_s"] = smax
            item["peak_offset_from_centre"] = t - 0.5  # fraction of the gap, 0 = at the centre
        else:
            item["speed_m_per_s"] = None
        out.append(item)

    for a, b in sorted(_pairs(centres)):
        v = centres[b] - centres[a]
        d = float(np.hypot(*v))
        if d == 0:
            continue
        u = v / d
        record("particles", [particles[a].id, particles[b].id], centres[a], u, rh[a],
               d - rh[a] - rh[b], d - rc[a] - rc[b], (a, b))
    normals = {"left": (np.array([-1.0, 0.0]), lambda c: c[0]),
               "right": (np.array([1.0, 0.0]), lambda c: width - c[0]),
               "bottom": (np.array([0.0, -1.0]), lambda c: c[1]),
               "top": (np.array([0.0, 1.0]), lambda c: height - c[1])}
    for side in walls:
        u, dist = normals[side]
        for a, p in enumerate(particles):
            d = dist(centres[a])
            record("wall", [p.id, side], centres[a], u, rh[a], d - rh[a], d - rc[a], (a,))
    return out
