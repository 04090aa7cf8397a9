#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and runs the default example case end to
# end into runs/<case>/ (extra arguments go to `lbdem run`, e.g. --overwrite).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
case_file=${LBDEM_CASE:-cases/poiseuille.toml}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
./build/lbdem run "$case_file" "$@"
