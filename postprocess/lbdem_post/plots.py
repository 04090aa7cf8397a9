"""Pictures of a run (matplotlib, Agg): the speed field with the particles outlined (Figs. 8, 9,
11), the zoomed vector plot at the fastest pore throat (Fig. 8's inset), the speed distribution
(Figs. 10, 12), the seepage channels (Fig. 6c) and the flow zones. Speeds are drawn in cm/s, as
in the paper; lengths in m. Every file is written under a temporary name and renamed.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from . import manifest  # noqa: E402

CM = 100.0  # m/s -> cm/s


def _save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)
    manifest.record(path)
    return path


def _figsize(nx, ny, width=4.0, extra=2.2):
    big = max(nx, ny)
    return (width * nx / big + extra, width * ny / big + 0.6)


def outline_particles(ax, particles, colour="white", contact=True, lw=0.6):
    """Solid circle: the disk the fluid sees (hydraulic radius); dashed: the contact radius
    (as Fig. 7 draws the contact buffer)."""
    for p in particles:
        ax.add_patch(Circle((p.x, p.y), p.hydraulic_radius, fill=False, lw=lw, color=colour))
        if contact and p.radius != p.hydraulic_radius:
            ax.add_patch(Circle((p.x, p.y), p.radius, fill=False, lw=0.4 * lw, ls="--", color=colour))


def speed_map(fields, particles, path, title=None, channel=None, image_channel=None, mark_max=True,
              units_label=None):
    """The speed as a colour map (cm/s) with the particles outlined; optionally the channels."""
    nx, ny, dx = fields.nx, fields.ny, fields.dx
    fig, ax = plt.subplots(figsize=_figsize(nx, ny), dpi=150)
    image = ax.imshow(fields.speed * CM, origin="lower", extent=(0, nx * dx, 0, ny * dx), cmap="jet",
                      interpolation="nearest")
    outline_particles(ax, particles)
    if image_channel is not None:
        p = image_channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="white", lw=1.0, ls="--", label="channel of the image")
    if channel is not None:
        p = channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="red", lw=1.2, label="channel of the field")
    if mark_max:
        w = fields.fluid
        j, i = np.unravel_index(np.argmax(np.where(w > 0, fields.speed, -np.inf)), fields.speed.shape)
        ax.plot((i + 0.5) * dx, (j + 0.5) * dx, marker="+", color="magenta", ms=7, mew=1.2,
                label=f"max {CM * fields.speed[j, i]:.3g} cm/s")
    if channel is not None or image_channel is not None or mark_max:
        ax.legend(loc="upper right", fontsize=5, framealpha=0.6)
    bar = fig.colorbar(image, ax=ax, shrink=0.85)
    bar.set_label(units_label or "speed [cm/s]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_xlim(0, nx * dx)
    ax.set_ylim(0, ny * dx)
    ax.set_title(title or f"speed, t = {fields.time:.4g} s", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def zoom_vectors(fields, particles, centre, half, path, title=None, arrows=24):
    """Velocity vectors (length relative to the speed) around `centre` in a square of half-side
    `half` (m), over the speed colour map, particles outlined: the zoomed view of Fig. 8."""
    dx = fields.dx
    i0 = max(0, int(np.floor((centre[0] - half) / dx)))
    i1 = min(fields.nx, int(np.ceil((centre[0] + half) / dx)))
    j0 = max(0, int(np.floor((centre[1] - half) / dx)))
    j1 = min(fields.ny, int(np.ceil((centre[1] + half) / dx)))
    fig, ax = plt.subplots(figsize=(4.8, 4.0), dpi=150)
    sub = fields.speed[j0:j1, i0:i1] * CM
    image = ax.imshow(sub, origin="lower", extent=(i0 * dx, i1 * dx, j0 * dx, j1 * dx), cmap="jet",
                      interpolation="nearest", alpha=0.55)
    step = max(1, int(np.ceil(max(i1 - i0, j1 - j0) / arrows)))
    jj, ii = np.mgrid[j0:j1:step, i0:i1:step]
    u = fields.velocity[jj, ii, 0]
    v = fields.velocity[jj, ii, 1]
    keep = fields.fluid[jj, ii] >= 0.5
    vmax = float(np.max(np.hypot(u, v)[keep])) if keep.any() else 1.0
    ax.quiver((ii[keep] + 0.5) * dx, (jj[keep] + 0.5) * dx, u[keep], v[keep], angles="xy", scale_units="xy",
              scale=vmax / (step * dx * 0.95) if vmax > 0 else 1.0, width=0.004, color="k")
    outline_particles(ax, particles, colour="black", lw=0.9)
    ax.plot(centre[0], centre[1], marker="o", mfc="none", color="magenta", ms=6)
    ax.set_xlim(i0 * dx, i1 * dx)
    ax.set_ylim(j0 * dx, j1 * dx)
    ax.set_aspect("equal")
    bar = fig.colorbar(image, ax=ax, shrink=0.85)
    bar.set_label("speed [cm/s]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "velocity vectors at the fastest pore throat", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def distribution_plot(curves, path, measured=None, title=None, mark=True):
    """Percent of the fluid area per speed bin against the bin's centre speed (cm/s).

    curves: [(label, distribution dict)]; measured: a dict of distribution.read_measured."""
    fig, ax = plt.subplots(figsize=(5.0, 3.6), dpi=150)
    for k, (label, d) in enumerate(curves):
        e = d["edges"]
        c = 0.5 * (e[:-1] + e[1:]) * CM
        (line,) = ax.plot(c, d["percent"], lw=1.2, marker="o", ms=2.0, label=label)
        if mark:
            ax.axvline(d["mode"] * CM, color=line.get_color(), lw=0.6, ls=":")
            ax.plot([d["max"] * CM], [0.0], marker="v", color=line.get_color(), ms=5, clip_on=False)
    if measured is not None:
        ax.plot(measured["centres"] * CM, measured["percent"], "ks", ms=3.0, mfc="none", lw=0.8, ls="--",
                label=f"measured ({os.path.basename(measured['path'])})")
    ax.set_xlabel("speed [cm/s]")
    ax.set_ylabel("percent of the fluid area per bin [%]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    ax.set_title(title or "speed distribution (dotted: mode, triangle: max)", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def channel_plot(fields, particles, channel, image_channel, pore_up, pixel, path, title=None):
    """(a) the pore space of the image (white) with its channel in red, as Fig. 6c; (b) the speed
    with the field's channel (red) and the image's (white, dashed)."""
    nx, ny, dx = fields.nx, fields.ny, fields.dx
    w, h = _figsize(nx, ny, extra=0.9)
    fig, axes = plt.subplots(1, 2, figsize=(2 * w + 0.8, h), dpi=150)
    ax = axes[0]
    if pore_up is not None:
        ax.imshow(pore_up.astype(float), origin="lower", cmap="gray", vmin=0, vmax=1,
                  extent=(0, pore_up.shape[1] * pixel, 0, pore_up.shape[0] * pixel), interpolation="nearest")
    if image_channel is not None:
        p = image_channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="red", lw=1.2, label="channel of the image")
    if channel is not None:
        p = channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="deepskyblue", lw=0.8, ls="--", label="channel of the field")
    ax.set_title("(a) pore space (white) and its channel", fontsize=7)
    ax.legend(loc="upper right", fontsize=5, framealpha=0.7)
    ax = axes[1]
    image = ax.imshow(fields.speed * CM, origin="lower", extent=(0, nx * dx, 0, ny * dx), cmap="jet",
                      interpolation="nearest")
    outline_particles(ax, particles, contact=False, lw=0.5)
    if image_channel is not None:
        p = image_channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="white", lw=0.9, ls="--", label="channel of the image")
    if channel is not None:
        p = channel["points_m"]
        ax.plot(p[:, 0], p[:, 1], color="red", lw=1.2, label="channel of the field")
    ax.set_title("(b) speed and the channels", fontsize=7)
    ax.legend(loc="upper right", fontsize=5, framealpha=0.7)
    fig.colorbar(image, ax=ax, shrink=0.85).set_label("speed [cm/s]")
    for ax in axes:
        ax.set_xlim(0, nx * dx)
        ax.set_ylim(0, ny * dx)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    if title:
        fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def zones_plot(fields, particles, labels, throats, path, title=None):
    """Stagnant / transition / flow zones (solid cells grey) with the open throats' centres."""
    nx, ny, dx = fields.nx, fields.ny, fields.dx
    z = labels.astype(float)
    z[fields.fluid < 0.5] = 3
    cmap = ListedColormap(["#2c3e91", "#7fc97f", "#e8412c", "#b0b0b0"])
    fig, ax = plt.subplots(figsize=_figsize(nx, ny), dpi=150)
    ax.imshow(z, origin="lower", extent=(0, nx * dx, 0, ny * dx), cmap=cmap, vmin=-0.5, vmax=3.5,
              interpolation="nearest")
    outline_particles(ax, particles, colour="black", contact=False, lw=0.5)
    open_t = [t for t in throats if t["open"]]
    if open_t:
        c = np.array([t["centre_m"] for t in open_t])
        s = np.array([t["speed_m_per_s"] for t in open_t]) * CM
        sc = ax.scatter(c[:, 0], c[:, 1], c=s, s=9, cmap="viridis", edgecolors="k", linewidths=0.3, zorder=3)
        fig.colorbar(sc, ax=ax, shrink=0.7).set_label("speed at throat centre [cm/s]")
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(color="#2c3e91", label="stagnant"), Patch(color="#7fc97f", label="transition"),
                       Patch(color="#e8412c", label="flow"), Patch(color="#b0b0b0", label="solid")],
              loc="upper right", fontsize=5, framealpha=0.7)
    ax.set_xlim(0, nx * dx)
    ax.set_ylim(0, ny * dx)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "flow zones and pore throats", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def maxima_plot(cases, paper, path):
    """Max and mode speeds of a sweep against the irrigation rate and the porosity, with the
    paper's (log scale: lbdem's and the paper's differ by an order of magnitude).

    cases: [dict(rate, porosity, max, mode)] in m/s; paper: [dict(rate, porosity, max_cm, peak_cm)]."""
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.2), dpi=150)
    for ax, key, other, fixed, label in ((axes[0], "rate", "porosity", 0.35, "irrigation rate Q [mL/s]"),
                                         (axes[1], "porosity", "rate", 0.5, "porosity n")):
        sel = [c for c in cases if c.get(key) is not None
               and (c.get(other) is None or abs(c[other] - fixed) < 5e-3)]
        sel.sort(key=lambda c: c[key])
        if sel:
            x = [c[key] for c in sel]
            ax.plot(x, [CM * c["max"] for c in sel], "o-", color="C3", label="max (lbdem)")
            ax.plot(x, [CM * c["mode"] for c in sel], "s-", color="C0", label="mode (lbdem)")
        ps = sorted([p for p in paper if abs(p[other] - fixed) < 5e-3], key=lambda p: p[key])
        if ps:
            ax.plot([p[key] for p in ps], [p["max_cm"] for p in ps], "o--", mfc="none", color="C3",
                    label="max (paper)")
            ax.plot([p[key] for p in ps], [p["peak_cm"] for p in ps], "s--", mfc="none", color="C0",
                    label="peak (paper)")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("speed [cm/s]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6)
        ax.set_title(f"at {'n = 35 %' if key == 'rate' else 'Q = 0.5 mL/s'}", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)
