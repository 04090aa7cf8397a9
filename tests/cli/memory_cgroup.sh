#!/usr/bin/env bash
# memory_cgroup.sh LBDEM CASES SCRATCH: lbdem inside a memory cgroup of 1 GiB, as a batch job
# (Slurm) gets one. The 3D column needs an estimated 1.17 GB: `check` and `run` refuse it, one
# line and exit 2, naming the cgroup's limit and where it was read, before allocating anything
# (an OOM kill would be exit 137 with no word); the spacing the refusal suggests is valid and fits
# in the same cgroup. The cgroup is made under this process's own (cgroup v1's memory hierarchy)
# or at the root of cgroup v2 (its memory controller enabled there if it is not), and removed
# at the end. Skips (77) where no cgroup can be made: not root, no memory controller, a
# read-only /sys/fs/cgroup.
set -u
lbdem=$1 cases=$2 scratch=$3
limit=$((1024 * 1024 * 1024))
skip() { echo "memory_cgroup: skipped: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not root"

made="" enabled=""
cleanup() {
  if [ -n "$made" ]; then
    # MPI's helpers (a singleton's orted) may outlive lbdem by a moment.
    for _ in $(seq 50); do
      rmdir "$made" 2>/dev/null && break
      sleep 0.1
    done
    [ -d "$made" ] && echo "memory_cgroup: could not remove $made"
  fi
  if [ -n "$enabled" ]; then echo "-memory" > "$enabled/cgroup.subtree_control" 2>/dev/null; fi
}
trap cleanup EXIT
trap "exit 143" TERM INT

name=lbdem_memory_test_$$
# cgroup v1: the memory controller's hierarchy, a child of this process's own cgroup.
v1=$(sed -n 's/^[0-9]*:\([^:]*,\)\{0,1\}memory\(,[^:]*\)\{0,1\}:\(.*\)$/\3/p' /proc/self/cgroup)
if [ -n "$v1" ] && [ -d /sys/fs/cgroup/memory ]; then
  dir=/sys/fs/cgroup/memory${v1%/}/$name
  if mkdir "$dir" 2>/dev/null; then
    made=$dir
    echo $limit > "$dir/memory.limit_in_bytes" || skip "cannot set $dir/memory.limit_in_bytes"
    file=memory.limit_in_bytes
  fi
fi
# cgroup v2: a child of the root (a cgroup with processes cannot hand controllers to children).
if [ -z "$made" ]; then
  root=/sys/fs/cgroup
  [ -f $root/cgroup.controllers ] || root=/sys/fs/cgroup/unified
  [ -f $root/cgroup.controllers ] || skip "no cgroup v1 memory hierarchy nor cgroup v2"
  grep -qw memory $root/cgroup.controllers || skip "cgroup v2 without the memory controller"
  if ! grep -qw memory $root/cgroup.subtree_control; then
    echo "+memory" > $root/cgroup.subtree_control 2>/dev/null || skip "cannot enable the memory controller"
    enabled=$root
  fi
  dir=$root/$name
  mkdir "$dir" 2>/dev/null || skip "cannot make $dir"
  made=$dir
  echo $limit > "$dir/memory.max" || skip "cannot set $dir/memory.max"
  file=memory.max
fi

# Runs a command inside the cgroup: its output and exit status.
inside() { bash -c 'echo $$ > "$0/cgroup.procs" && exec "$@"' "$made" "$@" 2>&1; }

fail=0
# check: refused, one line naming the estimate, the 1.07 GB and the cgroup's file.
out=$(inside "$lbdem" check "$cases/column3d.toml"); s=$?
printf '%s\n' "$out"
pattern="^lbdem: error: .*column3d.toml: domain.dx: 0.0006 m gives 104 x 104 x 300 nodes; the run needs an estimated 1.1[0-9] GB .*more than the 1.0[0-9] GB of memory available to the process \\($file of the cgroup $made.*\\); increase domain.dx \\(domain.dx = [0-9.e-]+ m (with run.coarse_levels = [0-9] )?would fit: [0-9]+ x [0-9]+ x [0-9]+ nodes, an estimated [0-9.]+ [MGk]B; the finest spacing that fits and divides the domain into whole nodes\\) or run on more nodes$"
if [ $s -ne 2 ] || [ "$(printf '%s\n' "$out" | wc -l)" -ne 1 ] || ! printf '%s\n' "$out" | grep -Eq "$pattern"; then
  echo "memory_cgroup: check: exit $s, wanted 2 and one line matching /$pattern/"
  fail=1
fi
# The suggested spacing (and coarse start, where it names one) passes in the same cgroup.
dx=$(printf '%s\n' "$out" | sed -n 's/.*increase domain.dx (domain.dx = \([0-9.e-]*\) m.*/\1/p')
levels=$(printf '%s\n' "$out" | sed -n 's/.*increase domain.dx (domain.dx = [0-9.e-]* m with run.coarse_levels = \([0-9]*\) would fit.*/\1/p')
set_levels=()
[ -n "$levels" ] && set_levels=("run.coarse_levels=$levels")
out=$(inside "$lbdem" check "$cases/column3d.toml" --set "domain.dx=$dx" "${set_levels[@]}"); s=$?
printf '%s\n' "$out" | tail -1
if [ $s -ne 0 ] || ! printf '%s\n' "$out" | grep -Eq "^memory: an estimated .* 1.0[0-9] GB available \\($file of the cgroup $made.*\\)$"; then
  echo "memory_cgroup: check at the suggested domain.dx = $dx ${set_levels[*]}: exit $s, wanted 0"
  fail=1
fi
# run: refused alike before anything is allocated or written.
rm -rf "$scratch/memory_cgroup_run"
out=$(inside "$lbdem" run "$cases/column3d.toml" --out "$scratch/memory_cgroup_run" --quiet); s=$?
printf '%s\n' "$out"
if [ $s -ne 2 ] || [ "$(printf '%s\n' "$out" | wc -l)" -ne 1 ] || ! printf '%s\n' "$out" | grep -Eq "$pattern" ||
  [ -e "$scratch/memory_cgroup_run" ]; then
  echo "memory_cgroup: run: exit $s, wanted 2, one line and no output folder"
  fail=1
fi
[ $fail -eq 0 ] && echo "memory_cgroup: ok"
exit $fail
