#!/usr/bin/python3
"""The shrinking-particle leach end to end (docs/outputs.md#leach): tests/cli/data/settling_leach.toml.

leach_settling.py LBDEM CASE SCRATCH

Its 14 disks are wholly mineral and dissolve from their surfaces; after every leach step the
pour's LIGGGHTS settles the shrunken bed and the flow is solved again on it. Checked:
  - every row of recovery.csv balances: the reagent that came in less what went out is the
    mineral dissolved (1 mol per mol), to 1e-6 of what came in, and the product that went out is
    the mineral dissolved less what diffused back into the feed (summary.json's balance of both
    to 1e-6: the steady solves hold the lattice's holding to 1e-7 of what reacts);
  - the mineral: dissolved plus what left in the fines is all there was, to 1e-9 (every disk is
    gone by the end; the law dissolves exactly what the lattice took up);
  - the bed: its height never rises from a row to the next (to 1e-5 m, the contacts' overlaps),
    ends below half of the start's while disks remain, and its permeability rises above the
    start's as the disks shrink; it settled once per leach step;
  - halving leach.conversion_step moves the extraction curve by less than 0.005 at every time of
    the coarser run's (the quasi-steady scheme's check, with the bed settled after every step);
  - stopped by SIGTERM after its fifth leach step and continued with --restart (the checkpoint
    holds the settled bed, the flow on it, the leach and the pour's LIGGGHTS), the run gives the
    uninterrupted run's recovery.csv and summary.json figures bitwise.
"""
import bisect
import csv
import json
import os
import signal
import subprocess
import sys

