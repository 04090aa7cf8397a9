#!/usr/bin/env bash
# restart_coupled.sh LBDEM MPIEXEC CASES SCRATCH: checkpoints and restarts of runs coupled to
# LIGGGHTS (the checkpoint's liggghts.restart, the decks' `restarting` / `restart_file`).
#   disk      the settling disk (cases/settling_disk.toml, 1 rank): 2N lattice steps in one run
#             and N steps continued for N more are bitwise the same (populations, steady-check
#             fields, output fields, particles, LIGGGHTS' own restart file). One disk clear of
#             the walls has no contacts, so nothing of LIGGGHTS' re-initialisation shows.
#   sphere    the settling sphere in 3D (cases/settling_sphere.toml in a 20 mm box, 1 rank): the
#             same, 103 + 102 lattice steps, 10 DEM steps each (3D checkpoints: particles.csv
#             with z and the angular velocity vector, solid_mapped.csv with z)
#   column    the poured column (cases/pour_column.toml, 90 disks in contact, 60 DEM steps per
#             lattice step) on 2 ranks: continued at step N it is bitwise the run that wrote
#             the checkpoint at N and went on; against a run that wrote none there, the
#             difference is LIGGGHTS' re-initialisation at a checkpoint (neighbour lists
#             rebuilt, forces summed anew): at most 10x the drift measured for this test's N
#             (liggghts_inputs/README.md, "Restarts").
#   refusals  a checkpoint without liggghts.restart, a deck that ignores `restarting`, an
#             output folder LIGGGHTS cannot name: exit 2 with a message, before any step
set -u
lbdem=$1; mpiexec=$2; cases=$3; scratch=$4
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
compare="$py $here/compare_h5.py"
expect="$here/expect.sh"
dir="$scratch/restart_coupled"
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "restart_coupled.sh: FAILED: $*"; exit 1; }
export OMP_NUM_THREADS=1
SECONDS=0

# ---- disk: N = 500 lattice steps (0.02 s), 2000 DEM steps -------------------------------
disk=(--quiet --set run.steady_tolerance=0 output.interval=0.02)
"$lbdem" run "$cases/settling_disk.toml" --out "$dir/disk_a" "${disk[@]}" run.end_time=0.04 || fail "disk: run a"
"$lbdem" run "$cases/settling_disk.toml" --out "$dir/disk_b" "${disk[@]}" run.end_time=0.02 || fail "disk: run b"
[ -f "$dir/disk_b/checkpoint_00000500/liggghts.restart" ] || fail "disk: no liggghts.restart in the checkpoint"
grep -q '"dem_step": 2000' "$dir/disk_b/checkpoint_00000500/state.json" || fail "disk: state.json lacks dem_step 2000"
"$lbdem" run "$cases/settling_disk.toml" --restart "$dir/disk_b" "${disk[@]:1}" run.end_time=0.04 > "$dir/disk_b2.log" 2>&1 \
  || { cat "$dir/disk_b2.log"; fail "disk: restart b"; }
grep -q 'restarted from step 500' "$dir/disk_b2.log" || fail "disk: no word of the restart"
! grep -q 'version 3 8' "$dir/disk_b2.log" || fail "disk: LIGGGHTS' read_restart printed on lbdem's stdout"
grep -q 'Resetting per-atom state of Fix dragforce' "$dir/disk_b/liggghts.log" || fail "disk: the held loads were not restored"
last=checkpoint_00001000
$compare "$dir/disk_a/$last/lattice.h5" "$dir/disk_b/$last/lattice.h5" || fail "disk: checkpoints differ"
$compare "$dir/disk_a/fields_00001000.h5" "$dir/disk_b/fields_00001000.h5" || fail "disk: fields differ"
cmp "$dir/disk_a/$last/particles.csv" "$dir/disk_b/$last/particles.csv" || fail "disk: particles differ"
cmp "$dir/disk_a/$last/liggghts.restart" "$dir/disk_b/$last/liggghts.restart" || fail "disk: LIGGGHTS' states differ"
echo "disk: bitwise identical after 500 + 500 steps (${SECONDS} s so far)"

