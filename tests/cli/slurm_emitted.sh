#!/usr/bin/env bash
# slurm_emitted.sh CHECK LBDEM CASES SCRATCH: the Slurm job array of `lbdem sweep --emit slurm`
# run by bash, as Slurm runs it on a compute node, with an srun of the test's own in PATH.
#   srun_line   the task's srun: --mpi=pmix (LBDEM_SRUN_MPI chooses another), the ranks, the
#               threads of the emitted line or of sbatch --cpus-per-task (SLURM_CPUS_PER_TASK),
#               OMP_NUM_THREADS the same; the script says how lbdem was called
#   memory      #SBATCH --mem: 1.25 x the estimate lbdem check prints for the largest case, in MiB;
#               --mem SIZE writes SIZE
#   resubmit    the same task submitted again: a case with a checkpoint continues from it
#               (--restart its folder), its log appended to; a finished case (exit_status 0) is
#               skipped with a line in its log; after --emit slurm --overwrite the case starts
#               afresh; an unfinished checkpoint (.tmp) is not continued
#   resume_run  the fixed bed stopped by SIGTERM in its task (exit_status 143), the task run
#               again unchanged: the case continues from its checkpoint to its 20000 steps, the
#               log holds both runs, --tabulate reports it finished
#   table       sweep.csv: the outlet flux of a case without [irrigation] from summary.json; the
#               error column of a failure outside lbdem (Open MPI's banners) its first
#               informative line, of a failure of lbdem its "lbdem: error:" line
set -u
check=$1; lbdem=$2; cases=$3; scratch=$4
self=$(readlink -f "$lbdem")  # the script names lbdem by its absolute path
here=$(cd "$(dirname "$0")" && pwd)
expect="$here/expect.sh"
dir="$scratch/slurm_$check"
rm -rf "$dir"; mkdir -p "$dir/bin" "$dir/exec"
fail() { echo "slurm_emitted.sh $check: FAILED: $*"; exit 1; }
bed="$cases/fixed_bed.toml"
quiet='"output.vtk = false", "output.hdf5 = false"'

# An srun that records its arguments and OMP_NUM_THREADS (one line each call, in $dir/srun.calls),
# runs $FAKE_RUN if set (a command line for bash, e.g. making a checkpoint folder) and exits with
# $FAKE_STATUS (default 0), running nothing of lbdem.
cat > "$dir/bin/srun" <<'SH'
#!/bin/bash
echo "OMP_NUM_THREADS=$OMP_NUM_THREADS $*" >> "$FAKE_CALLS"
[ -n "${FAKE_RUN:-}" ] && bash -c "$FAKE_RUN"
exit "${FAKE_STATUS:-0}"
SH
# An srun that runs its command here, once (options dropped).
cat > "$dir/exec/srun" <<'SH'
#!/bin/bash
while [ "${1#-}" != "$1" ]; do shift; done
exec "$@"
SH
chmod +x "$dir/bin/srun" "$dir/exec/srun"
export FAKE_CALLS="$dir/srun.calls"
: > "$FAKE_CALLS"
# task N [ENV=VALUE ...]: runs array task N of $dir/out/sweep.slurm with the recording srun.
task() {
  local n=$1; shift
  env "$@" SLURM_ARRAY_TASK_ID="$n" SLURM_ARRAY_JOB_ID=4242 PATH="$dir/bin:$PATH" bash "$dir/out/sweep.slurm"
}
calls() { grep -c . "$FAKE_CALLS"; }
two_cases() {
  printf 'base = "%s"\n[[case]]\nname = "a"\nset = ["irrigation.rate = 0.3", %s]\n[[case]]\nname = "b"\nset = ["irrigation.rate = 0.5", %s]\n' "$bed" "$quiet" "$quiet" > "$dir/sweep.toml"
}

