"""The leach of a run in its report: lbdem's figures (summary.json's `leach`), the recovery curve
(recovery.csv) and the particles' conversion over the flow's speed (leach_particles_<step>.vtp),
as docs/outputs.md ("Leach") describes them. Nothing recomputed: the figures are lbdem's."""
import glob
import os
import re

import numpy as np

from . import InputError
from . import fmt_number as _fmt
from . import fmt_percent, geometry, io, plots

RECOVERY_COLUMNS = ("time_s", "time_days", "extraction", "effluent_product_mol_per_m3")
PARTICLE_ARRAYS = ("id", "hydraulic_radius", "conversion")
DAY = 86400.0


def read_recovery(path):
    """recovery.csv's columns by name (its first line a comment, then the header)."""
    rec = np.atleast_1d(np.genfromtxt(path, delimiter=",", skip_header=1, names=True))
    missing = [c for c in RECOVERY_COLUMNS if c not in (rec.dtype.names or ())]
    if missing:
        raise InputError(path, f"no column {missing[0]!r} (a leach's recovery.csv expected)")
    return rec


def read_particles(path):
    """A leach_particles_<step>.vtp: {"centre": (n, 3) [m], and each point array by name}."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    poly = reader.GetOutput()
    arrays = poly.GetPointData()
    missing = [a for a in PARTICLE_ARRAYS if arrays.GetArray(a) is None]
    if poly.GetPoints() is None or missing:
        raise InputError(path, f"not a leach's particle file (no {'points' if not missing else repr(missing[0])})")
    out = {"centre": vtk_to_numpy(poly.GetPoints().GetData()).astype(float)}
    for k in range(arrays.GetNumberOfArrays()):
        out[arrays.GetArrayName(k)] = vtk_to_numpy(arrays.GetArray(k)).astype(float)
    return out


def snapshots(run_dir, recovery=None):
    """[(time_s, path)] of the particles' snapshots: leach_particles.pvd's, else the .vtp files with
    the time of their leach step's row in recovery.csv (row k after step k)."""
    pvd = os.path.join(run_dir, "leach_particles.pvd")
    if os.path.isfile(pvd):
        return [(t, p) for t, p in io.pvd_datasets(pvd) if os.path.isfile(p)]
    out = []
    for p in sorted(glob.glob(os.path.join(run_dir, "leach_particles_*.vtp"))):
        step = int(re.search(r"_(\d+)\.vtp$", p).group(1))
        t = float(recovery["time_s"][step]) if recovery is not None and step < len(recovery) else float("nan")
        out.append((t, p))
    return out


def widest(snaps):
    """(time_s, path, particles) of the snapshot whose conversions spread the most (max - min; the
    earliest of equals), or None without one."""
    best = None
    for t, path in sorted(snaps, key=lambda s: s[0]):
        parts = read_particles(path)
        spread = float(np.ptp(parts["conversion"])) if len(parts["conversion"]) else 0.0
        if best is None or spread > best[0]:
            best = (spread, t, path, parts)
    return None if best is None else best[1:]


def _plane(run, parts):
    """The pictures' plane (geometry) and the particles in it as disks with their conversions: a
    2D run's disks; a 3D run's spheres cut by its x-z section (the circles of the hydraulic radius)."""
    g = geometry.of(run)
    sec = g.section()
    c, rh = parts["centre"], parts["hydraulic_radius"]
    disks = [io.Particle(id=int(i), x=x[0], y=x[1], z=x[2] if g.dim == 3 else None, radius=r, hydraulic_radius=r)
             for i, x, r in zip(parts["id"], c, rh)]
    conversion = dict(zip((int(i) for i in parts["id"]), parts["conversion"]))
    if g.dim == 3:
        disks = [d for d in geometry.section_at(run.fields, disks, sec.y).particles if d.hydraulic_radius > 0]
    return sec, disks, [conversion[d.id] for d in disks]


def picture(run, run_dir):
    """{"recovery": recovery.png, "conversion": conversion.png} of the leach (each where its input
    is there), {} where the run has no leach."""
    if not run.summary.get("leach"):
        return {}
    pics, rec = {}, None
    path = os.path.join(run_dir, "recovery.csv")
    if os.path.isfile(path):
        rec = read_recovery(path)
        pics["recovery"] = plots.recovery_plot(rec["time_days"], rec["extraction"],
                                               rec["effluent_product_mol_per_m3"],
                                               os.path.join(run_dir, "recovery.png"),
                                               title=f"{run.name}: extraction and the effluent's product "
                                                     "(markers: leach steps)")
    snaps = snapshots(run_dir, rec)
    chosen = widest(snaps)
    if chosen is not None:
        t, _, parts = chosen
        sec, disks, conversion = _plane(run, parts)
        where = f", spheres cut by the x-z plane y = {sec.y:.4g} m" if sec.y is not None else ""
        c = parts["conversion"]
        pics["conversion"] = plots.conversion_map(
            sec.fields, disks, conversion, os.path.join(run_dir, "conversion.png"),
            title=f"{run.name}: conversion at day {t / DAY:.3g}, {c.min():.3g} to {c.max():.3g} (the widest "
                  f"spread of {len(snaps)} snapshots){where}, over the speed")
    return pics


def _amount(leach, name):
    """(value, unit) of an amount: `name_mol` (3D) or `name_mol_per_m` (2D, per metre of depth)."""
    if f"{name}_mol" in leach:
        return leach[f"{name}_mol"], "mol"
    return leach.get(f"{name}_mol_per_m"), "mol per m depth"


