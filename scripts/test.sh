#!/usr/bin/env bash
# The whole test suite: install dependencies, then build and run ctest twice —
# a normal build and an AddressSanitizer + UndefinedBehaviorSanitizer build.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/install-deps.sh
jobs=$(nproc)
echo "== build (RelWithDebInfo) =="
scripts/build.sh build
(cd build && ctest --output-on-failure -j"$jobs")
echo "== build-asan (AddressSanitizer + UndefinedBehaviorSanitizer) =="
scripts/build.sh build-asan -DFG_SANITIZE=ON -DFG_BUILD_BENCH=OFF
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build-asan && ctest --output-on-failure -j"$jobs" -LE no_sanitize)