case $check in
srun_line)
  two_cases
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" --ranks 2 --threads 3 > /dev/null || fail "emit"
  grep -qxF "# Called as: $lbdem sweep $dir/sweep.toml --emit slurm --out $dir/out --ranks 2 --threads 3" "$dir/out/sweep.slurm" \
    || fail "no line saying how lbdem was called: $(grep '^# Called' "$dir/out/sweep.slurm")"
  task 0 > /dev/null || fail "task 0"
  task 1 SLURM_CPUS_PER_TASK=5 > /dev/null || fail "task 1"
  rm "$dir/out/b/exit_status"  # (a finished case is not run again)
  task 1 LBDEM_SRUN_MPI=pmi2 > /dev/null || fail "task 1 with pmi2"
  cat "$FAKE_CALLS"
  sed -n 1p "$FAKE_CALLS" | grep -qxF "OMP_NUM_THREADS=3 --mpi=pmix --ntasks=2 --cpus-per-task=3 $self run $bed --out $dir/out/a --set irrigation.rate = 0.3 output.vtk = false output.hdf5 = false" \
    || fail "task 0's srun line"
  sed -n 2p "$FAKE_CALLS" | grep -q "^OMP_NUM_THREADS=5 --mpi=pmix --ntasks=2 --cpus-per-task=5 $self run .* --out $dir/out/b " \
    || fail "sbatch --cpus-per-task 5 not taken"
  sed -n 3p "$FAKE_CALLS" | grep -q "^OMP_NUM_THREADS=3 --mpi=pmi2 --ntasks=2 --cpus-per-task=3 " || fail "LBDEM_SRUN_MPI not taken"
  ;;
memory)
  two_cases
  # The larger case: the finer lattice (domain.dx halved: four times the nodes).
  sed -i 's/"irrigation.rate = 0.5", /"irrigation.rate = 0.5", "domain.dx = 0.0001", /' "$dir/sweep.toml"
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" > /dev/null || fail "emit"
  grep '^#SBATCH --mem=\|^# --mem' "$dir/out/sweep.slurm"
  est=$("$lbdem" check "$bed" --set irrigation.rate=0.5 domain.dx=0.0001 output.vtk=false output.hdf5=false | sed -n 's/^memory: an estimated \([0-9.]*\) MB .*/\1/p')
  [ -n "$est" ] || fail "lbdem check printed no estimate in MB"
  grep -q "^# --mem=[0-9]*M: 125 % of the memory lbdem check estimates for the largest case, b ($est MB on 1 rank(s)" "$dir/out/sweep.slurm" \
    || fail "the script does not name case b and check's estimate, $est MB"
  mem=$(sed -n 's/^#SBATCH --mem=\([0-9]*\)M$/\1/p' "$dir/out/sweep.slurm")
  # 1.25 x the estimate (printed to 3 digits) in MiB, rounded up.
  /usr/bin/python3 -c "
import sys; est, mem = float('$est') * 1e6, int('$mem')
lo, hi = 1.25 * est * (1 - 0.005) / 2**20, 1.25 * est * (1 + 0.005) / 2**20 + 1
sys.exit(0 if lo <= mem <= hi else 'mem %d MiB, wanted 1.25 x %g B = %g MiB' % (mem, est, 1.25 * est / 2**20))" || fail "--mem"
  # On 4 ranks: more (each rank its block, halo and libraries).
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out4" --ranks 4 > /dev/null || fail "emit on 4 ranks"
  mem4=$(sed -n 's/^#SBATCH --mem=\([0-9]*\)M$/\1/p' "$dir/out4/sweep.slurm")
  [ "$mem4" -gt "$mem" ] || fail "--mem on 4 ranks $mem4 M, not above $mem M on 1"
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" --overwrite --mem 6G > /dev/null || fail "emit --mem 6G"
  [ "$(grep -c '^#SBATCH --mem=' "$dir/out/sweep.slurm")" -eq 1 ] && grep -qx '#SBATCH --mem=6G' "$dir/out/sweep.slurm" || fail "--mem 6G not written"
  ;;
