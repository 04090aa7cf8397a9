#!/usr/bin/env bash
# resume.sh CHECK LBDEM MPIEXEC CASES SCRATCH: runs stopped in any phase and continued.
#   tracer_signal  SIGTERM during the tracer test: exit 143 after a checkpoint of the test;
#                  --restart finishes it with bitwise the uninterrupted run's breakthrough.csv,
#                  tracer figures and final checkpoint; SIGINT likewise exits 130
#   tracer_killed  kill -9 during the tracer test, before its first checkpoint and after one:
#                  --restart continues from the converged flow (no flow step taken) and from the
#                  test's checkpoint, bitwise the uninterrupted run
#   tracer_ranks   the same on 2 ranks: SIGTERM during the test, continued on 2 ranks, bitwise
#   leach_signal   SIGTERM during the leach: exit 143 after a checkpoint of its last leach step;
#                  --restart finishes it with bitwise the uninterrupted run's recovery.csv, leach
#                  figures, species' fields and final checkpoint
#   leach_ranks    the same on 2 ranks, continued on 2 ranks, bitwise
#   nothing_left   a restart with nothing left to run (a converged fixed bed, a coupled sphere
#                  at its end time) keeps every particle's force and torque in summary.json
#   state_json     state.json checksums itself: with its `checksums` key renamed and a byte of
#                  lattice.h5 flipped the checkpoint is refused (exit 2, one line naming
#                  state.json), and --restart of the run folder passes over it
#   sweep_restart  an emitted sweep's task stopped by SIGTERM (exit_status 143), then finished by
#                  its command.sh --restart: exit_status 0, the log of both runs, --tabulate 0
#   sweep_signal   SIGTERM to a local sweep: the running case gets it and writes its checkpoint,
#                  sweep.csv lists it as interrupted and the case not started as unfinished,
#                  then the sweep exits with 143
#   sweep_names    a case name of 300 bytes, with a line break, a tab or empty: exit 2, one line
#                  naming the sweep file, the case and the reason
set -u
check=$1; lbdem=$2; mpiexec=$3; cases=$4; scratch=$5
here=$(cd "$(dirname "$0")" && pwd)
compare="/usr/bin/python3 $here/compare_h5.py"
expect="$here/expect.sh"
dir="$scratch/resume_$check"
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "resume.sh $check: FAILED: $*"; exit 1; }
# The fixed bed to steady state (14000 steps, about 1 s) and a tracer pulse through it for 200 s
# of tracer time in steps of 10 ms (20000 tracer steps, a few seconds: the signals below are sent
# once it has printed a progress line, every 0.05 s).
tracer=(--set tracer.side=top tracer.diffusivity=1e-8 tracer.duration=200 tracer.time_step=0.01 output.vtk=false output.hdf5=false run.progress_interval=0.05)
bed="$cases/fixed_bed.toml"

# The fixed bed leached to the end (3.5 days, 14 leach steps of a fraction of a second each, a
# progress line after each): the signals below are sent once the third step has printed.
leach=(--set leach.side=top leach.duration=3e5 leach.reagent_concentration=100 leach.reagent_diffusivity=2e-8 leach.rate_constant=1e-5 leach.shell_diffusivity=2e-11 leach.molar_density=400 leach.stoichiometry=1.5 leach.conversion_step=0.1 leach.steady_tolerance=1e-7 leach.snapshots=4 output.vtk=false output.hdf5=true run.progress_interval=0.01)

