#!/usr/bin/env bash
# Configure and build one tree.  Usage: scripts/build.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-build}; shift || true
[[ $dir = /* ]] || dir="$root/$dir"
cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >"$dir.configure.log" 2>&1 \
  || { cat "$dir.configure.log" >&2; exit 1; }
# Compiler, linker and CMake diagnostics only: target names such as
# fg_test_unreported_error are not errors.
cmake --build "$dir" -j"$(nproc)" 2>&1 \
  | grep -E ": (fatal )?error:|: warning:|undefined reference|^CMake (Error|Warning)|\*\*\*" >&2 || true
cmake --build "$dir" -j"$(nproc)" >/dev/null
