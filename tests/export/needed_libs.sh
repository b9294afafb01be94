#!/bin/sh
# needed_libs.sh READELF PLUGIN: the export plugin only writes, so loading
# it must not load the C++ runtime, tinygltf or stb (milliseconds each).
set -eu
needed=$("$1" -d "$2" | grep NEEDED) || { echo "$2: readelf failed"; exit 1; }
if echo "$needed" | grep -E 'libstdc\+\+|libgcc_s|libtinygltf|libstb'; then
    echo "$2: needs the libraries above"
    exit 1
fi
echo "ok: $2 needs only"
echo "$needed"
