#!/usr/bin/env bash
# sdk.out_of_tree: the plugin author's workflow, end to end.
# usage: out_of_tree.sh BUILD_DIR SOURCE_DIR WORK_DIR C_COMPILER SOURCE_PLUGIN_DIR CXX_COMPILER
#  1. cmake --install BUILD_DIR into a temporary prefix; check its layout;
#     the installed runner finds the installed built-in plugins with no
#     environment variable;
#  2. build the installed example project (share/facegraph/example) against
#     the installed CMake package, and again with only pkg-config and the
#     compiler;
#  3. facegraph check-plugin on the result;
#  4. run tests/sdk/example_graph.json with FACEGRAPH_PLUGIN_PATH and check
#     the probe outputs' numbers; a second run gives identical files; without
#     FACEGRAPH_PLUGIN_PATH the graph is refused (exit 2);
#  5. tests/sdk/oot_motion, a plugin written from the guide alone (ports that
#     depend on a param, motion → motion, a CSV sink, a runner command),
#     built the same way, checked, and run between built-in stages (TTS →
#     visemes → it → probe) with exact numbers; --set changes its ports; a
#     run-time refusal exits 1; its command runs and fails cleanly;
#     oot_life's loudness node evaluates its CURVE param with h->curve_eval:
#     the numbers of fg.intensity.curve for the same curve;
#  6. tests/sdk/cxx_plugin, every descriptor macro from C++11 and C++20
#     with pkg-config: both builds pass check-plugin and describe the same
#     node.
set -euo pipefail
build=$1 src=$2 work=$3 cc=$4 srcplug=$5 cxx=$6
fail() { echo "sdk.out_of_tree: FAIL: $*" >&2; exit 1; }
step() { echo "== [${SECONDS}s] $*"; }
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
  case $(basename "$f") in example_plugin.so|fg_test_*|oot_*) fail "test/example plugin $f must not be installed";; esac
done
for f in share/doc/facegraph/plugin-guide.md share/facegraph/example/CMakeLists.txt share/facegraph/example/example_plugin.c; do
  [ -f "$prefix/$f" ] || fail "$f is not installed"
done
# The installed runner, run from elsewhere with no plugin variable, loads
# the installed plugins (and nothing from the build tree).
(cd / && env -u FACEGRAPH_PLUGIN_PATH "$prefix/bin/facegraph" plugins) >"$work/plugins.log" 2>&1 \
  || { cat "$work/plugins.log"; fail "facegraph plugins (installed)"; }
grep -q "fg.probe/1" "$work/plugins.log" || { cat "$work/plugins.log"; fail "the installed runner does not find fg.probe"; }
grep -q "$prefix/lib/facegraph/plugins/fg_probe.so" "$work/plugins.log" \
  || { cat "$work/plugins.log"; fail "fg.probe does not come from $prefix/lib/facegraph/plugins"; }
! grep -v "$prefix/" "$work/plugins.log" | grep -q "$build/" || { cat "$work/plugins.log"; fail "the installed runner loads from the build tree"; }

step "build the installed example out of tree with find_package(facegraph)"
cp -r "$prefix/share/facegraph/example" "$work/example-src"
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

step "a plugin written from the guide: tests/sdk/oot_motion"
cp -r "$src/tests/sdk/oot_motion" "$work/oot-src"
cmake -S "$work/oot-src" -B "$work/oot-build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_FLAGS="-Wall -Wextra -Werror" \
      >"$work/oot-configure.log" 2>&1 || { cat "$work/oot-configure.log"; fail "configure oot_motion"; }
cmake --build "$work/oot-build" >"$work/oot-build.log" 2>&1 || { cat "$work/oot-build.log"; fail "build oot_motion"; }
"$prefix/bin/facegraph" check-plugin "$work/oot-build/oot_motion.so" >"$work/oot-check.log" \
  || { cat "$work/oot-check.log"; fail "check-plugin on oot_motion"; }
grep -q "0 failed, 0 warnings: OK" "$work/oot-check.log" || { cat "$work/oot-check.log"; fail "check-plugin warnings on oot_motion"; }
grep -q "^PASS oot.motion.stack/1: ports() for count=8" "$work/oot-check.log" \
  || { cat "$work/oot-check.log"; fail "check-plugin did not try ports() for other params"; }
