#!/usr/bin/env bash
# install.graphs: `cmake --install` ships what the README's commands need.
# usage: check_install.sh BUILD_DIR WORK_DIR [SHARED_DIR]
#  1. install into a temporary prefix: the example graphs and their schema
#     in share/facegraph/graphs, the README and the docs in
#     share/doc/facegraph;
#  2. from an unrelated folder, with no plugin variable, the installed runner
#     validates every installed graph and runs the installed demo (no video,
#     30 fps): the glTF and WAV are written (fg_espeak_child, installed
#     beside the plugins, speaks it);
#  3. the MediaPipe and ICT FaceKit graphs without their faces are refused
#     naming head.file; with --set head.file=SHARED_DIR/... they validate.
set -euo pipefail
build=$1 work=$2 shared=${3:-}
fail() { echo "install.graphs: FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/elsewhere"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
graphs=$prefix/share/facegraph/graphs
docs=$prefix/share/doc/facegraph
for f in "$graphs/demo.json" "$graphs/play.json" "$graphs/facegraph.schema.json" \
         "$graphs/paper/fig6a.json" "$graphs/speech/hello_en.json" \
         "$graphs/mediapipe/demo_mediapipe.json" "$graphs/mediapipe/canonical_face_model.binding.json" \
         "$docs/README.md" "$docs/architecture.md" "$docs/binding.md" "$docs/plugin-guide.md" \
         "$docs/contact-sheet.png" "$docs/pictures/blender_vs_ours.png" "$docs/editor.md" \
         "$docs/editor/editor.png" "$prefix/bin/facegraph-editor"; do
  [ -f "$f" ] || fail "$f is not installed"
done
# The program espeak-ng's synthesis started ahead runs in, beside the plugins.
[ -x "$prefix/lib/facegraph/plugins/fg_espeak_child" ] || fail "fg_espeak_child is not installed beside the plugins"

cd "$work/elsewhere"
run() { env -u FACEGRAPH_PLUGIN_PATH "$prefix/bin/facegraph" "$@"; }
n=0
while IFS= read -r g; do
  case $g in */mediapipe/*|*/ict/*) continue;; esac
  run validate "$g" --quiet --out out || fail "validate $g (installed)"
  n=$((n + 1))
done < <(find "$graphs" -name '*.json' ! -name '*.schema.json' ! -name '*binding.json' | sort)
echo "validated $n installed graphs"

run run "$graphs/demo.json" --skip video --fps 30 --out out --quiet || fail "run the installed demo"
for f in out/demo.glb out/demo.wav out/demo_cues.json; do
  [ -s "$f" ] || fail "the installed demo did not write $f"
done
[ ! -e out/demo.mp4 ] || fail "--skip video still wrote the video"
echo "installed demo: $(ls out | tr '\n' ' ')"

mp=$graphs/mediapipe/demo_mediapipe.json
if run validate "$mp" --quiet --out out 2>"$work/mp.err"; then fail "the MediaPipe graph validated without its face"; fi
grep -q "nodes.head.params.file: cannot read" "$work/mp.err" || { cat "$work/mp.err"; fail "no clear error for the missing face"; }
echo "without its face: $(head -1 "$work/mp.err")"
face=$shared/assets/mediapipe-canonical-face/canonical_face_model.glb
if [ -n "$shared" ] && [ -f "$face" ]; then
  run validate "$mp" --quiet --out out --set head.file="$face" || fail "the MediaPipe graph with --set head.file"
  echo "with --set head.file=$face: ok"
fi
ict=$graphs/ict/demo_ict.json
if run validate "$ict" --quiet --out out 2>"$work/ict.err"; then fail "the ICT graph validated without its character"; fi
grep -q "nodes.head.params.file: cannot read" "$work/ict.err" || { cat "$work/ict.err"; fail "no clear error for the missing character"; }
char=$shared/assets/ict-facekit/ict_face_arkit.glb
if [ -n "$shared" ] && [ -f "$char" ]; then
  run validate "$ict" --quiet --out out --set head.file="$char" --set character.file="$char" ||
    fail "the ICT graph with --set head.file and character.file"
  echo "ICT graph with its character: ok"
fi
echo "install.graphs: ok"
