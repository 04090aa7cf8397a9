#!/usr/bin/python3
"""The leach of a run end to end (docs/outputs.md#leach), on the fixed bed of cases/fixed_bed.toml.

leach_run.py LBDEM MPIEXEC CASES SCRATCH

Its 18 disks hold 400 mol/m^3 of mineral, 1.5 mol of reagent per mol, leached by 100 mol/m^3 of
reagent fed at the top for 3.5 days, by when none is left. Checked, with the programs users read them with (csv,
json, h5py, VTK's reader):
  - the balances of summary.json's leach block and of every row of recovery.csv: the reagent that
    came in less what went out is 1.5 x the mineral dissolved, and the product that went out (plus
    what diffused back into the feed) is the mineral dissolved, to 1e-6 of each (the steady
    solves hold the lattice's holding to 1e-7 of what reacts: leach.steady_tolerance);
  - the curve: time and extraction never fall, the extraction ends at 1 (every core used up);
  - 2 ranks give the 1-rank curve to 1e-9 (the populations are the same to the bit, the sums over
    the blocks differ in round-off, and each solve stops at the same window);
  - the species' fields (HDF5): the reagent and the product not below 0, the solid at 0, the
    effluent's reagent not above the feed's (to 1e-4); the particles' conversion (VTK) in [0, 1]
    early, 1 at the end;
  - with leach.grade_spread = 0.5: the particles' molar densities within the truncated
    lognormal's bounds and the mineral at the start their sum, the balances, and the conversion
    falling with rho_B R_h^2 while they leach (the shell-controlled core's time).
"""
import csv
import glob
import json
import math
import os
import subprocess
import sys

import h5py
import numpy as np