lbdem, case, scratch = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(out, *extra):
    cmd = [lbdem, "run", case, "--out", out, "--overwrite", "--quiet", "--set", *extra,
           "parallel.threads=2"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"leach_settling.py: {' '.join(cmd)} exited {r.returncode}")
    with open(os.path.join(out, "recovery.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return [{k: float(v) for k, v in row.items()} for row in rows], summary["leach"]


coarse = os.path.join(scratch, "settling_coarse")
rows, leach = run(coarse, "leach.conversion_step=0.04")
print(f"{len(rows) - 1} leach steps, extraction {leach['extraction']:.6f}, "
      f"{leach['settling_bed']['particles_left_as_fines']} disks left as fines")

worst_reagent = worst_product = 0.0
short = 0.0
for r in rows[1:]:
    dissolved = r["mineral_dissolved_mol"]
    worst_reagent = max(worst_reagent, abs(r["reagent_consumed_mol"] - dissolved) / r["reagent_in_mol"])
    # product_out is what left through the outlet; what diffused back into the feed (summary.json's
    # product_into_feed) is missing from it, so a row may be short by that, never over
    worst_product = max(worst_product, (r["product_out_mol"] - dissolved) / dissolved)
    short = min(short, (r["product_out_mol"] - dissolved) / dissolved)
print(f"largest imbalance: reagent {worst_reagent:.2e} of what came in, product {worst_product:.2e}")
check(worst_reagent < 1e-6, "every row's reagent balances to 1e-6 of what came in")
check(worst_product < 1e-6 and short > -1e-2,
      f"every row's product within the back-diffusion of the dissolved ({short:.2e})")
check(abs(leach["product_balance"]) < 1e-6, f"summary product balance {leach['product_balance']:.2e}")
check(abs(leach["reagent_balance"]) < 1e-6, f"summary reagent balance {leach['reagent_balance']:.2e}")

initial = leach["initial_mineral_mol_per_m"]
fines = leach["settling_bed"]["mineral_in_fines_mol_per_m"]
accounted = (leach["mineral_dissolved_mol_per_m"] + fines) / initial
print(f"dissolved + fines = {accounted:.12f} of the mineral; {rows[-1]['particles']:.0f} disks left")
check(rows[-1]["particles"] == 0, "every disk is gone by the end")
check(abs(accounted - 1.0) < 1e-9, "dissolved plus fines is all the mineral, to 1e-9")
check(abs(rows[-1]["mineral_in_fines_mol"] - fines) <= 1e-9 * initial,
      "recovery.csv's fines are summary.json's")

heights = [r["bed_height_m"] for r in rows if r["particles"] > 0]
rises = max(b - a for a, b in zip(heights, heights[1:]))
print(f"bed height {heights[0]:.5f} m to {heights[-1]:.5f} m; largest rise {rises:.2e} m")
check(rises < 1e-5, "the bed's height never rises from a row to the next")
check(heights[-1] < 0.5 * heights[0], "the bed falls below half its height while disks remain")
with_disks = [r for r in rows if r["particles"] > 0]
print(f"permeability {with_disks[0]['permeability_m2']:.4g} to {with_disks[-1]['permeability_m2']:.4g} m^2, "
      f"porosity {with_disks[0]['porosity']:.4f} to {with_disks[-1]['porosity']:.4f}")
check(with_disks[-1]["permeability_m2"] > with_disks[0]["permeability_m2"],
      "the permeability rises as the disks shrink")
check(leach["settling_bed"]["settlings"] == leach["leach_steps"], "the bed settled after every step")
check(abs(leach["settling_bed"]["bed_height_start_m"] - rows[0]["bed_height_m"]) < 1e-5 * rows[0]["bed_height_m"],
      "the start's bed is the first row's")

fine_rows, _ = run(os.path.join(scratch, "settling_fine"), "leach.conversion_step=0.02")
times = [r["time_s"] for r in fine_rows]


def extraction_at(t):
    k = bisect.bisect_left(times, t)
    if k == 0:
        return fine_rows[0]["extraction"]
    if k == len(times):
        return fine_rows[-1]["extraction"]
    a, b = fine_rows[k - 1], fine_rows[k]
    return a["extraction"] + (b["extraction"] - a["extraction"]) * (t - a["time_s"]) / (b["time_s"] - a["time_s"])


moved = max(abs(r["extraction"] - extraction_at(r["time_s"])) for r in rows)
print(f"halving the conversion step moves the extraction by at most {moved:.4f}")
check(moved < 0.005, "halving the conversion step moves the curve by less than 0.005")

# Stopped by SIGTERM after the fifth leach step (its checkpoint holds the flow, the settled bed,
# the pour's LIGGGHTS and the leach), then continued: the uninterrupted run's curve, bitwise.
stopped = os.path.join(scratch, "settling_stopped")
cmd = [lbdem, "run", case, "--out", stopped, "--overwrite", "--set", "leach.conversion_step=0.04",
       "parallel.threads=2", "run.progress_interval=0.001"]
process = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
for line in process.stdout:
    if line.startswith("leach: step    5 "):
        process.send_signal(signal.SIGTERM)
        break
rest = process.communicate()[0]
check(process.returncode == 143, f"SIGTERM during the settling leach: exit status {process.returncode}")
check(any(n.startswith("checkpoint_") and "_leach_" in n and
          os.path.isfile(os.path.join(stopped, n, "settle_liggghts.restart"))
          for n in os.listdir(stopped)), "a leach checkpoint with the settling LIGGGHTS")
r = subprocess.run(cmd[:5] + ["--restart", stopped] + cmd[6:], capture_output=True, text=True)
check(r.returncode == 0, f"--restart of the stopped run: exit status {r.returncode} {r.stderr.strip()}")
with open(os.path.join(coarse, "recovery.csv")) as a, open(os.path.join(stopped, "recovery.csv")) as b:
    check(a.read() == b.read(), "stopped and continued, recovery.csv is the uninterrupted run's, bitwise")
with open(os.path.join(stopped, "summary.json")) as f:
    again = json.load(f)["leach"]
differ = [k for k in leach if k != "wall_time_s" and leach[k] != again.get(k)]
check(not differ, f"summary.json's leach block the same but its wall time (differ: {differ})")

if failures:
    sys.exit("FAILED: " + "; ".join(failures))