# ---- sphere: N = 103 lattice steps (0.01 s), 1030 DEM steps ------------------------------
sph=(--quiet --set run.steady_tolerance=0 output.interval=0.01 domain.depth=0.02 dem.variables.z0=0.01)
"$lbdem" run "$cases/settling_sphere.toml" --out "$dir/sph_a" "${sph[@]}" run.end_time=0.02 || fail "sphere: run a"
"$lbdem" run "$cases/settling_sphere.toml" --out "$dir/sph_b" "${sph[@]}" run.end_time=0.01 || fail "sphere: run b"
grep -q '"dem_step": 1030' "$dir/sph_b/checkpoint_00000103/state.json" || fail "sphere: state.json lacks dem_step 1030"
head -2 "$dir/sph_b/checkpoint_00000103/particles.csv" | grep -q 'id,x,y,z,r,vx,vy,vz,omega_x,omega_y,omega_z' || fail "sphere: particles.csv is not a 3D particle file"
"$lbdem" run "$cases/settling_sphere.toml" --restart "$dir/sph_b" "${sph[@]:1}" run.end_time=0.02 > "$dir/sph_b2.log" 2>&1 \
  || { cat "$dir/sph_b2.log"; fail "sphere: restart b"; }
grep -q 'restarted from step 103' "$dir/sph_b2.log" || fail "sphere: no word of the restart"
last=checkpoint_00000205
$compare "$dir/sph_a/$last/lattice.h5" "$dir/sph_b/$last/lattice.h5" || fail "sphere: checkpoints differ"
$compare "$dir/sph_a/fields_00000205.h5" "$dir/sph_b/fields_00000205.h5" || fail "sphere: fields differ"
cmp "$dir/sph_a/$last/particles.csv" "$dir/sph_b/$last/particles.csv" || fail "sphere: particles differ"
cmp "$dir/sph_a/$last/liggghts.restart" "$dir/sph_b/$last/liggghts.restart" || fail "sphere: LIGGGHTS' states differ"
echo "sphere: bitwise identical after 103 + 102 steps (${SECONDS} s so far)"

# ---- column: N = 5 lattice steps (300 DEM steps) on 2 ranks ------------------------------
# a: 2N steps; c: 2N steps with a checkpoint at N; b: N steps, then continued to 2N.
mpi=("$mpiexec" -np 2 --oversubscribe)
col=(--quiet --set run.steady_tolerance=0 output.interval=0.0075)
"${mpi[@]}" "$lbdem" run "$cases/pour_column.toml" --out "$dir/col_a" "${col[@]}" run.end_time=0.015 || fail "column: run a"
"${mpi[@]}" "$lbdem" run "$cases/pour_column.toml" --out "$dir/col_c" "${col[@]}" run.end_time=0.015 run.checkpoint_interval=0.0075 || fail "column: run c"
"${mpi[@]}" "$lbdem" run "$cases/pour_column.toml" --out "$dir/col_b" "${col[@]}" run.end_time=0.0075 || fail "column: run b"
"${mpi[@]}" "$lbdem" run "$cases/pour_column.toml" --restart "$dir/col_b" "${col[@]}" run.end_time=0.015 || fail "column: restart b"
grep -q 'pour_column.lmp: continuing from .*liggghts.restart: 90 disks' "$dir/col_b/liggghts.log" || fail "column: the deck did not continue from the restart file"
! grep -q 'wave 1' "$dir/col_b/liggghts.log" || fail "column: the deck poured again"
last=checkpoint_00000010
$compare "$dir/col_c/$last/lattice.h5" "$dir/col_b/$last/lattice.h5" || fail "column: the restart is not the run that wrote the checkpoint"
cmp "$dir/col_c/$last/particles.csv" "$dir/col_b/$last/particles.csv" || fail "column: particles differ from the run that wrote the checkpoint"
# Against the run without a checkpoint at N. Measured for this N on 2 ranks: positions
# 2.9e-17 m (1e-13 lattice spacings, a few ulps of 0.05 m), particle velocities 1.8e-14 m/s,
# fluid velocities 3.7e-14 m/s (other N and beds: liggghts_inputs/README.md, "Restarts").
# Bound: 10x that, in absolute terms (the bed is at rest, its speeds are ~1e-11 m/s, so
# relative figures say nothing here).
$py - "$dir/col_a" "$dir/col_b" 10 <<'PY' || fail "column: drift beyond the bound"
import json, sys
import h5py
import numpy as np
a, b, step = sys.argv[1], sys.argv[2], int(sys.argv[3])
pa, pb = ({p["id"]: p for p in json.load(open(f"{d}/summary.json"))["particles"]} for d in (a, b))
assert pa.keys() == pb.keys() and len(pa) == 90, (len(pa), len(pb))
dx = max(np.hypot(*np.subtract(pa[i]["position_m"], pb[i]["position_m"])) for i in pa)
dv = max(np.hypot(*np.subtract(pa[i]["velocity_m_per_s"], pb[i]["velocity_m_per_s"])) for i in pa)
with h5py.File(f"{a}/fields_{step:08d}.h5") as fa, h5py.File(f"{b}/fields_{step:08d}.h5") as fb:
    du = np.max(np.linalg.norm(fa["velocity"][...] - fb["velocity"][...], axis=-1))
