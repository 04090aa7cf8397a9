#!/usr/bin/env bash
# hardening.sh CHECK LBDEM CASES SCRATCH: data safety, batches and I/O errors (issue 13).
#   full_disk   a run on a file system too small for its second checkpoint: exit 1, one line
#               naming the file and "No space left on device", the first checkpoint intact
#               (a restart from it works), no partial checkpoint and no .tmp file left
#   damaged     --restart RUN_DIR passes over a damaged newest checkpoint (truncated
#               lattice.h5, empty state.json) to the newest intact one and says so; a damaged
#               checkpoint named directly, or a folder with none intact: exit 2, the file named
#   inputs      a restart after the bed's particle file or a key of the case changed: exit 2
#               naming the file or the key; the changeable keys (run.max_steps...) may change
#   overwrite   --overwrite removes exactly what OUT/MANIFEST lists (report.md included), not
#               a user's fields_notes.txt or particles_mine.csv; without a MANIFEST (an older
#               lbdem) today's rule with a warning
#   sweep       a sweep with one diverging case: both rows in sweep.csv, the failed one with
#               its status and error, exit 1; the good case's lbdem.log holds its output
#   out_folder  an output folder that cannot be written (read-only file system, a parent that
#               is a file) and image-packing --out naming a folder: exit 2, one line, no .tmp
# Checks that mount a small or read-only tmpfs skip (exit 77) where mounting is not permitted.
set -u
check=$1; lbdem=$2; cases=$3; scratch=$4
here=$(cd "$(dirname "$0")" && pwd)
expect="$here/expect.sh"
dir="$scratch/hardening_$check"
mnt="$dir/mnt"
cleanup() { mountpoint -q "$mnt" 2>/dev/null && umount "$mnt"; }
trap cleanup EXIT
cleanup
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "hardening.sh $check: FAILED: $*"; exit 1; }
mount_tmpfs() {  # mount_tmpfs SIZE: a small file system at $mnt, or skip
  mkdir -p "$mnt"
  if ! mount -t tmpfs -o "size=$1" tmpfs "$mnt" 2>"$dir/mount.err"; then
    echo "hardening.sh $check: SKIPPED: cannot mount a tmpfs here ($(cat "$dir/mount.err")); run as root"
    exit 77
  fi
}
fixed=(--quiet --set run.steady_tolerance=0 output.vtk=false output.hdf5=false)

case "$check" in
full_disk)
  # One checkpoint of the fixed bed (100 x 200 nodes) takes about 1.8 MB; the file system is
  # sized from a first run so that the first checkpoint fits and the second cannot.
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/probe" "${fixed[@]}" run.end_time=0.4 || fail "probe run"
  kb=$(du -sk "$dir/probe/checkpoint_00000100" | cut -f1)
  mount_tmpfs "$(( kb * 3 / 2 ))k"
  out="$mnt/run"
  "$lbdem" run "$cases/fixed_bed.toml" --out "$out" "${fixed[@]}" run.end_time=1.2 run.checkpoint_interval=0.4 > "$dir/log" 2>&1
  rc=$?
  cat "$dir/log"
  [ "$rc" -eq 1 ] || fail "exit status $rc on a full disk, wanted 1"
  [ "$(grep -c . "$dir/log")" -eq 1 ] || fail "not one line of output"
  grep -Eq "^lbdem: error: $out/checkpoint_00000200.*: No space left on device$" "$dir/log" || fail "the line does not name the checkpoint's file and the reason"
  [ -f "$out/checkpoint_00000100/state.json" ] || fail "the complete checkpoint is gone"
  [ ! -e "$out/checkpoint_00000200" ] || fail "a complete-looking partial checkpoint"
  leftovers=$(find "$out" -name '*.tmp')
  [ -z "$leftovers" ] || fail "temporary files left: $leftovers"
  cp -r "$out" "$dir/copy"
  "$expect" 0 "restarted from step 100" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/copy" --out "$dir/continued" \
    --set run.steady_tolerance=0 output.vtk=false output.hdf5=false run.max_steps=200 || fail "restart from the kept checkpoint"
  ;;
