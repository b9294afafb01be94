#!/usr/bin/env bash
# The main job: install dependencies, build, and run the demo graph end to end.
# Writes out/demo.mp4, out/demo.glb, out/demo.wav (and cue files) under out/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/install-deps.sh
scripts/build.sh build
build/bin/facegraph run graphs/demo.json --out out "$@"
ls -l out/
