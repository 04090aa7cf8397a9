#!/usr/bin/env bash
# scripts/slurm_check.sh [LBDEM]: an emitted sweep on a real Slurm, on this machine alone.
#
# Starts munge, slurmctld and slurmd with a minimal slurm.conf in a temporary folder (nothing
# under /etc is read or written; ports SLURM_CHECK_PORT and the one after it, default 16817),
# emits a two-case sweep of cases/fixed_bed.toml (`lbdem sweep --emit slurm --time 00:01:00`:
# one case of 3 000 000 steps, a few minutes, that the one-minute limit cuts, one of 2000 steps
# that finishes), submits it, waits for both tasks, checks that the long case was stopped at its limit with a
# checkpoint (exit_status 143), resubmits the array unchanged but for a longer limit on sbatch's
# command line (`sbatch --time=00:10:00 sweep.slurm`), waits, and checks that both cases
# finished (exit_status 0): the long one continued from its checkpoint, the short one skipped,
# and `lbdem sweep --tabulate` exits 0. The case runs under `srun --mpi=pmix` as emitted.
#
# Installs nothing: it needs slurmctld, slurmd, sbatch, squeue and munged (Debian 12:
# `apt-get install slurm-wlm munge`) and root (slurmd starts jobs as their user). It stops the
# daemons it started; the folder stays (its path is printed) with the daemons' logs.
# LBDEM: the lbdem executable (default build/lbdem). Takes about 3 minutes. Exit 0 when every
# check passes, 1 when one fails, 2 when something it needs is missing.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
lbdem=$(readlink -f "${1:-$root/build/lbdem}")
port=${SLURM_CHECK_PORT:-16817}
missing=()
for tool in munged slurmctld slurmd sbatch squeue scontrol; do
  command -v "$tool" > /dev/null || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm_check.sh: missing ${missing[*]}: install Slurm and munge (Debian 12: apt-get install slurm-wlm munge)" >&2
  exit 2
fi
[ "$(id -u)" -eq 0 ] || { echo "slurm_check.sh: run as root (slurmd starts the jobs as their user)" >&2; exit 2; }
[ -x "$lbdem" ] || { echo "slurm_check.sh: $lbdem: no lbdem executable (build it, or name it)" >&2; exit 2; }

tmp=$(mktemp -d /tmp/lbdem_slurm_check.XXXXXX)
chmod 755 "$tmp"
echo "slurm_check.sh: working in $tmp"
pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null; done
}
trap stop EXIT
fail() {
  echo "slurm_check.sh: FAILED: $*"
  for f in slurmctld.log slurmd.log; do echo "--- $tmp/$f (end)"; tail -n 15 "$tmp/$f" 2> /dev/null; done
  exit 1
}

# munge, with its own key and socket.
mkdir -p "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 711 "$tmp/munge"; chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged -F -f --key-file="$tmp/munge/munge.key" --socket="$socket" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed" &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start: $(cat "$tmp/munge/munged.log" 2> /dev/null)"

# Slurm: one node, this machine, with its cores and most of its memory.
host=$(hostname -s)
cpus=$(nproc)
memory=$(($(sed -n 's/^MemTotal: *\([0-9]*\) kB/\1/p' /proc/meminfo) / 1024 * 9 / 10))
mkdir -p "$tmp/state" "$tmp/spool"
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=lbdemcheck
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" > "$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" > "$tmp/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  sinfo -h -o '%T' 2> /dev/null | grep -Eq '^(idle|mixed|allocated)' && break
  sleep 0.3
done
sinfo -h -o '%T' 2> /dev/null | grep -Eq '^idle' || fail "the node did not come up: $(sinfo 2>&1)"
srun --mpi=list 2>&1 | grep -q pmix || fail "this Slurm has no PMIx plugin (srun --mpi=list: $(srun --mpi=list 2>&1 | tr '\n' ' '))"
echo "slurm_check.sh: Slurm is up ($(sinfo -h -o '%N: %c CPUs, %m MB'))"
# lbdem's MPI under srun: with PMIx, as the script emits it; without (MpiDefault=none here), for
# the record: Debian's Open MPI does not start then.
srun -n 1 --mpi=pmix "$lbdem" check "$root/cases/cavity.toml" > "$tmp/srun_pmix.log" 2>&1 \
  || fail "lbdem check under srun --mpi=pmix: $(cat "$tmp/srun_pmix.log")"