# wait_for FILE PATTERN: until FILE has a line matching PATTERN (at most 60 s).
wait_for() {
  for _ in $(seq 600); do grep -Eq "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}
# same_tracer A B: breakthrough.csv and summary.json's tracer figures bitwise equal.
same_tracer() {
  cmp "$1/breakthrough.csv" "$2/breakthrough.csv" || fail "breakthrough.csv of $2 differs from $1's"
  /usr/bin/python3 - "$1/summary.json" "$2/summary.json" <<'PY' || fail "tracer figures differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["tracer"] == b["tracer"], (a["tracer"], b["tracer"])
assert a["steps"] == b["steps"], (a["steps"], b["steps"])
assert "stopped_by_signal" not in b, b["stopped_by_signal"]
print("tracer figures identical: mean residence time", a["tracer"]["mean_residence_time_s"], "s")
PY
}
# same_leach A B: recovery.csv, summary.json's leach figures (but its wall time), the last
# species' fields and the last checkpoint bitwise equal.
same_leach() {
  cmp "$1/recovery.csv" "$2/recovery.csv" || fail "recovery.csv of $2 differs from $1's"
  /usr/bin/python3 - "$1/summary.json" "$2/summary.json" <<'PY' || fail "leach figures differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for s in (a, b):
    s["leach"].pop("wall_time_s")
assert a["leach"] == b["leach"], (a["leach"], b["leach"])
assert "stopped_by_signal" not in b, b["stopped_by_signal"]
print("leach figures identical: extraction", a["leach"]["extraction"], "after", a["leach"]["time_days"], "days")
PY
  local fields last
  fields=$(cd "$1" && ls leach_*.h5 | tail -1)
  $compare "$1/$fields" "$2/$fields" || fail "$fields differs"
  last=$(cd "$1" && ls -d checkpoint_*_leach_* | tail -1)
  [ -d "$2/$last" ] || fail "no $last in $2"
  $compare "$1/$last/lattice.h5" "$2/$last/lattice.h5" || fail "final checkpoints differ"
  cmp "$1/$last/leach.json" "$2/$last/leach.json" || fail "the final checkpoints' leach.json differ"
}
# interrupt SIGNAL OUT LOG ARGS...: starts lbdem run ARGS into OUT, sends SIGNAL once LOG has a
# line matching $progress (the tracer test's progress line unless set), and returns lbdem's exit
# status.
progress='^tracer: step'
interrupt() {
  local sig=$1 out=$2 log=$3; shift 3
  "$lbdem" run "$@" --out "$out" > "$log" 2>&1 &
  local pid=$!
  wait_for "$log" "$progress" || { kill -KILL "$pid"; cat "$log"; fail "no line matching '$progress'"; }
  kill "-$sig" "$pid"; wait "$pid"
}
# interrupt_ranks OUT LOG ARGS...: the same on 2 ranks, SIGTERM sent to the ranks themselves, as a
# batch system signals a job step (mpirun would answer 1).
interrupt_ranks() {
  local out=$1 log=$2; shift 2
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$@" --out "$out" > "$log" 2>&1 &
  local pid=$!
  wait_for "$log" "$progress" || { kill -KILL "$pid"; cat "$log"; fail "no line matching '$progress'"; }
  pkill -TERM -P "$pid"; wait "$pid"
}

case "$check" in
tracer_signal)
  "$lbdem" run "$bed" --out "$dir/a" --quiet "${tracer[@]}" || fail "run a"
  interrupt TERM "$dir/b" "$dir/b.log" "$bed" "${tracer[@]}"; rc=$?
  cat "$dir/b.log"
  [ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM during the tracer test, wanted 143"
  grep -q 'stopped by signal 15' "$dir/b.log" || fail "no word of the signal"
  ls -d "$dir"/b/checkpoint_00014000_tracer_* > /dev/null 2>&1 || fail "no checkpoint of the tracer test"
  [ ! -e "$dir/b/breakthrough.csv" ] || fail "a breakthrough.csv of a test cut short"
  grep -q '"stopped_by_signal": 15' "$dir/b/summary.json" || fail "summary.json does not say the run was stopped"
  "$expect" 0 "tracer: continuing from step [1-9][0-9]* " "$lbdem" run "$bed" --restart "$dir/b" "${tracer[@]}" || fail "restart b"
  same_tracer "$dir/a" "$dir/b"
  last=$(cd "$dir/a" && ls -d checkpoint_*_tracer_* | tail -1)
  [ "$last" = "checkpoint_00014000_tracer_00020000" ] || fail "the uninterrupted run's last checkpoint is $last"
  $compare "$dir/a/$last/lattice.h5" "$dir/b/$last/lattice.h5" || fail "final checkpoints differ"
  interrupt INT "$dir/c" "$dir/c.log" "$bed" "${tracer[@]}"; rc=$?
  [ "$rc" -eq 130 ] || { cat "$dir/c.log"; fail "exit status $rc after SIGINT during the tracer test, wanted 130"; }
  ;;
tracer_killed)
  "$lbdem" run "$bed" --out "$dir/a" --quiet "${tracer[@]}" || fail "run a"
  # Killed before the test's first checkpoint: only the converged flow's checkpoint is there.
  interrupt KILL "$dir/b" "$dir/b.log" "$bed" "${tracer[@]}"
  ls "$dir/b" | grep -q '^checkpoint_.*_tracer_' && fail "a tracer checkpoint without run.checkpoint_interval"
  "$lbdem" run "$bed" --restart "$dir/b" "${tracer[@]}" > "$dir/b2.log" 2>&1 || { cat "$dir/b2.log"; fail "restart b"; }
  grep -q 'restarted from step 14000' "$dir/b2.log" || fail "not restarted from the converged flow"
  same_tracer "$dir/a" "$dir/b"
  # Killed after a checkpoint of the test (every 40 s of simulated time: 4000 tracer steps).
  "$lbdem" run "$bed" --out "$dir/c" "${tracer[@]}" run.checkpoint_interval=40 > "$dir/c.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do ls "$dir"/c/checkpoint_*_tracer_*/state.json > /dev/null 2>&1 && break; sleep 0.05; done
  kill -KILL "$pid"; wait "$pid"
  ls "$dir"/c/checkpoint_*_tracer_*/state.json > /dev/null 2>&1 || { cat "$dir/c.log"; fail "no tracer checkpoint to continue from"; }
  "$expect" 0 "tracer: continuing from step [1-9][0-9]* " "$lbdem" run "$bed" --restart "$dir/c" "${tracer[@]}" run.checkpoint_interval=40 || fail "restart c"
  same_tracer "$dir/a" "$dir/c"
  ;;