resubmit)
  two_cases
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" > /dev/null || fail "emit"
  case_dir="$dir/out/a"; log="$case_dir/lbdem.log"
  # The first run: stopped at the time limit after writing a checkpoint.
  FAKE_RUN="mkdir -p $case_dir/checkpoint_00000100 && echo {} > $case_dir/checkpoint_00000100/state.json && echo 'first run: stopped by signal 15' >> $log" \
    FAKE_STATUS=143 task 0 > /dev/null; rc=$?
  [ "$rc" -eq 143 ] && grep -qx 143 "$case_dir/exit_status" || fail "the first run: status $rc"
  grep -q -- '--restart' "$FAKE_CALLS" && fail "the first run was given --restart"
  # Submitted again, unchanged: continued from the checkpoint, the log appended to.
  task 0 > "$dir/task.out" || fail "the resubmitted task: $(cat "$dir/task.out")"
  cat "$dir/task.out"
  sed -n 2p "$FAKE_CALLS" | grep -q -- " --out $case_dir --set .* --restart $case_dir$" || fail "not continued: $(sed -n 2p "$FAKE_CALLS")"
  grep -q '^first run: stopped by signal 15$' "$log" || fail "the log of the first run is gone"
  [ "$(grep -c '^sweep.slurm: running .*task 0 of job 4242: case a' "$log")" -eq 2 ] || fail "not two runs in the log"
  grep -q '^sweep.slurm: running .*, continued from its checkpoint$' "$log" || fail "the log does not say it continued"
  grep -qx 0 "$case_dir/exit_status" || fail "exit_status $(cat "$case_dir/exit_status")"
  # Finished: submitted again, skipped (srun not called), a line in its log.
  n=$(calls)
  out=$(task 0) || fail "a finished case: status $?"
  [ "$out" = "sweep.slurm: task 0: case a finished earlier (exit_status 0); skipped" ] || fail "a finished case not skipped: $out"
  [ "$(calls)" -eq "$n" ] || fail "a finished case was run again"
  grep -q 'finished earlier (exit_status 0); skipped' "$log" || fail "no line in the log"
  grep -qx 0 "$case_dir/exit_status" || fail "exit_status changed"
  # Emitted again over it with --overwrite: the old checkpoint is an earlier sweep's.
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" --overwrite > /dev/null || fail "emit --overwrite"
  grep -q '^sweep.slurm: emitted ' "$log" || fail "no mark of the emission in the log"
  task 0 > /dev/null || fail "task after --overwrite"
  tail -n 1 "$FAKE_CALLS" | grep -q -- " --out $case_dir --overwrite --set .* false$" || fail "not started afresh: $(tail -n 1 "$FAKE_CALLS")"
  # Only a checkpoint being written (checkpoint_*.tmp): not continued.
  rm -rf "$dir/out/b"/checkpoint_*
  FAKE_RUN="mkdir -p $dir/out/b/checkpoint_00000200.tmp && echo {} > $dir/out/b/checkpoint_00000200.tmp/state.json" FAKE_STATUS=143 task 1 > /dev/null
  task 1 > /dev/null
  tail -n 1 "$FAKE_CALLS" | grep -q -- '--restart' && fail "continued from a .tmp checkpoint"
  ;;
resume_run)
  printf 'base = "%s"\n[[case]]\nname = "long"\nset = ["run.steady_tolerance = 0", "run.max_steps = 20000", %s, "run.progress_interval = 0.2"]\n' "$bed" "$quiet" > "$dir/sweep.toml"
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" > /dev/null || fail "emit"
  log="$dir/out/long/lbdem.log"
  SLURM_ARRAY_TASK_ID=0 PATH="$dir/exec:$PATH" bash "$dir/out/sweep.slurm" > "$dir/task1.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do grep -q '^step' "$log" 2>/dev/null && break; sleep 0.1; done
  grep -q '^step' "$log" || { kill -KILL "$pid"; fail "the case printed no progress"; }
  # Slurm's time limit signals the case's processes: here the case itself, the task's child.
  case_pid=$(pgrep -P "$pid")
  [ -n "$case_pid" ] && kill -TERM $case_pid; wait "$pid"
  grep -qx 143 "$dir/out/long/exit_status" || fail "the task recorded $(cat "$dir/out/long/exit_status"), wanted 143"
  # Submitted again as it was emitted.
  SLURM_ARRAY_TASK_ID=0 PATH="$dir/exec:$PATH" bash "$dir/out/sweep.slurm" > "$dir/task2.log" 2>&1 || fail "the resubmitted task: $(cat "$dir/task2.log"; tail -n 3 "$log")"
  grep -qx 0 "$dir/out/long/exit_status" || fail "exit_status $(cat "$dir/out/long/exit_status")"
  grep -q 'stopped by signal 15' "$log" && grep -q '^restart: restarted from step' "$log" \
    && grep -q '^done: 20000 steps' "$log" || fail "lbdem.log does not hold both runs: $(cat "$log")"
  grep -q 'holds an earlier run' "$log" && fail "refused as an earlier run"
  "$expect" 0 "sweep: 1 cases, 0 failed; table" "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" --tabulate || fail "tabulate"
  grep -Eq '^long,0,.*,20000,' "$dir/out/sweep.csv" || fail "the row is not the finished run's: $(cat "$dir/out/sweep.csv")"
  ;;
