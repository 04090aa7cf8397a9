#!/usr/bin/env bash
# restart.sh CHECK LBDEM MPIEXEC CASES SCRATCH: checkpoints and restarts of lbdem run.
#   fluid       a run of 2N steps and a run of N steps continued for N more give bitwise the
#               same populations, steady-check fields and output fields (fixed bed, 1 rank)
#   prescribed  the same for a bed moving with prescribed velocities (positions and loads too)
#   ranks       N steps on 2 ranks, continued on 1: the same as 2N on 1 rank (the lattice
#               update does not depend on the split, so bitwise here as well)
#   duct3d      the 3D duct (D3Q19): N steps on 2 ranks split along z, continued on 1 rank, the
#               same populations, steady-check fields and output fields as 2N steps on 1 rank
#   refusals    an incomplete checkpoint is skipped for the newest complete one; a folder
#               without one, another format, a damaged file, another case: exit 2, a message
#   signal      SIGTERM during a run: exit 143 after a checkpoint; continuing it gives the
#               uninterrupted run's fields
set -u
check=$1; lbdem=$2; mpiexec=$3; cases=$4; scratch=$5
here=$(cd "$(dirname "$0")" && pwd)
compare="/usr/bin/python3 $here/compare_h5.py"
dir="$scratch/restart_$check"
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "restart.sh $check: FAILED: $*"; exit 1; }
common=(--quiet --set run.steady_tolerance=0 output.interval=1.0)
case "$check" in
fluid)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" run.max_steps=1000 || fail "run a"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/b" "${common[@]}" run.max_steps=500 || fail "run b"
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b" "${common[@]}" run.max_steps=1000 || fail "restart b"
  $compare "$dir/a/checkpoint_00001000/lattice.h5" "$dir/b/checkpoint_00001000/lattice.h5" || fail "checkpoints differ"
  $compare "$dir/a/fields_00001000.h5" "$dir/b/fields_00001000.h5" || fail "fields differ"
  grep -q 'fields_00000500.vti' "$dir/b/fields.pvd" || fail "the .pvd lost the steps before the restart"
  ;;
prescribed)
  # One disk rising through the bed's section at 0.1 mm/s (0.1 lattice cell per 100 steps).
  printf 'id,x,y,r,vx,vy,omega\n1,0.0101,0.0152,0.0031,0,0.0001,0.05\n' > "$dir/moving.csv"
  set_moving=(particles.file="$dir/moving.csv" particles.motion=prescribed)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" run.max_steps=1000 "${set_moving[@]}" || fail "run a"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/b" "${common[@]}" run.max_steps=500 "${set_moving[@]}" || fail "run b"
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b" "${common[@]}" run.max_steps=1000 "${set_moving[@]}" || fail "restart b"
  $compare "$dir/a/checkpoint_00001000/lattice.h5" "$dir/b/checkpoint_00001000/lattice.h5" || fail "checkpoints differ"
  $compare "$dir/a/fields_00001000.h5" "$dir/b/fields_00001000.h5" || fail "fields differ"
  cmp "$dir/a/checkpoint_00001000/particles.csv" "$dir/b/checkpoint_00001000/particles.csv" || fail "particles differ"
  /usr/bin/python3 - "$dir/a/summary.json" "$dir/b/summary.json" <<'PY' || fail "loads differ"
import json, sys
a, b = (json.load(open(p))["particles"][0] for p in sys.argv[1:])
assert a["position_m"] == b["position_m"], (a["position_m"], b["position_m"])
assert a["force_N_per_m"] == b["force_N_per_m"], (a["force_N_per_m"], b["force_N_per_m"])
print("particle position and load identical:", a["position_m"], a["force_N_per_m"])
PY
  ;;
