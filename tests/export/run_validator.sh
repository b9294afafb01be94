#!/bin/sh
# run_validator.sh PACKAGE_DIR NPM_DIR FILE...: install the Khronos glTF
# Validator pinned by PACKAGE_DIR/package.json and package-lock.json into
# NPM_DIR (once; again when they change) and run it on each FILE.
# The install takes the package from npm's cache when it is there
# (--prefer-offline), else from the npm registry, and checks it against the
# lock file's integrity hash.  Skips (exit 77) only when npm/node are absent
# (scripts/install-deps.sh installs them).
set -e
src=$1; npm_dir=$2; shift 2
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "SKIP: npm/node not installed, cannot run the Khronos glTF Validator" >&2
  exit 77
fi
mkdir -p "$npm_dir"

install() {
  if [ -f "$npm_dir/node_modules/gltf-validator/package.json" ] &&
     cmp -s "$src/package.json" "$npm_dir/package.json" &&
     cmp -s "$src/package-lock.json" "$npm_dir/package-lock.json"; then
    return 0
  fi
  cp "$src/package.json" "$src/package-lock.json" "$npm_dir/"
  if ! (cd "$npm_dir" && npm ci --prefer-offline --no-audit --no-fund --loglevel=error) >&2; then
    echo "run_validator.sh: could not install gltf-validator from tests/export/package-lock.json" \
         "(not in npm's cache and the npm registry is unreachable?)" >&2
    rm -f "$npm_dir/package.json"
    return 1
  fi
}

# Tests run in parallel: one install at a time in NPM_DIR.
if command -v flock >/dev/null 2>&1; then
  exec 9>"$npm_dir/.install.lock"
  flock 9
fi
install
exec 9>&-
exec node "$src/validate_gltf.js" "$npm_dir/node_modules" "$@"