damaged)
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${fixed[@]}" run.max_steps=300 run.checkpoint_interval=0.4 || fail "run a"
  [ -d "$dir/a/checkpoint_00000200" ] && [ -d "$dir/a/checkpoint_00000300" ] || fail "no checkpoints at steps 200 and 300"
  grep -q '"fnv1a64"' "$dir/a/checkpoint_00000300/state.json" || fail "state.json records no checksums"
  cp -r "$dir/a" "$dir/pristine"
  head -c 1000 "$dir/a/checkpoint_00000300/lattice.h5" > "$dir/t.h5" && mv "$dir/t.h5" "$dir/a/checkpoint_00000300/lattice.h5"
  loud=(--set run.steady_tolerance=0 output.vtk=false output.hdf5=false run.max_steps=300)
  "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --out "$dir/b" "${loud[@]}" > "$dir/b.log" 2>&1 || { cat "$dir/b.log"; fail "restart b"; }
  cat "$dir/b.log"
  grep -Eq "^lbdem: warning: --restart: continuing from checkpoint_00000200, the newest intact checkpoint; passed over checkpoint_00000300 \(.*lattice.h5: 1000 bytes, state.json records [0-9]+ \(truncated or damaged\)\)$" "$dir/b.log" \
    || fail "truncated lattice.h5 not passed over with a word of it"
  grep -q 'restarted from step 200' "$dir/b.log" || fail "not restarted from step 200"
  "$expect" 2 "checkpoint_00000300: --restart: a damaged checkpoint: .*checkpoint_00000300/lattice.h5: 1000 bytes" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/checkpoint_00000300" --out "$dir/c" || fail "damaged checkpoint named directly"
  rm -rf "$dir/a"; cp -r "$dir/pristine" "$dir/a"
  : > "$dir/a/checkpoint_00000300/state.json"
  "$expect" 0 "passed over checkpoint_00000300 \(.*state.json: unreadable or empty" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --out "$dir/d" "${loud[@]}" || fail "empty state.json not passed over"
  printf 'x' | dd of="$dir/a/checkpoint_00000200/solid_mapped.csv" bs=1 seek=10 conv=notrunc 2>/dev/null
  "$expect" 2 "a/: --restart: holds no intact checkpoint: checkpoint_00000300 .*; checkpoint_00000200 \(.*solid_mapped.csv: its checksum differs" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a/" --out "$dir/e" || fail "no intact checkpoint"
  ;;
inputs)
  cp "$cases/fixed_bed_particles.csv" "$dir/bed.csv"
  bed=(particles.file="$dir/bed.csv")
  "$lbdem" run "$cases/fixed_bed.toml" --out "$dir/a" "${fixed[@]}" run.max_steps=100 "${bed[@]}" || fail "run a"
  # The changeable keys may change.
  "$expect" 0 "restarted from step 100" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --out "$dir/b" \
    --set run.steady_tolerance=1e-9 run.max_steps=200 output.hdf5=true run.progress_interval=5 "${bed[@]}" || fail "changeable keys refused"
  "$expect" 2 "fixed_bed.toml: fluid.magic: 0.1875 then, 0.25 now: changed since checkpoint_00000100 was written" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --out "$dir/c" "${fixed[@]}" run.max_steps=200 fluid.magic=0.25 "${bed[@]}" || fail "a changed key"
  # A checkpoint of an earlier lbdem records no fluid.equilibrium: it was a compressible run.
  cp -r "$dir/a" "$dir/old"
  /usr/bin/python3 - "$dir/old/checkpoint_00000100/state.json" <<'PY' || fail "editing state.json"
import json, sys
state = json.load(open(sys.argv[1]))
del state["inputs"]["case"]["fluid.equilibrium"]
state.pop("state_fnv1a64", None)  # which that lbdem did not write either
json.dump(state, open(sys.argv[1], "w"))
PY
  "$expect" 0 "restarted from step 100" "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/old" --out "$dir/old_b" \
    --set run.max_steps=200 "${bed[@]}" || fail "a checkpoint without fluid.equilibrium refused"
  "$expect" 2 "fixed_bed.toml: fluid.equilibrium: 'compressible' then, 'incompressible' now: changed since" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/old" --out "$dir/old_c" "${fixed[@]}" run.max_steps=200 fluid.equilibrium=incompressible "${bed[@]}" || fail "equilibrium changed on restart"
  # One disk moved by 0.1 mm (its x in the second data line of the file).
  /usr/bin/python3 - "$dir/bed.csv" <<'PY' || fail "editing the bed"
import sys
lines = open(sys.argv[1]).read().splitlines()
k = next(i for i, l in enumerate(lines) if l and l[0].isdigit())
cells = lines[k].split(",")
cells[1] = repr(float(cells[1]) + 1e-4)
lines[k] = ",".join(cells)
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
  "$expect" 2 "bed.csv: particles.file: changed since checkpoint_00000100 was written" \
    "$lbdem" run "$cases/fixed_bed.toml" --restart "$dir/a" --out "$dir/d" "${fixed[@]}" run.max_steps=200 "${bed[@]}" || fail "a changed particle file"
  ;;