export FACEGRAPH_PLUGIN_PATH=$work/oot-build
graph=$src/tests/sdk/oot_motion_graph.json
"$prefix/bin/facegraph" run "$graph" --out "$work/oot-out" --quiet || fail "facegraph run $graph"
python3 "$src/tests/sdk/check_oot_motion.py" "$work/oot-out" || fail "oot_motion probe outputs"
ls "$work/oot-out/csv" | grep -v '^stacked.csv$' && fail "a temporary file was left beside csv/stacked.csv"
# Its runner command.
"$prefix/bin/facegraph" --help 2>&1 | grep -q "oot_csv_rows .*Count the rows of a CSV file" || fail "oot_csv_rows not in --help"
rows=$("$prefix/bin/facegraph" oot_csv_rows "$work/oot-out/csv/stacked.csv" 2>&1) || fail "facegraph oot_csv_rows: $rows"
[ "$rows" = "oot_csv_rows: $work/oot-out/csv/stacked.csv: $(wc -l <"$work/oot-out/csv/stacked.csv") rows" ] \
  || fail "facegraph oot_csv_rows said: $rows"
set +e
err=$("$prefix/bin/facegraph" oot_csv_rows "$work/nonexistent.csv" 2>&1)
rc=$?
set -e
[ "$rc" = 2 ] && [ "$err" = "facegraph oot_csv_rows: cannot read $work/nonexistent.csv" ] \
  || fail "oot_csv_rows on a missing file: exit $rc, said: $err"
# Fewer ports after --set: the link to motion2 no longer resolves (exit 2).
set +e
"$prefix/bin/facegraph" validate "$graph" --set stack.count=2 >"$work/oot-set.log" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] || { cat "$work/oot-set.log"; fail "--set stack.count=2 must make the graph invalid (got exit $rc)"; }
grep -q 'nodes.stack.inputs.motion2: unknown input "motion2" of oot.motion.stack/1 (inputs: motion0, motion1)' \
  "$work/oot-set.log" || { cat "$work/oot-set.log"; fail "no unknown-input message after --set"; }
# Motions of different lengths (two lines): the node refuses at run time, exit 1, no output.
set +e
"$prefix/bin/facegraph" run "$src/tests/sdk/oot_motion_mismatch.json" --out "$work/oot-bad" --quiet >"$work/oot-bad.log" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/oot-bad.log"; fail "mismatched motions must fail at run time with exit 1 (got $rc)"; }
grep -Eq "stack.*oot.motion.stack/1.*input motion1: [0-9]+ frames, dim [0-9]+, space 0; motion0 has [0-9]+ frames" "$work/oot-bad.log" \
  || { cat "$work/oot-bad.log"; fail "the run-time error does not name the node and the input"; }
[ ! -e "$work/oot-bad/stacked.json" ] || fail "a failed run left an output"
# Rates that validation can see disagree: refused before anything runs.
set +e
"$prefix/bin/facegraph" validate "$src/tests/sdk/oot_motion_mismatch.json" --set slow.fps=50 >"$work/oot-rate.log" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] && grep -q 'nodes.stack.inputs.motion1: input "motion1" runs at 50 fps (from slow.motion)' "$work/oot-rate.log" \
  || { cat "$work/oot-rate.log"; fail "different rates must be refused at validate naming the port (exit $rc)"; }

step "the guide's motion-layer example: tests/sdk/oot_life"
cp -r "$src/tests/sdk/oot_life" "$work/life-src"
cmake -S "$work/life-src" -B "$work/life-build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_FLAGS="-Wall -Wextra -Werror" \
      >"$work/life-configure.log" 2>&1 || { cat "$work/life-configure.log"; fail "configure oot_life"; }
cmake --build "$work/life-build" >"$work/life-build.log" 2>&1 || { cat "$work/life-build.log"; fail "build oot_life"; }
FACEGRAPH_PLUGIN_PATH=$work/life-build "$prefix/bin/facegraph" run "$src/tests/sdk/oot_life_graph.json" \
  --out "$work/life-out" --quiet || fail "facegraph run oot_life_graph.json"
