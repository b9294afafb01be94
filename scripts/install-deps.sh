#!/usr/bin/env bash
# Installs every Debian package facegraph needs. Idempotent; silent when all is present.
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config git
  libcjson-dev libopenblas-dev liblapacke-dev
  libsdl2-dev libsdl2-ttf-dev libtinygltf-dev
  libespeak-ng-dev espeak-ng-data espeak-ng flite1-dev
  libsqlite3-dev libsndfile1-dev libsoxr-dev libstb-dev zlib1g-dev libxxhash-dev
  libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us pocketsphinx-testdata pocketsphinx
  libgcrypt20-dev python3-yaml slurmctld slurmd slurm-client munge
  ffmpeg xvfb fonts-dejavu-core
  clang-14 libclang-rt-14-dev clang-format
  python3 python3-jsonschema
  blender python3-numpy chromium-headless-shell libjs-three
)
# Node.js (for the glTF validator) may come from elsewhere; only ask apt when absent.
command -v npm >/dev/null 2>&1 || pkgs+=(nodejs npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
