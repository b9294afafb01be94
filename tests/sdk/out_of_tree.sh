#!/usr/bin/env bash
# sdk.out_of_tree: the plugin author's workflow, end to end.
# usage: out_of_tree.sh BUILD_DIR SOURCE_DIR WORK_DIR C_COMPILER SOURCE_PLUGIN_DIR
#  1. cmake --install BUILD_DIR into a temporary prefix; check its layout;
#  2. build sdk/example (copied out of the tree) against the installed CMake
#     package, and again with only pkg-config and the compiler;
#  3. facegraph check-plugin on the result;
#  4. run tests/sdk/example_graph.json with FACEGRAPH_PLUGIN_PATH and check
#     the probe outputs' numbers; a second run gives identical files; without
#     FACEGRAPH_PLUGIN_PATH the graph is refused (exit 2).
set -euo pipefail
build=$1 src=$2 work=$3 cc=$4 srcplug=$5
fail() { echo "sdk.out_of_tree: FAIL: $*" >&2; exit 1; }
step() { echo "== $*"; }
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix

step "install to $prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
for f in bin/facegraph include/facegraph/plugin.h lib/cmake/facegraph/facegraphConfig.cmake \
         lib/cmake/facegraph/facegraphConfigVersion.cmake lib/cmake/facegraph/facegraphTargets.cmake \
         lib/cmake/facegraph/FacegraphPlugin.cmake lib/pkgconfig/facegraph.pc; do
  [ -e "$prefix/$f" ] || fail "$f is not installed"
done
[ -d "$prefix/lib/facegraph/plugins" ] || fail "lib/facegraph/plugins is not installed"
ls "$prefix"/lib/facegraph/plugins/*.so >/dev/null 2>&1 || fail "no plugin installed in lib/facegraph/plugins"
for f in "$prefix"/lib/facegraph/plugins/*; do
  case $(basename "$f") in example_plugin.so|fg_test_*) fail "test/example plugin $f must not be installed";; esac
done

step "build sdk/example out of tree with find_package(facegraph)"
cp -r "$src/sdk/example" "$work/example-src"
cmake -S "$work/example-src" -B "$work/example-build" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_C_FLAGS="-Wall -Wextra -Werror" -DCMAKE_INSTALL_PREFIX="$work/plugin-prefix" \
      >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure"; }
cmake --build "$work/example-build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build"; }
plugin=$work/example-build/example_plugin.so
[ -f "$plugin" ] || fail "the plugin did not land in the project's build dir ($plugin)"
exported=$(nm -D --defined-only "$plugin" | awk '$2 ~ /[TDBR]/ {print $3}' | grep -v '^_' | sort | tr '\n' ' ')
[ "$exported" = "facegraph_plugin_v1 " ] || fail "exports [$exported], expected only facegraph_plugin_v1"
cmake --install "$work/example-build" >/dev/null
[ -f "$work/plugin-prefix/lib/facegraph/plugins/example_plugin.so" ] || fail "cmake --install of the plugin project"

step "build with pkg-config only"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
plugindir=$(pkg-config --variable=plugindir facegraph)
[ "$(realpath "$plugindir")" = "$(realpath "$prefix/lib/facegraph/plugins")" ] || fail "pkg-config plugindir is $plugindir"
mkdir -p "$work/pc"
# shellcheck disable=SC2046
"$cc" -std=c11 -Wall -Wextra -Werror -fPIC -shared -fvisibility=hidden $(pkg-config --cflags facegraph) \
      -o "$work/pc/example_plugin.so" "$work/example-src/example_plugin.c" || fail "pkg-config build"

step "facegraph check-plugin"
"$prefix/bin/facegraph" check-plugin "$plugin" || fail "check-plugin failed on the CMake-built plugin"
"$prefix/bin/facegraph" check-plugin "$work/pc/example_plugin.so" >/dev/null || fail "check-plugin failed on the pkg-config-built plugin"

step "run a graph with FACEGRAPH_PLUGIN_PATH"
graph=$src/tests/sdk/example_graph.json
set +e
FACEGRAPH_PLUGIN_PATH= "$prefix/bin/facegraph" validate "$graph" >"$work/refused.log" 2>&1
rc=$?
set -e
cat "$work/refused.log"
[ "$rc" = 2 ] || fail "without FACEGRAPH_PLUGIN_PATH the graph must be refused with exit 2 (got $rc)"
grep -q 'unknown node type "example.gain/1"' "$work/refused.log" || fail "no 'unknown node type' message"
export FACEGRAPH_PLUGIN_PATH=$work/example-build:$srcplug
"$prefix/bin/facegraph" run "$graph" --out "$work/out1" || fail "facegraph run"
"$prefix/bin/facegraph" run "$graph" --out "$work/out2" >/dev/null || fail "facegraph run (second)"
python3 "$src/tests/sdk/check_outputs.py" "$work/out1" || fail "probe outputs"
for f in "$work"/out1/*.npy; do
  cmp -s "$f" "$work/out2/$(basename "$f")" || fail "$(basename "$f") differs between two runs"
done
echo "sdk.out_of_tree: OK"