python3 "$src/tests/sdk/check_oot_life.py" "$work/life-out" || fail "oot_life: the layer or the control track does not arrive"
# Its loudness node's CURVE param goes through the host's curve_eval: the
# same numbers as fg.intensity.curve; a bad curve is an invalid graph.
FACEGRAPH_PLUGIN_PATH=$work/life-build "$prefix/bin/facegraph" run "$src/tests/sdk/oot_curve_graph.json" \
  --out "$work/curve-out" --quiet || fail "facegraph run oot_curve_graph.json"
python3 "$src/tests/sdk/check_oot_curve.py" "$work/curve-out" || fail "oot_curve: the host's curve differs"
set +e
FACEGRAPH_PLUGIN_PATH=$work/life-build "$prefix/bin/facegraph" validate "$src/tests/sdk/oot_curve_graph.json" \
  --set 'shaped.shape={"keys": [[0, 1], [0, 2]]}' >"$work/curve-bad.log" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "nodes.shaped.params.shape.keys\[1\]" "$work/curve-bad.log" \
  || { cat "$work/curve-bad.log"; fail "a bad curve must be refused at validate naming its key (exit $rc)"; }

step "the descriptor macros from C++: tests/sdk/cxx_plugin"
mkdir -p "$work/cxx11" "$work/cxx20"
for std in 11 20; do
  # shellcheck disable=SC2046
  "$cxx" -std=c++$std -Wall -Wextra -Werror -pedantic -fPIC -shared -fvisibility=hidden $(pkg-config --cflags facegraph) \
    -o "$work/cxx$std/cxx_plugin.so" "$src/tests/sdk/cxx_plugin/cxx_plugin.cc" || fail "C++$std build of cxx_plugin"
  "$prefix/bin/facegraph" check-plugin "$work/cxx$std/cxx_plugin.so" >"$work/cxx$std.log" \
    || { cat "$work/cxx$std.log"; fail "check-plugin on the C++$std cxx_plugin"; }
  grep -q "0 failed, 0 warnings: OK" "$work/cxx$std.log" || { cat "$work/cxx$std.log"; fail "check-plugin warnings on C++$std"; }
  # 12: three each for gain and window, one each for loop and mode, four lists.
  grep -q "^PASS cxx.params/1: ran with 12 other param value(s)" "$work/cxx$std.log" \
    || { cat "$work/cxx$std.log"; fail "check-plugin did not vary the list param"; }
  FACEGRAPH_PLUGIN_PATH=$work/cxx$std "$prefix/bin/facegraph" inspect cxx.params/1 --json >"$work/cxx$std.json" \
    || fail "inspect cxx.params/1 (C++$std)"
done
sed -i '/"file":/d' "$work/cxx11.json" "$work/cxx20.json"
cmp -s "$work/cxx11.json" "$work/cxx20.json" || { diff "$work/cxx11.json" "$work/cxx20.json"; fail "C++11 and C++20 describe cxx.params differently"; }
grep -q '"default":[[:space:]]*"exact"' "$work/cxx20.json" || { cat "$work/cxx20.json"; fail "the enum default is not the label"; }

step "install the plugin into the facegraph installation (FACEGRAPH_INSTALL_TO_FACEGRAPH)"
cmake -S "$work/oot-src" -B "$work/oot-build" -DFACEGRAPH_INSTALL_TO_FACEGRAPH=ON >/dev/null || fail "reconfigure oot_motion"
cmake --install "$work/oot-build" >/dev/null || fail "cmake --install oot_motion"
[ -f "$prefix/lib/facegraph/plugins/oot_motion.so" ] || fail "oot_motion.so is not in $prefix/lib/facegraph/plugins"
(cd / && env -u FACEGRAPH_PLUGIN_PATH "$prefix/bin/facegraph" validate "$graph") || fail "the installed plugin is not found without FACEGRAPH_PLUGIN_PATH"
echo "sdk.out_of_tree: OK (${SECONDS}s)"