tracer_ranks)
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$bed" --out "$dir/a" --quiet "${tracer[@]}" || fail "run a on 2 ranks"
  interrupt_ranks "$dir/b" "$dir/b.log" "$bed" "${tracer[@]}"
  cat "$dir/b.log"
  ls -d "$dir"/b/checkpoint_00014000_tracer_* > /dev/null 2>&1 || fail "no checkpoint of the tracer test"
  grep -q '"stopped_by_signal": 15' "$dir/b/summary.json" || fail "summary.json does not say the run was stopped"
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$bed" --restart "$dir/b" --quiet "${tracer[@]}" || fail "restart b on 2 ranks"
  same_tracer "$dir/a" "$dir/b"
  ;;
leach_signal)
  "$lbdem" run "$bed" --out "$dir/a" --quiet "${leach[@]}" || fail "run a"
  progress='^leach: step +3 '
  interrupt TERM "$dir/b" "$dir/b.log" "$bed" "${leach[@]}"; rc=$?
  cat "$dir/b.log"
  [ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM during the leach, wanted 143"
  ls -d "$dir"/b/checkpoint_00014000_leach_* > /dev/null 2>&1 || fail "no checkpoint of the leach"
  grep -q '"stopped_by_signal": 15' "$dir/b/summary.json" || fail "summary.json does not say the run was stopped"
  "$expect" 0 "leach: continuing from leach step [1-9][0-9]* " "$lbdem" run "$bed" --restart "$dir/b" "${leach[@]}" || fail "restart b"
  same_leach "$dir/a" "$dir/b"
  ;;
leach_ranks)
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$bed" --out "$dir/a" --quiet "${leach[@]}" || fail "run a on 2 ranks"
  progress='^leach: step +3 '
  interrupt_ranks "$dir/b" "$dir/b.log" "$bed" "${leach[@]}"
  cat "$dir/b.log"
  ls -d "$dir"/b/checkpoint_00014000_leach_* > /dev/null 2>&1 || fail "no checkpoint of the leach"
  grep -q '"stopped_by_signal": 15' "$dir/b/summary.json" || fail "summary.json does not say the run was stopped"
  "$mpiexec" -np 2 --oversubscribe "$lbdem" run "$bed" --restart "$dir/b" --quiet "${leach[@]}" || fail "restart b on 2 ranks"
  same_leach "$dir/a" "$dir/b"
  ;;
