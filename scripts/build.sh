#!/usr/bin/env bash
# Installs what is missing, then configures and builds lbdem in build/ (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${LBDEM_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
