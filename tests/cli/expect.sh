#!/usr/bin/env bash
# expect.sh STATUS PATTERN COMMAND...: runs COMMAND, passes when it exits with STATUS and its
# combined output matches the extended regular expression PATTERN.
set -u
want=$1; pattern=$2; shift 2
out=$("$@" 2>&1); got=$?
printf '%s\n' "$out"
if [ "$got" -ne "$want" ]; then echo "expect.sh: exit status $got, wanted $want"; exit 1; fi
if ! printf '%s\n' "$out" | grep -Eq -- "$pattern"; then echo "expect.sh: output does not match /$pattern/"; exit 1; fi
echo "expect.sh: ok (status $got, output matches)"
