#!/bin/sh
# run_validator.sh PACKAGE_JSON_DIR NPM_DIR FILE...: install the pinned
# gltf-validator from tests/export/package.json into NPM_DIR (once) and run it.
# Skips (exit 77) only when npm/node are absent.
set -e
src=$1; npm_dir=$2; shift 2
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "SKIP: npm/node not installed, cannot run the Khronos glTF Validator" >&2
  exit 77
fi
mkdir -p "$npm_dir"
if [ ! -f "$npm_dir/node_modules/gltf-validator/package.json" ] ||
   ! cmp -s "$src/package.json" "$npm_dir/package.json"; then
  cp "$src/package.json" "$npm_dir/package.json"
  (cd "$npm_dir" && npm install --no-audit --no-fund --loglevel=error) >&2
fi
exec node "$src/validate_gltf.js" "$npm_dir/node_modules" "$@"