overwrite)
  run=(run "$cases/cavity.toml" --out "$dir/a" --quiet --set run.end_time=2.0 output.interval=1.0)
  "$lbdem" "${run[@]}" || fail "run a"
  grep -qx 'summary.json' "$dir/a/MANIFEST" && grep -qx 'MANIFEST' "$dir/a/MANIFEST" && grep -qx 'fields.pvd' "$dir/a/MANIFEST" \
    && grep -q '^checkpoint_' "$dir/a/MANIFEST" || fail "MANIFEST lacks the run's files: $(cat "$dir/a/MANIFEST")"
  echo "report.md" >> "$dir/a/MANIFEST"; echo "# report" > "$dir/a/report.md"
  echo "notes" > "$dir/a/fields_notes.txt"; echo "id,x,y,r" > "$dir/a/particles_mine.csv"
  "$lbdem" "${run[@]}" --overwrite || fail "run a again with --overwrite"
  [ -f "$dir/a/fields_notes.txt" ] && [ -f "$dir/a/particles_mine.csv" ] || fail "--overwrite removed a user's file"
  [ ! -e "$dir/a/report.md" ] || fail "--overwrite left the earlier run's report.md"
  [ -f "$dir/a/summary.json" ] && grep -qx 'summary.json' "$dir/a/MANIFEST" || fail "no new run"
  rm "$dir/a/MANIFEST"
  "$expect" 0 "warning: .*a/: no MANIFEST \(an earlier run by an older lbdem\)|warning: .*a: no MANIFEST \(an earlier run by an older lbdem\)" \
    "$lbdem" "${run[@]}" --overwrite || fail "no warning without a MANIFEST"
  ;;
sweep)
  cat > "$dir/sweep.toml" <<EOF
base = "$cases/cavity.toml"
[[case]]
name = "good"
set = ["run.end_time = 2.0", "output.vtk = false"]
[[case]]
name = "diverging"
set = ["fluid.collision = 'bgk'", "fluid.nu = 1e-9", "boundary.top.velocity = [0.029, 0.0]", "output.vtk = false"]
EOF
  "$lbdem" sweep "$dir/sweep.toml" --out "$dir/out" > "$dir/log" 2>&1
  rc=$?
  cat "$dir/log"
  [ "$rc" -eq 1 ] || fail "exit status $rc, wanted 1"
  cat "$dir/out/sweep.csv" || fail "no sweep.csv"
  grep -q '^case,status,.*,error$' "$dir/out/sweep.csv" || fail "no error column"
  grep -Eq '^good,0,.*,$' "$dir/out/sweep.csv" || fail "no row of the good case"
  grep -Eq '^diverging,1,.*the run diverged at step 100' "$dir/out/sweep.csv" || fail "no row of the failed case with its error"
  grep -q '^done: ' "$dir/out/good/lbdem.log" || fail "the good case's lbdem.log lacks its done: line"
  grep -q 'dt = ' "$dir/out/good/lbdem.log" || fail "the good case's lbdem.log lacks its units"
  grep -q 'lbdem: error: .*diverged' "$dir/out/diverging/lbdem.log" || fail "the failed case's log lacks its error"
  ;;
out_folder)
  echo "a file" > "$dir/afile"
  "$expect" 2 "^lbdem: error: .*cavity.toml: --out: .*afile/run: cannot create the output folder: Not a directory" \
    "$lbdem" run "$cases/cavity.toml" --out "$dir/afile/run" || fail "a parent that is a file"
  mkdir -p "$dir/folder.csv"
  # One bright disk of radius 20 px on a dark ground (binary PGM).
  /usr/bin/python3 -c "
import sys
n = 100
px = bytes(255 if (x - 50) ** 2 + (y - 50) ** 2 <= 400 else 0 for y in range(n) for x in range(n))
open(sys.argv[1], 'wb').write(b'P5 %d %d 255\n' % (n, n) + px)" "$dir/disk.pgm" || fail "writing the image"
  "$expect" 2 "^lbdem: error: .*folder.csv: --out: is a folder" \
    "$lbdem" image-packing "$dir/disk.pgm" --pixel-size 1e-4 --out "$dir/folder.csv" || fail "image-packing --out a folder"
  [ -z "$(find "$dir" -name '*.tmp')" ] || fail "a .tmp file left: $(find "$dir" -name '*.tmp')"
  mount_tmpfs 1m
  mkdir -p "$mnt/run"
  mount -o remount,ro "$mnt" || { echo "hardening.sh $check: SKIPPED: cannot remount read-only"; exit 77; }
  out=$("$lbdem" run "$cases/cavity.toml" --out "$mnt/run" 2>&1); rc=$?
  printf '%s\n' "$out"
  [ "$rc" -eq 2 ] || fail "exit status $rc for a read-only folder, wanted 2"
  [ "$(printf '%s\n' "$out" | grep -c .)" -eq 1 ] || fail "more than one line"
  printf '%s\n' "$out" | grep -Eq "cavity.toml: --out: $mnt/run: cannot write in the output folder: Read-only file system" || fail "the line does not say why"
  ;;
*) fail "unknown check" ;;
esac
echo "hardening.sh $check: ok"