echo "slurm_check.sh: srun --mpi=pmix lbdem check: $(head -n 1 "$tmp/srun_pmix.log")"
srun -n 1 --mpi=none "$lbdem" check "$root/cases/cavity.toml" > "$tmp/srun_none.log" 2>&1
echo "slurm_check.sh: srun --mpi=none lbdem check: exit status $? ($(grep -v '^-*$' "$tmp/srun_none.log" | head -n 1))"

# The sweep: a case the limit cuts and one that finishes.
cat > "$tmp/sweep.toml" <<EOF
base = "$root/cases/fixed_bed.toml"
[[case]]
name = "long"
set = ["run.steady_tolerance = 0", "run.max_steps = 3000000", "run.end_time = 12000", "output.vtk = false", "output.hdf5 = false", "run.progress_interval = 5"]
[[case]]
name = "short"
set = ["run.steady_tolerance = 0", "run.max_steps = 2000", "output.vtk = false", "output.hdf5 = false"]
EOF
out="$tmp/sweep"
"$lbdem" sweep "$tmp/sweep.toml" --emit slurm --out "$out" --time 00:01:00 || fail "emit"
# submit ARGS...: sbatch ARGS, then waits for the job's tasks to leave the queue (at most 10 min).
submit() {
  local job
  job=$(sbatch --parsable "$@") || fail "sbatch $*"
  job=${job%%;*}
  echo "slurm_check.sh: submitted job $job (sbatch $*)"
  for _ in $(seq 1200); do
    [ -z "$(squeue -h -j "$job" 2> /dev/null)" ] && return 0
    sleep 0.5
  done
  fail "job $job still queued or running after 10 minutes: $(squeue)"
}
submit "$out/sweep.slurm"
cat "$out"/logs/*.out
for c in long short; do echo "--- $c/lbdem.log (end)"; tail -n 4 "$out/$c/lbdem.log"; done
[ "$(cat "$out/short/exit_status" 2> /dev/null)" = 0 ] || fail "the short case: exit_status $(cat "$out/short/exit_status" 2> /dev/null)"
grep -q 'stopped by signal 15' "$out/long/lbdem.log" || fail "the long case was not stopped by the time limit's SIGTERM"
ls -d "$out"/long/checkpoint_*/ > /dev/null 2>&1 || fail "the long case left no checkpoint"
echo "slurm_check.sh: the long case stopped at its limit: exit_status $(cat "$out/long/exit_status" 2> /dev/null || echo none)"
# Resubmitted: the script as emitted, a longer limit on sbatch's command line.
submit --time=00:10:00 "$out/sweep.slurm"
cat "$out"/logs/*.out
for c in long short; do echo "--- $c/lbdem.log (end)"; tail -n 4 "$out/$c/lbdem.log"; done
[ "$(cat "$out/long/exit_status" 2> /dev/null)" = 0 ] || fail "the long case after the resubmission: exit_status $(cat "$out/long/exit_status" 2> /dev/null)"
grep -q '^restart: restarted from step' "$out/long/lbdem.log" || fail "the long case did not continue from its checkpoint"
grep -q '^done: 3000000 steps' "$out/long/lbdem.log" || fail "the long case did not reach its 3000000 steps"
grep -q 'finished earlier (exit_status 0); skipped' "$out/short/lbdem.log" || fail "the short case was not skipped"
[ "$(grep -c '^done: ' "$out/short/lbdem.log")" -eq 1 ] || fail "the short case ran twice"
"$lbdem" sweep "$tmp/sweep.toml" --out "$out" --tabulate || fail "--tabulate"
echo "slurm_check.sh: ok (both cases finished; $tmp)"