nothing_left)
  quiet=(--quiet --set output.vtk=false output.hdf5=false)
  "$lbdem" run "$bed" --out "$dir/a" "${quiet[@]}" || fail "run a"
  cp "$dir/a/summary.json" "$dir/a.json"
  "$expect" 0 "restarted from step 14000" "$lbdem" run "$bed" --restart "$dir/a" --set output.vtk=false output.hdf5=false || fail "restart a"
  sphere=("${quiet[@]}" run.end_time=0.002)
  "$lbdem" run "$cases/settling_sphere.toml" --out "$dir/s" "${sphere[@]}" || fail "run s"
  cp "$dir/s/summary.json" "$dir/s.json"
  "$lbdem" run "$cases/settling_sphere.toml" --restart "$dir/s" "${sphere[@]}" || fail "restart s"
  /usr/bin/python3 - "$dir/a.json" "$dir/a/summary.json" "$dir/s.json" "$dir/s/summary.json" <<'PY' || fail "loads lost"
import json, sys
for before, after in zip(sys.argv[1::2], sys.argv[2::2]):
    a, b = json.load(open(before)), json.load(open(after))
    assert b["steps"] == a["steps"] and b["restarted_from_step"] == a["steps"], b
    assert b["converged"] == a["converged"], (a["converged"], b["converged"])
    loads = [k for k in a["particles"][0] if k.startswith(("force", "torque"))]
    for p, q in zip(a["particles"], b["particles"]):
        for k in loads:
            assert p[k] == q[k], (after, p["id"], k, p[k], q[k])
    assert any(p[loads[0]][1 if len(p[loads[0]]) == 2 else 2] != 0 for p in b["particles"]), b["particles"]
    print(after, ": the loads of", len(b["particles"]), "particles kept, e.g.", b["particles"][0][loads[0]])
PY
  ;;
state_json)
  quiet=(--quiet --set run.steady_tolerance=0 output.vtk=false output.hdf5=false run.end_time=0.8)
  "$lbdem" run "$bed" --out "$dir/a" "${quiet[@]}" run.checkpoint_interval=0.4 || fail "run a"
  new="$dir/a/checkpoint_00000200"
  grep -q '"state_fnv1a64"' "$new/state.json" || fail "state.json records no checksum of itself"
  sed -i 's/"checksums"/"checksumz"/' "$new/state.json"
  printf '\377' | dd of="$new/lattice.h5" bs=1 seek=100000 conv=notrunc 2>/dev/null
  "$expect" 2 "^lbdem: error: .*checkpoint_00000200: --restart: a damaged checkpoint: .*checkpoint_00000200/state.json: its contents differ from the checksum it records" \
    "$lbdem" run "$bed" --restart "$new" --out "$dir/b" "${quiet[@]}" || fail "a state.json without its checksums used"
  [ "$("$lbdem" run "$bed" --restart "$new" --out "$dir/b2" "${quiet[@]}" 2>&1 | grep -c .)" -eq 1 ] || fail "not one line"
  "$expect" 0 "passed over checkpoint_00000200 \(.*state.json: its contents differ" \
    "$lbdem" run "$bed" --restart "$dir/a" --out "$dir/c" --set run.steady_tolerance=0 output.vtk=false output.hdf5=false run.end_time=0.8 || fail "not passed over"
  grep -q '"restarted_from_step": 100' "$dir/c/summary.json" || fail "not continued from checkpoint_00000100"
  # A value changed, the key intact: refused as well.
  sed -i 's/"checksumz"/"checksums"/; s/"step": 200/"step": 300/' "$new/state.json"
  "$expect" 2 "state.json: its contents differ from the checksum it records" \
    "$lbdem" run "$bed" --restart "$new" --out "$dir/d" "${quiet[@]}" || fail "a changed step used"
  ;;
