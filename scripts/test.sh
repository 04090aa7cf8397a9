#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs the test suite with ctest.
# Without arguments it runs everything but the long verification runs (label long);
# extra arguments go to ctest instead, e.g. -L long, or -L verification.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
cd build
if [ $# -eq 0 ]; then set -- -LE long; fi
ctest --output-on-failure -j"$(nproc)" "$@"
