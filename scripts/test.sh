#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs the test suite with ctest.
# Extra arguments go to ctest (e.g. -L verification, or -LE long to skip long runs).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" "$@"
