#!/bin/sh
# Rewrite the generated table of docs/markers.md from the capture layout.
# Run after changing lib/face/fg_capture_layout.c (or regen_layout.sh).
# usage: tests/face/regen_markers_doc.sh BUILD_DIR
set -eu
doc=$(cd "$(dirname "$0")/../.." && pwd)/docs/markers.md
tmp=$(mktemp)
"$1/bin/fg_head_markers_doc" > "$tmp"
python3 "$(dirname "$0")/check_markers_doc.py" --write "$doc" "$tmp"
rm -f "$tmp"
