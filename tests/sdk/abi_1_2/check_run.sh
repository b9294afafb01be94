#!/usr/bin/env bash
# sdk.abi_old_minor.run: a graph with the plugin built for ABI 1.2 runs on
# this host, and its output has the numbers: test.source's track
# (f, f mod 4) plus the offset 0.25.
# usage: check_run.sh RUNNER GRAPH WORK_DIR PLUGIN_DIRS
set -euo pipefail
runner=$1 graph=$2 work=$3 dirs=$4
rm -rf "$work"
mkdir -p "$work"
FACEGRAPH_PLUGIN_PATH=$dirs FACEGRAPH_CACHE_DIR=$work/cache "$runner" run "$graph" --out "$work/out" --quiet
python3 - "$work/out/old.npy" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
hlen = struct.unpack("<H", b[8:10])[0]
v = list(struct.unpack("<10f", b[10 + hlen:]))
want = [x + 0.25 for f in range(5) for x in (f, f % 4)]
if v != want:
    sys.exit("old.offset/1 gave %s, expected %s" % (v, want))
print("a plugin of ABI 1.2 ran on this host:", v)
PY
