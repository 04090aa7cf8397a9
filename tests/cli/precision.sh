#!/usr/bin/env bash
# precision.sh CHECK LBDEM MPIEXEC CASES SCRATCH: single-precision populations (fluid.precision).
#   warnings  lbdem check warns where single precision is not good enough (a lattice speed
#             below 1e-5, a run whose rounding adds up to 1e-3 of the velocity, a clear channel
#             whose settled state can be 1e-3 off) and not for the default column; the description names the precision and the lattice's halved bytes
#   restart   a single-precision run of 2N steps and one of N steps continued for N more give
#             bitwise the same stored deviations, steady-check fields and output fields (fixed
#             bed, 1 rank; the second half on 2 ranks too); the checkpoint records its precision
#             (lattice.h5 and state.json "precision") and names its array
#             "population_deviations" (units "lattice units, f_i - w_i"), floats written exactly
#             as doubles; the run stays within 1e-5 of the double run's velocities
#   column    the default column (cases/column.toml, pour and coarse start included) in single
#             precision: its steady maximum and mean speeds within 0.1 % of the double run's
#             (issue 37's bound; measured 3.5e-7 and 2.3e-8 apart), both steady, and the mass
#             change of the two runs (the pressure sides' own) within 1e-6 of the total mass
#   refusals  a checkpoint restarted in the other precision: exit 2, one line naming the
#             checkpoint's lattice.h5, fluid.precision and both values; a checkpoint without the
#             record (an earlier lbdem's) is double
set -u
check=$1; lbdem=$2; mpiexec=$3; cases=$4; scratch=$5
here=$(cd "$(dirname "$0")" && pwd)
compare="/usr/bin/python3 $here/compare_h5.py"
expect="$here/expect.sh"
dir="$scratch/precision_$check"
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "precision.sh $check: FAILED: $*"; exit 1; }
common=(--quiet --set run.steady_tolerance=0 output.interval=1.0)
single=(fluid.precision=single)
case "$check" in
warnings)
  # The default column: no warning of the precision (lattice speed 8.8e-4, no density deviation
  # the check can see, 2e5 steps: sqrt(2e5) x 6e-8 = 2.7e-5 of the velocity).
  out=$("$lbdem" check "$cases/column.toml" --set "${single[@]}" 2>&1) || fail "check column: $out"
  printf '%s\n' "$out"
  printf '%s\n' "$out" | grep -q 'fluid.precision' && fail "the column is warned about"
  printf '%s\n' "$out" | grep -q 'populations in single precision (f_i - w_i as float' || fail "no word of the precision"
  # 200 bytes per node in double (72 of them the lattice), 164 in single.
  printf '%s\n' "$out" | grep -q '(164 bytes per node' || fail "the lattice's bytes are not halved"
  # A lid of 1e-7 m/s: a lattice speed of 1e-6.
  "$expect" 0 'warning: .*cavity.toml: fluid.precision = "single" .* at an expected lattice speed of 1e-06, below 1e-5' \
    "$lbdem" check "$cases/cavity.toml" --set "${single[@]}" "boundary.top.velocity=[1e-7, 0.0]" || fail "slow lid"
  # A clear channel settles to a fixed point of the rounded update up to r W^2 / (pi^2 nu) off:
  # 200 nodes across at tau 0.8 (nu 0.1): 6.2e-8 x 4.05e4 = 2.5e-3; the case's own 50 nodes: 1.6e-4.
  "$expect" 0 'warning: .*poiseuille.toml: fluid.precision = "single" .* a clear flow settling across 200 nodes .* = 4.05e\+04 steps.* = 0.0025 of the velocity off the exact state, above 1e-3' \
    "$lbdem" check "$cases/poiseuille.toml" --set "${single[@]}" domain.dx=2.5e-5 || fail "wide channel"
  out=$("$lbdem" check "$cases/poiseuille.toml" --set "${single[@]}" 2>&1) || fail "check poiseuille: $out"
  printf '%s\n' "$out" | grep -q 'clear flow' && fail "the 50-node channel is warned about"
  # 3e8 steps of the cavity (lattice speed 0.1): sqrt(3e8) x 6e-8 = 1.03e-3.
  "$expect" 0 'warning: .*cavity.toml: fluid.precision = "single" .* over up to 300000000 steps: .* = 0.001 of it, above 1e-3' \
    "$lbdem" check "$cases/cavity.toml" --set "${single[@]}" run.end_time=3e5 run.max_steps=300000000 || fail "long run"
  # The same cases in double precision: no word of it.
  out=$("$lbdem" check "$cases/cavity.toml" --set "boundary.top.velocity=[1e-7, 0.0]" run.end_time=3e5 run.max_steps=300000000 2>&1) || fail "check cavity"
  printf '%s\n' "$out" | grep -q 'fluid.precision' && fail "a double-precision case is warned about"
  ;;
restart)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${common[@]}" "${single[@]}" run.max_steps=1000 || fail "run a"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/b" "${common[@]}" "${single[@]}" run.max_steps=500 || fail "run b"
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b" "${common[@]}" "${single[@]}" run.max_steps=1000 || fail "restart b"
  $compare "$dir/a/checkpoint_00001000/lattice.h5" "$dir/b/checkpoint_00001000/lattice.h5" || fail "checkpoints differ"
  $compare "$dir/a/fields_00001000.h5" "$dir/b/fields_00001000.h5" || fail "fields differ"
  # The second half on 2 ranks from the 1-rank checkpoint: the same again.
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/b/checkpoint_00000500" --out "$dir/c" "${common[@]}" "${single[@]}" run.max_steps=1000 || fail "restart on 2 ranks"
  $compare "$dir/a/checkpoint_00001000/lattice.h5" "$dir/c/checkpoint_00001000/lattice.h5" || fail "checkpoints differ on 2 ranks"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/d" "${common[@]}" run.max_steps=1000 || fail "run d (double)"
  /usr/bin/python3 - "$dir/a" "$dir/d" <<'PY' || fail "the checkpoint's record"