ranks)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" run.max_steps=1000 || fail "run a"
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/b" "${common[@]}" run.max_steps=500 || fail "run b on 2 ranks"
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b" "${common[@]}" run.max_steps=1000 || fail "restart b on 1 rank"
  $compare "$dir/a/checkpoint_00001000/lattice.h5" "$dir/b/checkpoint_00001000/lattice.h5" || fail "checkpoints differ"
  ;;
duct3d)
  short=(domain.width=0.01 run.max_steps=400)
  "$lbdem" run "$cases/duct3d.toml" --out "$dir/a" "${common[@]}" "${short[@]}" || fail "run a"
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$cases/duct3d.toml" --out "$dir/b" "${common[@]}" "${short[@]}" run.max_steps=200 "parallel.grid=[1, 1, 2]" || fail "run b on 2 ranks"
  "$lbdem" run "$cases/duct3d.toml" --restart "$dir/b" "${common[@]}" "${short[@]}" || fail "restart b on 1 rank"
  $compare "$dir/a/checkpoint_00000400/lattice.h5" "$dir/b/checkpoint_00000400/lattice.h5" || fail "checkpoints differ"
  $compare "$dir/a/fields_00000400.h5" "$dir/b/fields_00000400.h5" || fail "fields differ"
  ;;
refusals)
  expect="$here/expect.sh"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" run.max_steps=200 run.checkpoint_interval=0.4 || fail "run a"
  [ -d "$dir/a/checkpoint_00000100" ] && [ -d "$dir/a/checkpoint_00000200" ] || fail "no checkpoints at steps 100 and 200"
  rm "$dir/a/checkpoint_00000200/lattice.h5"   # the newest is incomplete: the one before is used
  "$expect" 0 "restarted from step 100" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --set run.max_steps=300 run.steady_tolerance=0 || fail "older checkpoint not used"
  mkdir -p "$dir/empty"
  "$expect" 2 "empty: --restart: holds no checkpoint" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/empty" || fail "empty folder"
  "$expect" 2 "checkpoint_00000200: --restart: an incomplete checkpoint: lattice.h5 is missing" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/checkpoint_00000200" --out "$dir/c" || fail "incomplete checkpoint folder"
  sed -i 's/"format": 1/"format": 99/' "$dir/a/checkpoint_00000300/state.json"
  "$expect" 2 "checkpoint format 99; this lbdem reads format 1" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/checkpoint_00000300" --out "$dir/d" || fail "format"
  sed -i 's/"format": 99/"format": 1/' "$dir/a/checkpoint_00000300/state.json"
  head -c 1000 "$dir/a/checkpoint_00000300/lattice.h5" > "$dir/truncated.h5" && mv "$dir/truncated.h5" "$dir/a/checkpoint_00000300/lattice.h5"
  "$expect" 2 "a damaged checkpoint: .*lattice.h5: 1000 bytes, state.json records" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/checkpoint_00000300" --out "$dir/e" || fail "damaged file"
  "$expect" 2 "tau = 0.8.*a checkpoint of another case" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/checkpoint_00000100" --out "$dir/f" --set fluid.tau=0.9 || fail "another case"
  ;;
signal)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" run.max_steps=40000 || fail "run a"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/b" --set run.steady_tolerance=0 output.interval=1.0 run.max_steps=40000 run.progress_interval=0.2 > "$dir/b.log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q '^step' "$dir/b.log" && break; sleep 0.1; done
  kill -TERM "$pid"; wait "$pid"; rc=$?
  cat "$dir/b.log"
  [ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM, wanted 143"
  ls -d "$dir"/b/checkpoint_* > /dev/null 2>&1 || fail "no checkpoint after SIGTERM"
  grep -q 'stopped by signal 15' "$dir/b.log" || fail "no word of the signal"
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b" "${common[@]}" run.max_steps=40000 || fail "restart b"
  $compare "$dir/a/checkpoint_00040000/lattice.h5" "$dir/b/checkpoint_00040000/lattice.h5" || fail "checkpoints differ"
  ;;
*) fail "unknown check" ;;
esac
echo "restart.sh $check: ok"
