#!/usr/bin/env bash
# checksums.sh KIND LBDEM CASES SCRATCH: every file of a checkpoint is protected by a checksum.
# A run writes a checkpoint; then, one file at a time, a copy of it has one byte changed in the
# middle of that file, its size kept (what a bad sector or a bit flip does, which a size check
# cannot see), and --restart of the copy must refuse it with exit 2, naming that file and its
# checksum. The files are the ones state.json lists (lattice, particles, mapped solid, loads,
# tracer, LIGGGHTS' restart) and state.json itself, whose edits keep it valid JSON: a digit of
# its step changed, and its "checksums" key renamed (which, unprotected, turned verification off).
#   KIND: fixed_bed (a 2D fixed bed), tracer (its tracer test stopped mid-way), coupled (LIGGGHTS)
set -u
kind=$1; lbdem=$2; cases=$3; scratch=$4
dir="$scratch/checksums_$kind"
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "checksums.sh $kind: FAILED: $*"; exit 1; }
quiet=(--quiet --set output.vtk=false output.hdf5=false)

case "$kind" in
fixed_bed)
  case_file="$cases/fixed_bed.toml"
  run=(--set run.steady_tolerance=0 output.vtk=false output.hdf5=false run.max_steps=200 run.checkpoint_interval=0.8)
  "$lbdem" run "$case_file" --out "$dir/a" --quiet "${run[@]}" > /dev/null 2>&1 || fail "the run"
  ;;
tracer)
  # The tracer phase's checkpoint: a tracer pulse through the fixed bed's steady flow, stopped
  # by SIGTERM once the test prints progress; the checkpoint then holds the tracer's state. Steps of
  # 10 ms (40000 of them, a few seconds), so that the test is still running when the signal comes.
  case_file="$cases/fixed_bed.toml"
  "$lbdem" run "$case_file" --out "$dir/a" --set tracer.side=top tracer.diffusivity=1e-8 tracer.duration=400 tracer.time_step=0.01 \
    output.vtk=false output.hdf5=false run.progress_interval=0.2 > "$dir/a.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do grep -q '^tracer: step' "$dir/a.log" && break; sleep 0.1; done
  kill -TERM "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" -eq 143 ] || { cat "$dir/a.log"; fail "exit status $rc after SIGTERM in the tracer test, wanted 143"; }
  quiet+=(tracer.side=top tracer.diffusivity=1e-8 tracer.duration=400 tracer.time_step=0.01)
  ;;
coupled)
  case_file="$cases/settling_disk.toml"
  "$lbdem" run "$case_file" --out "$dir/a" --quiet --set run.end_time=0.02 run.checkpoint_interval=0.01 \
    output.vtk=false output.hdf5=false > /dev/null 2>&1 || fail "the run"
  ;;
*) fail "unknown kind" ;;
esac

newest=$(ls -d "$dir"/a/checkpoint_* 2>/dev/null | sort | tail -1)
[ -n "$newest" ] || fail "no checkpoint written"
name=$(basename "$newest")
files=$(/usr/bin/python3 -c "import json, sys; print(' '.join(json.load(open(sys.argv[1]))['checksums']))" "$newest/state.json") \
  || fail "state.json lists no checksums"
[ -n "$files" ] || fail "state.json lists no checksums"
case "$kind" in
tracer) [[ " $files " == *" tracer.json "* ]] || fail "the checkpoint holds no tracer state (no tracer.json in $files)" ;;
coupled) [[ " $files " == *" liggghts.restart "* ]] || fail "no liggghts.restart in $files" ;;
esac

# refuse FILE PATTERN: the copy with FILE edited is refused, exit 2, one error line matching.
refuse() {
  local what=$1 pattern=$2 out rc
  out=$("$lbdem" run "$case_file" --restart "$dir/b/$name" --out "$dir/c" --overwrite "${quiet[@]}" 2>&1)
  rc=$?
  [ "$rc" -eq 2 ] || { printf '%s\n' "$out"; fail "$what: exit status $rc, wanted 2"; }
  printf '%s\n' "$out" | grep -Eq "^lbdem: error: .*$pattern" || { printf '%s\n' "$out"; fail "$what: not named"; }
  echo "checksums.sh $kind: $what refused"
}

for f in $files; do
  rm -rf "$dir/b"; cp -r "$dir/a" "$dir/b"
  target="$dir/b/$name/$f"
  size=$(stat -c %s "$target")
  /usr/bin/python3 - "$target" <<'PY' || fail "editing $f"
import sys
p = sys.argv[1]
data = bytearray(open(p, "rb").read())
k = len(data) // 2
data[k] ^= 0x01          # one bit of one byte, in the middle of the file
open(p, "r+b").write(data)
PY
  [ "$(stat -c %s "$target")" -eq "$size" ] || fail "$f changed size"
  refuse "$f with one bit changed" "$name/$f: its checksum differs"
done

for edit in step key; do
  rm -rf "$dir/b"; cp -r "$dir/a" "$dir/b"
  target="$dir/b/$name/state.json"
  size=$(stat -c %s "$target")
  /usr/bin/python3 - "$target" "$edit" <<'PY' || fail "editing state.json"
import json, re, sys
p, edit = sys.argv[1], sys.argv[2]
text = open(p).read()
if edit == "step":  # the last digit of the step, still a valid number
    m = re.search(r'"step": *(\d+)', text)
    d = m.end(1) - 1
    text = text[:d] + str((int(text[d]) + 1) % 10) + text[d + 1:]
else:  # "checksums" renamed, same length
    assert '"checksums"' in text
    text = text.replace('"checksums"', '"checksumz"', 1)
json.loads(text)
open(p, "w").write(text)
PY
  [ "$(stat -c %s "$target")" -eq "$size" ] || fail "state.json changed size"
  refuse "state.json with its $edit edited" "$name/state.json: its contents differ from the checksum it records"
done
echo "checksums.sh $kind: passed"
