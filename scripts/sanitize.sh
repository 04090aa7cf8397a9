#!/usr/bin/env bash
# The sanitizer configuration: AddressSanitizer + UndefinedBehaviorSanitizer (LBDEM_SANITIZE=ON),
# Debug (assertions on) at -O1, in build-asan/, then the unit and verification tests but the
# long ones. Extra arguments go to ctest instead, e.g. -R test_case_config, or -L cli.
# A UBSan finding halts the test that hit it; leaks are checked, bar those of Open MPI and its
# components at exit (tests/sanitizer/lsan.supp).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
build=${LBDEM_SANITIZE_BUILD:-build-asan}
jobs=${LBDEM_JOBS:-$(nproc)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DLBDEM_SANITIZE=ON -DLBDEM_NATIVE=OFF \
      "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" "-DCMAKE_C_FLAGS_DEBUG=-g -O1" ${LBDEM_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j"$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1}
# The slow unwinder at malloc: the stacks of Open MPI's allocations reach libmpi (lsan.supp).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/sanitizer/lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
cd "$build"
if [ $# -eq 0 ]; then set -- -L "unit|verification" -LE long; fi
ctest --output-on-failure -j"$jobs" "$@"
