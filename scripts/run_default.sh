#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and runs the default case end to end: the
# paper's column (cases/column.toml) into runs/column/, then its picture (runs/column/speed.png).
# LBDEM_CASE=cases/other.toml picks another case; extra arguments go to `lbdem run`
# (e.g. --overwrite to replace an earlier run).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
case_file=${LBDEM_CASE:-cases/column.toml}
name=$(basename "$case_file" .toml)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
./build/lbdem run "$case_file" --out "runs/$name" "$@"
# The figures and numbers of the paper's section 5 (speed.png among them) and runs/$name/report.md.
/usr/bin/python3 postprocess/report "runs/$name"