table)
  # A case without [irrigation] (the fixed bed's own pressure drop), one with it, and four that
  # fail: MPI that cannot start, the same with lbdem's own error in it, MPI's asterisk lines
  # alone (the last line then), Open MPI under srun without PMIx.
  printf 'base = "%s"\n[[case]]\nname = "plain"\nset = ["run.max_steps = 300", %s]\n[[case]]\nname = "irrigated"\nset = ["run.max_steps = 300", "irrigation.rate = 0.3", %s]\n[[case]]\nname = "mpi"\nset = []\n[[case]]\nname = "mpi_lbdem"\nset = []\n[[case]]\nname = "stars"\nset = []\n[[case]]\nname = "srun_none"\nset = []\n' "$bed" "$quiet" "$quiet" > "$dir/sweep.toml"
  "$lbdem" sweep "$dir/sweep.toml" --emit slurm --out "$dir/out" > /dev/null || fail "emit"
  for n in 0 1; do SLURM_ARRAY_TASK_ID=$n PATH="$dir/exec:$PATH" bash "$dir/out/sweep.slurm" > /dev/null || fail "task $n"; done
  # Open MPI's output when it cannot start (a component missing, srun without PMIx).
  cat > "$dir/banner.txt" <<'TXT'
--------------------------------------------------------------------------
A requested component was not found, or was unable to be opened.  This
means that this component is either not installed or is unable to be
used on your system.
--------------------------------------------------------------------------
[node7:05652] *** An error occurred in MPI_Init
[node7:05652] *** on a NULL communicator
[node7:05652] *** MPI_ERRORS_ARE_FATAL (processes in this communicator will now abort,
[node7:05652] ***    and potentially your MPI job)
[node7:05652] Local abort before MPI_INIT completed completed successfully, but am not able to aggregate error messages, and not able to guarantee that all other processes were killed!
TXT
  # Debian's Open MPI under srun --mpi=none (scripts/slurm_check.sh prints it).
  cat > "$dir/srun_none.txt" <<'TXT'
srun: error: node7: task 0: Exited with exit code 1
--------------------------------------------------------------------------
The application appears to have been direct launched using "srun",
but OMPI was not built with SLURM's PMI support and therefore cannot
execute.
--------------------------------------------------------------------------
*** An error occurred in MPI_Init
*** on a NULL communicator
*** MPI_ERRORS_ARE_FATAL (processes in this communicator will now abort,
***    and potentially your MPI job)
[node7:18280] Local abort before MPI_INIT completed completed successfully, but am not able to aggregate error messages, and not able to guarantee that all other processes were killed!
TXT
  FAKE_RUN="cat $dir/banner.txt >> $dir/out/mpi/lbdem.log" FAKE_STATUS=1 task 2 > /dev/null
  FAKE_RUN="cat $dir/srun_none.txt >> $dir/out/srun_none/lbdem.log" FAKE_STATUS=1 task 5 > /dev/null
  FAKE_RUN="{ head -n 5 $dir/banner.txt; echo 'lbdem: error: the run failed here'; tail -n 5 $dir/banner.txt; } >> $dir/out/mpi_lbdem/lbdem.log" FAKE_STATUS=1 task 3 > /dev/null
  FAKE_RUN="sed -n '6,9p' $dir/banner.txt >> $dir/out/stars/lbdem.log" FAKE_STATUS=134 task 4 > /dev/null
  "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" --tabulate
  cat "$dir/out/sweep.csv"
  /usr/bin/python3 - "$dir/out" <<'PY' || fail "sweep.csv"
import csv, json, sys
out = sys.argv[1]
rows = {r["case"]: r for r in csv.DictReader(l for l in open(out + "/sweep.csv") if not l.startswith("#"))}
for name in ("plain", "irrigated"):
    s = json.load(open(f"{out}/{name}/summary.json"))
    flux = s["irrigation"]["outlet_flux_m2_per_s"] if "irrigation" in s else s["outlet_flux_m2_per_s"]
    assert rows[name]["status"] == "0", rows[name]
    assert rows[name]["outlet_flux_m2_per_s"] == "%.6g" % flux, (name, rows[name]["outlet_flux_m2_per_s"], flux)
    assert rows[name]["outlet_flux_m3_per_s"] == "", rows[name]
assert "irrigation" not in json.load(open(out + "/plain/summary.json"))
assert rows["mpi"]["error"] == "A requested component was not found, or was unable to be opened.  This", rows["mpi"]
assert rows["mpi_lbdem"]["error"] == "the run failed here", rows["mpi_lbdem"]
assert rows["srun_none"]["error"] == 'The application appears to have been direct launched using "srun",', rows["srun_none"]
assert rows["stars"]["status"] == "134" and rows["stars"]["error"].endswith("and potentially your MPI job)"), rows["stars"]
print("sweep.csv: fluxes and errors as expected")
PY
  ;;
*) fail "unknown check" ;;
esac
echo "slurm_emitted.sh $check: ok"