print(f"column: against the run without a checkpoint at N: max |dx| {dx:.3e} m ({dx / 3e-4:.3e} lattice spacings), "
      f"max |dv| particles {dv:.3e} m/s, fluid {du:.3e} m/s")
bound = {"dx": 3e-16, "dv": 2e-13, "du": 4e-13}
for name, value in (("dx", dx), ("dv", dv), ("du", du)):
    assert value <= bound[name], f"{name} = {value:.3e} above {bound[name]:.1e}"
PY
echo "column: continued run bitwise the checkpointing run (${SECONDS} s so far)"

# ---- refusals -----------------------------------------------------------------------------
cp -r "$dir/disk_b/checkpoint_00000500" "$dir/no_dem_state"
rm "$dir/no_dem_state/liggghts.restart"
# state.json lists liggghts.restart with its checksum: a damaged checkpoint.
"$expect" 2 "no_dem_state: --restart: a damaged checkpoint: .*no_dem_state/liggghts.restart: No such file or directory" \
  "$lbdem" run "$cases/settling_disk.toml" --restart "$dir/no_dem_state" --out "$dir/r1" || fail "checkpoint that lost liggghts.restart"
# A checkpoint of an lbdem that wrote no liggghts.restart (and no checksums).
$py -c "import json, sys; p = sys.argv[1]; s = json.load(open(p)); s.pop('checksums'); s.pop('state_fnv1a64', None); s['files'].remove('liggghts.restart'); json.dump(s, open(p, 'w'))" \
  "$dir/no_dem_state/state.json" || fail "editing state.json"
"$expect" 2 "no_dem_state: --restart: no liggghts.restart" \
  "$lbdem" run "$cases/settling_disk.toml" --restart "$dir/no_dem_state" --out "$dir/r1" || fail "checkpoint without liggghts.restart"
# single_disk.lmp as a deck written before restarts: box and disk made anew every time.
sed -e 's/"${restarting} == 1"/"0 == 1"/' -e 's/"${restarting} == 0"/"0 == 0"/' \
  "$here/../../liggghts_inputs/single_disk.lmp" > "$dir/ignores_restart.lmp"
"$expect" 2 "LIGGGHTS is at DEM step 0 after the deck, the checkpoint's LIGGGHTS was at step 2000: with restarting = 1" \
  "$lbdem" run "$cases/settling_disk.toml" --restart "$dir/disk_b/checkpoint_00000500" --out "$dir/r2" \
  --set dem.deck="$dir/ignores_restart.lmp" || fail "deck that ignores restarting"
"$expect" 2 "--out: .*LIGGGHTS restart file: the character ' '" \
  "$lbdem" run "$cases/settling_disk.toml" --out "$dir/with space" --set run.end_time=0.001 || fail "output folder with a blank"
echo "restart_coupled.sh: ok (${SECONDS} s)"