lbdem, mpiexec, cases, scratch = sys.argv[1:5]
failures = []
FEED = 100.0
LEACH = [
    "leach.side=top", "leach.duration=3e5", f"leach.reagent_concentration={FEED}",
    "leach.reagent_diffusivity=2e-8", "leach.rate_constant=1e-5", "leach.shell_diffusivity=2e-11",
    "leach.molar_density=400", "leach.stoichiometry=1.5", "leach.conversion_step=0.1",
    "leach.steady_tolerance=1e-7", "leach.snapshots=12", "output.interval=400", "output.vtk=true",
    "output.hdf5=true",
]


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(out, ranks, *extra):
    cmd = [lbdem, "run", os.path.join(cases, "fixed_bed.toml"), "--out", out, "--overwrite",
           "--quiet", "--set", *LEACH, *extra]
    if ranks > 1:
        cmd = [mpiexec, "-n", str(ranks), "--oversubscribe", *cmd]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"leach_run.py: {ranks} rank(s) exited {r.returncode}")
    with open(os.path.join(out, "recovery.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return rows, summary["leach"]


one = os.path.join(scratch, "leach_run_1")
rows, leach = run(one, 1)
check(abs(leach["reagent_balance"]) < 1e-6, f"summary reagent balance {leach['reagent_balance']:.2e}")
check(abs(leach["product_balance"]) < 1e-6, f"summary product balance {leach['product_balance']:.2e}")
worst_reagent = worst_product = 0.0
for r in rows[1:]:
    dissolved = float(r["mineral_dissolved_mol"])
    worst_reagent = max(worst_reagent,
                        abs(float(r["reagent_consumed_mol"]) - 1.5 * dissolved) / (1.5 * dissolved))
    # product_out counts the product leaving through the outlet; the summary's product_into_feed
    # (a few 1e-4 of it here) diffused out through the inlet.
    worst_product = max(worst_product, (float(r["product_out_mol"]) - dissolved) / dissolved)
check(worst_reagent < 1e-6, f"every row: reagent consumed = 1.5 x dissolved to {worst_reagent:.2e}")
check(-1e-2 < worst_product < 1e-6,
      f"every row: product out within the back-diffusion of the dissolved ({worst_product:.2e})")
times = [float(r["time_s"]) for r in rows]
extraction = [float(r["extraction"]) for r in rows]
check(all(b >= a for a, b in zip(times, times[1:])), "time never falls")
check(all(b >= a for a, b in zip(extraction, extraction[1:])), "extraction never falls")
check(extraction[-1] > 1 - 1e-9 and extraction[-1] <= 1 + 1e-12,
      f"extraction at the end {extraction[-1]:.12f}")
check(abs(leach["extraction"] - extraction[-1]) < 1e-8, "summary's extraction is the curve's last")

# 2 ranks: the same curve.
rows2, _ = run(os.path.join(scratch, "leach_run_2"), 2)
check(len(rows2) == len(rows), f"2 ranks: {len(rows2)} rows, 1 rank {len(rows)}")
if len(rows2) == len(rows):
    worst = 0.0
    for a, b in zip(rows, rows2):
        for key in ("time_s", "extraction", "effluent_product_mol_per_m3", "reagent_in_mol",
                    "mineral_dissolved_mol"):
            x, y = float(a[key]), float(b[key])
            worst = max(worst, abs(x - y) / max(abs(x), 1e-300))
    check(worst < 1e-9, f"2 ranks against 1: largest relative difference {worst:.2e}")

# The species' fields of the last leach step, and the particles' conversion.
last = sorted(glob.glob(os.path.join(one, "leach_*.h5")))[-1]
with h5py.File(last, "r") as f:
    reagent, product = f["reagent"][...], f["product"][...]
    check(reagent.shape == (200, 100), f"{os.path.basename(last)}: reagent {reagent.shape}")
    # Not asserted: the largest, above the feed's by up to the scheme's own second-order error
    # where the carrier turns around a particle, (tau- - 1/2) U / R (tests/coupling/leach/
    # test_conserving_carrier.cpp): 2 % here, at a solute step that lets the fastest pore speed
    # cross 0.25 node. It decays over a particle's size: the effluent, clear of the bed, is held
    # to the feed within 1e-4.
    check(float(reagent.min()) >= 0.0,
          f"reagent from {reagent.min():.3g} (largest {reagent.max():.4g}) mol/m^3, feed {FEED}")
    check(leach["effluent_reagent_mol_per_m3"] <= FEED * (1.0 + 1e-4),
          f"the effluent's reagent {leach['effluent_reagent_mol_per_m3']:.6g} mol/m^3, feed {FEED}")
    check(float(product.min()) >= -1e-9 * max(float(product.max()), 1e-300),
          f"product from {product.min():.3g} to {product.max():.3g} mol/m^3")
    check(int((reagent == 0).sum()) > 1000, f"{int((reagent == 0).sum())} solid nodes at 0")

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # noqa: E402

vtp = sorted(glob.glob(os.path.join(one, "leach_particles_*.vtp")))
reader = vtkXMLPolyDataReader()
reader.SetFileName(vtp[-1])
reader.Update()
data = reader.GetOutput().GetPointData()
conversion = data.GetArray("conversion")
check(conversion is not None and conversion.GetNumberOfTuples() == 18,
      f"{os.path.basename(vtp[-1])}: conversion of the 18 particles")
if conversion is not None:
    values = [conversion.GetValue(k) for k in range(conversion.GetNumberOfTuples())]
    check(min(values) > 1 - 1e-9 and max(values) <= 1.0, f"conversion at the end {min(values):.9f}")
first = vtkXMLPolyDataReader()
first.SetFileName(vtp[0])
first.Update()
early = first.GetOutput().GetPointData().GetArray("conversion")
values = [early.GetValue(k) for k in range(early.GetNumberOfTuples())]
check(0.0 < min(values) and max(values) < 1.0, f"{os.path.basename(vtp[0])}: conversion "
      f"{min(values):.3f} to {max(values):.3f}, the top's first")

# A spread of grades (coefficient of variation 0.5 about the 400 mol/m^3): every particle's molar
# density within the truncated lognormal's bounds, exp(+-3 sigma - sigma^2/2) over its mean; the
# mineral at the start the sum of each particle's (molar density x its area); the balances; and
# while they leach, the conversion falling with rho_B R_h^2, as the shell-controlled core's time
# to a conversion rises (tau_d = sigma rho_B R^2 / (4 D_e C_s)).
spread = os.path.join(scratch, "leach_run_spread")
_, leach_spread = run(spread, 1, "leach.grade_spread=0.5")
check(abs(leach_spread["reagent_balance"]) < 1e-6 and abs(leach_spread["product_balance"]) < 1e-6,
      f"spread: balances {leach_spread['reagent_balance']:.2e}, {leach_spread['product_balance']:.2e}")
sigma = math.sqrt(math.log(1.0 + 0.5 ** 2))
phi = lambda x: 0.5 * math.erfc(-x / math.sqrt(2.0))  # noqa: E731
mean = (phi(3.0 - sigma) - phi(-3.0 - sigma)) / (phi(3.0) - phi(-3.0))
low, high = (400.0 * math.exp(b * sigma - 0.5 * sigma * sigma) / mean for b in (-3.0, 3.0))
snapshots = []
for name in sorted(glob.glob(os.path.join(spread, "leach_particles_*.vtp"))):
    r = vtkXMLPolyDataReader()
    r.SetFileName(name)
    r.Update()
    d = r.GetOutput().GetPointData()
    snapshots.append({key: np.array([d.GetArray(key).GetValue(k) for k in range(d.GetArray(key).GetNumberOfTuples())])
                      for key in ("conversion", "molar_density", "hydraulic_radius")})
rho, rh = snapshots[0]["molar_density"], snapshots[0]["hydraulic_radius"]
print(f"spread: molar densities {rho.min():.1f} to {rho.max():.1f} mol/m^3 (bounds {low:.1f}, "
      f"{high:.1f}), coefficient of variation {rho.std() / rho.mean():.3f} over {len(rho)}")
check(rho.min() >= low * (1 - 1e-12) and rho.max() <= high * (1 + 1e-12) and rho.std() > 0.1 * rho.mean(),
      "spread: the molar densities differ, within the truncated lognormal's bounds")
held = float((rho * math.pi * rh ** 2).sum())
check(abs(held / leach_spread["initial_mineral_mol_per_m"] - 1.0) < 1e-12,
      f"spread: the mineral at the start is the particles' sum ({held:.12g})")
leaching = next(s for s in snapshots if s["conversion"].min() < 0.9)
correlation = float(np.corrcoef(leaching["conversion"], rho * rh ** 2)[0, 1])
check(correlation < -0.8, f"spread: conversion against rho_B R_h^2, correlation {correlation:.3f}")

if failures:
    sys.exit(f"leach_run.py: {len(failures)} check(s) failed")
print("leach_run.py: all checks passed")