def section(summary, pics):
    """The report's lines on the leach (none without one)."""
    leach = summary.get("leach")
    if not leach:
        return []
    mineral, unit = _amount(leach, "initial_mineral")
    consumed, _ = _amount(leach, "reagent_consumed")
    fed, _ = _amount(leach, "reagent_in")
    dissolved, _ = _amount(leach, "mineral_dissolved")
    L = ["## Leach\n",
         f"A quasi-steady leach ({leach.get('model', '-').replace('_', ' ')} model) on the frozen flow for "
         f"{_fmt((leach.get('duration_s') or 0) / DAY, 4)} days: the reagent fed at the inlet and the product "
         "released brought to steady state on the particles' cores each leach step; from lbdem's summary.json "
         "and [recovery.csv](recovery.csv) (docs/outputs.md, Leach).\n",
         "| quantity | value |\n| --- | --- |",
         f"| extraction (mineral dissolved / initial) | {_fmt(leach.get('extraction'), 6)} "
         f"({fmt_percent(leach.get('extraction'))}) after {_fmt(leach.get('time_days'))} days |",
         f"| mineral at the start, dissolved | {_fmt(mineral)}, {_fmt(dissolved)} {unit} "
         f"(molar density {_fmt(leach.get('molar_density_mol_per_m3'))} mol/m^3) |",
         f"| effluent's product (grade), reagent at the end | {_fmt(leach.get('effluent_product_mol_per_m3'), 3)}, "
         f"{_fmt(leach.get('effluent_reagent_mol_per_m3'))} mol/m^3 |",
         f"| reagent fed, consumed | {_fmt(fed)}, {_fmt(consumed)} {unit} |",
         f"| reagent balance ((in - out - stoichiometry x dissolved) / in) | {_fmt(leach.get('reagent_balance'), 3)} |",
         f"| product balance ((out + into feed - released) / released) | {_fmt(leach.get('product_balance'), 3)} |",
         f"| permeability (Darcy), porosity, bed height | {_fmt(leach.get('permeability_m2'), 3)} m^2, "
         f"{_fmt(leach.get('porosity'))}, {_fmt(leach.get('bed_height_m'))} m |",
         f"| leach steps, solute steps, wall time | {leach.get('leach_steps', '-')}, {leach.get('solute_steps', '-')}, "
         f"{_fmt(leach.get('wall_time_s'))} s |",
         ""]
    if "recovery" in pics:
        L.append(f"![recovery]({os.path.basename(pics['recovery'])})\n")
    if "conversion" in pics:
        L.append("The particles of the snapshot whose conversions differ most (its day in the title), coloured by "
                 "their conversion over the flow's speed (grey, white the fastest): whether the particles along the "
                 "main seepage channels leach ahead of those in the slow pore space.\n")
        L.append(f"![conversion]({os.path.basename(pics['conversion'])})\n")
    return L


SWEEP_DAYS = (1.0, 3.0, 7.0)
SWEEP_LEVELS = (0.5, 0.9)


def _at(x, xs, ys):
    """ys at x, linear between the leach steps' ends (None outside the curve)."""
    if len(xs) == 0 or x < xs[0] or x > xs[-1]:
        return None
    return float(np.interp(x, xs, ys))


def curve_figures(run_dir):
    """A leached case's recovery curve as a sweep compares it: the extraction at SWEEP_DAYS and the
    days to each of SWEEP_LEVELS, linear between the leach steps' ends (the curve is concave, so
    this understates both a little, alike for every case); None where the curve does not reach."""
    rec = read_recovery(os.path.join(run_dir, "recovery.csv"))
    days, x = np.asarray(rec["time_days"], float), np.asarray(rec["extraction"], float)
    out = {"extraction_at_days": {f"{d:g}": _at(d, days, x) for d in SWEEP_DAYS}, "days_to": {}}
    for level in SWEEP_LEVELS:
        above = np.nonzero(x >= level)[0]
        if len(above) == 0:
            out["days_to"][f"{level:g}"] = None
            continue
        k = int(above[0])
        out["days_to"][f"{level:g}"] = (float(days[0]) if k == 0 else
                                        float(np.interp(level, x[k - 1:k + 1], days[k - 1:k + 1])))
    return out


def sweep_section(cases):
    """The sweep report's "Leach" lines for [(report row r, summary's leach block)], [] for none."""
    if not cases:
        return []
    L = ["## Leach (recovery curves)\n",
         "Each case's leach on its own bed and flow (the curve and the particles' conversion are in its "
         "report): the extraction after each number of days and the days to each extraction, linear between "
         "the quasi-steady steps' ends; the bed's permeability from its pressure drop and flux.\n",
         "| case | Q [mL/s] | n | permeability [m^2] | "
         + " | ".join(f"X at {d:g} d" for d in SWEEP_DAYS) + " | "
         + " | ".join(f"days to X = {v:g}" for v in SWEEP_LEVELS) + " | extraction at the end |",
         "| --- | --- | --- | --- | " + " | ".join("---" for _ in SWEEP_DAYS + SWEEP_LEVELS) + " | --- |"]
    for r, block in cases:
        f = curve_figures(r["path"])
        n = "-" if r["porosity"] is None else f"{100 * r['porosity']:.0f} %"
        xs = " | ".join(_fmt(f["extraction_at_days"][f"{d:g}"], 3) for d in SWEEP_DAYS)
        ts = " | ".join(_fmt(f["days_to"][f"{v:g}"], 3) for v in SWEEP_LEVELS)
        L.append(f"| [{r['name']}]({r['name']}/report.md) | {_fmt(r['rate'])} | {n} "
                 f"| {_fmt(block.get('permeability_m2'), 3)} | {xs} | {ts} | {_fmt(block.get('extraction'), 4)} |")
    L.append("")
    return L