sweep_restart)
  mkdir -p "$dir/bin"
  printf '#!/bin/bash\n# srun for the test: runs its command here\nwhile [ "${1#-}" != "$1" ]; do shift; done\nexec "$@"\n' > "$dir/bin/srun"
  chmod +x "$dir/bin/srun"
  printf 'base = "%s"\n[[case]]\nname = "long"\nset = ["run.steady_tolerance = 0", "run.max_steps = 20000", "output.vtk = false", "output.hdf5 = false", "run.progress_interval = 0.2"]\n' "$bed" > "$dir/sweep.toml"
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" > /dev/null || fail "emit"
  SLURM_ARRAY_TASK_ID=0 PATH="$dir/bin:$PATH" bash "$dir/out/sweep.slurm" > "$dir/task.log" 2>&1 &
  task=$!
  wait_for "$dir/out/long/lbdem.log" '^step' || { kill -KILL "$task"; fail "the case printed no progress"; }
  # Slurm's time limit signals the case's processes: here the case itself, the task's child.
  case_pid=$(pgrep -P "$task")
  [ -n "$case_pid" ] && kill -TERM $case_pid; wait "$task"
  grep -qx 143 "$dir/out/long/exit_status" || fail "the task recorded $(cat "$dir/out/long/exit_status"), wanted 143"
  "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" --tabulate
  grep -Eq '^long,interrupted,.*--restart .*long continues it$' "$dir/out/sweep.csv" || fail "not listed as interrupted: $(cat "$dir/out/sweep.csv")"
  "$dir/out/long/command.sh" --restart "$dir/out/long" || fail "command.sh --restart"
  grep -qx 0 "$dir/out/long/exit_status" || fail "exit_status $(cat "$dir/out/long/exit_status") after the restart, wanted 0"
  grep -q 'stopped by signal 15' "$dir/out/long/lbdem.log" && grep -q '^restart: restarted from step' "$dir/out/long/lbdem.log" \
    && grep -q '^done: 20000 steps' "$dir/out/long/lbdem.log" || fail "lbdem.log does not hold both runs"
  "$expect" 0 "sweep: 1 cases, 0 failed; table" "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" --tabulate || fail "tabulate after the restart"
  grep -Eq '^long,0,.*,20000,' "$dir/out/sweep.csv" || fail "the row is not the finished run's: $(cat "$dir/out/sweep.csv")"
  ;;
sweep_signal)
  printf 'base = "%s"\n[[case]]\nname = "long"\nset = ["run.steady_tolerance = 0", "run.max_steps = 40000", "output.vtk = false", "output.hdf5 = false", "run.progress_interval = 0.2"]\n[[case]]\nname = "later"\nset = ["run.max_steps = 100", "output.vtk = false", "output.hdf5 = false"]\n' "$bed" > "$dir/sweep.toml"
  "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" --jobs 1 > "$dir/log" 2>&1 &
  pid=$!
  wait_for "$dir/out/long/lbdem.log" '^step' || { kill -KILL "$pid"; fail "the case printed no progress"; }
  kill -TERM "$pid"; wait "$pid"; rc=$?
  cat "$dir/log"
  [ "$rc" -eq 143 ] || fail "exit status $rc, wanted 143"
  grep -q 'stopped by signal 15' "$dir/out/long/lbdem.log" || fail "the running case was not stopped by the signal"
  ls -d "$dir"/out/long/checkpoint_* > /dev/null 2>&1 || fail "the running case wrote no checkpoint"
  grep -qx 143 "$dir/out/long/exit_status" || fail "no exit_status 143 of the running case"
  grep -Eq '^long,interrupted,.*,interrupted: stopped by signal 15' "$dir/out/sweep.csv" || fail "sweep.csv lacks the interrupted case"
  grep -Eq '^later,unfinished,' "$dir/out/sweep.csv" || fail "sweep.csv lacks the case not started"
  [ ! -e "$dir/out/later/lbdem.log" ] || fail "a case started after the signal"
  ;;
sweep_names)
  long=$(printf 'c%.0s' $(seq 300))
  # The names as TOML strings: 300 bytes, a line break, a tab, empty.
  for name in "$long" 'two\nlines' 'a\ttab' ''; do
    printf 'base = "%s"\n[[case]]\nname = "%s"\nset = []\n' "$bed" "$name" > "$dir/sweep.toml"
    out=$("$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" 2>&1); rc=$?
    printf '%s\n' "$out"
    [ "$rc" -eq 2 ] || fail "exit status $rc for the name \"$name\", wanted 2"
    [ "$(printf '%s\n' "$out" | grep -c .)" -eq 1 ] || fail "not one line"
    printf '%s\n' "$out" | grep -Eq "^lbdem: error: .*sweep.toml: case\[0\]\.name: \".*\": (300 bytes, longer than the 255|a line break|a control character|an empty name)" \
      || fail "the line does not name the file, the case and the reason"
  done
  [ ! -e "$dir/out" ] || fail "a refused sweep made its folder"
  ;;
*) fail "unknown check" ;;
esac
echo "resume.sh $check: ok"