import json, sys
import h5py
import numpy as np
single, double = sys.argv[1:]
with h5py.File(f"{single}/checkpoint_00001000/lattice.h5", "r") as f:
    assert "populations" not in f, list(f)
    d = f["population_deviations"]
    assert d.attrs["units"].decode() == "lattice units, f_i - w_i", d.attrs["units"]
    assert f.attrs["precision"].decode() == "single", f.attrs["precision"]
    values = d[...]
    assert np.array_equal(values.astype(np.float32).astype(np.float64), values), "not floats"
    assert 0 < np.abs(values).max() < 0.1, np.abs(values).max()
with h5py.File(f"{double}/checkpoint_00001000/lattice.h5", "r") as f:
    assert "populations" in f and "population_deviations" not in f, list(f)
    assert f.attrs["precision"].decode() == "double", f.attrs["precision"]
for run, want in ((single, "single"), (double, "double")):
    state = json.load(open(f"{run}/checkpoint_00001000/state.json"))
    assert state["precision"] == want, state.get("precision")
with h5py.File(f"{single}/fields_00001000.h5", "r") as a, h5py.File(f"{double}/fields_00001000.h5", "r") as b:
    u, v = a["velocity"][...], b["velocity"][...]
    scale = np.abs(v).max()
    diff = np.abs(u - v).max()
    print(f"single against double after 1000 steps: max |du| {diff:.3e} of max |u| {scale:.3e}")
    assert diff <= 1e-5 * scale, (diff, scale)
PY
  ;;
column)
  for p in double single; do
    "$lbdem" run "$cases/column.toml" --out "$dir/$p" --quiet --set fluid.precision=$p \
      || fail "the column in $p precision"
  done
  /usr/bin/python3 - "$dir" <<'PY' || fail "single precision is not the double run's column"
import json, sys
d, s = (json.load(open(f"{sys.argv[1]}/{p}/summary.json")) for p in ("double", "single"))
for k in ("max_speed_m_per_s", "mean_speed_m_per_s", "inlet_flux_m2_per_s"):
    print(f"{k}: double {d[k]:.7g}, single {s[k]:.7g}, single/double - 1 = {s[k] / d[k] - 1:.2e}")
    assert abs(s[k] / d[k] - 1) < 1e-3, k
print(f"steps: double {d['steps']}, single {s['steps']}; relative mass change: double "
      f"{d['relative_mass_change']:.6e}, single {s['relative_mass_change']:.6e}")
assert d["converged"] and s["converged"]
assert abs(s["relative_mass_change"] - d["relative_mass_change"]) < 1e-6
PY
  ;;
refusals)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/s" "${common[@]}" "${single[@]}" run.end_time=0.4 || fail "run s"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/d" "${common[@]}" run.end_time=0.4 || fail "run d"
  "$expect" 2 'checkpoint_00000100/lattice.h5: fluid.precision: the checkpoint.s populations are in "single" precision, the case.s fluid.precision is "double"' \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/s" --out "$dir/s2" "${common[@]}" run.end_time=0.8 || fail "single checkpoint, double case"
  "$expect" 2 'checkpoint_00000100/lattice.h5: fluid.precision: the checkpoint.s populations are in "double" precision, the case.s fluid.precision is "single"' \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/d" --out "$dir/d2" "${common[@]}" "${single[@]}" run.end_time=0.8 || fail "double checkpoint, single case"
  # A checkpoint of an earlier lbdem records no precision: it is a double one.
  cp -r "$dir/d" "$dir/old"
  /usr/bin/python3 - "$dir/old/checkpoint_00000100" <<'PY' || fail "making an old checkpoint"
import json, os, sys
import h5py
folder = sys.argv[1]
with h5py.File(f"{folder}/lattice.h5", "r+") as f:
    del f.attrs["precision"]
data = open(f"{folder}/lattice.h5", "rb").read()
h = 14695981039346656037
for byte in data:
    h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
state = json.load(open(f"{folder}/state.json"))
state["checksums"]["lattice.h5"] = {"bytes": len(data), "fnv1a64": f"{h:016x}"}
del state["precision"]
del state["inputs"]["case"]["fluid.precision"]
state.pop("state_fnv1a64", None)
json.dump(state, open(f"{folder}/state.json", "w"))
PY
  "$expect" 0 "restarted from step 100" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/old" --out "$dir/old_b" \
    --set run.steady_tolerance=0 run.end_time=0.8 || fail "an old checkpoint refused"
  "$expect" 2 'lattice.h5: fluid.precision: the checkpoint.s populations are in "double" precision, the case.s fluid.precision is "single"' \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/old" --out "$dir/old_c" "${common[@]}" "${single[@]}" run.end_time=0.8 || fail "an old checkpoint restarted in single precision"
  # One line and nothing else.
  out=$("$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/s" --out "$dir/s3" "${common[@]}" run.end_time=0.8 2>&1)
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "not one line: $out"
  ;;
*) fail "unknown check" ;;
esac
echo "precision.sh $check: ok"
