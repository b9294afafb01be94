#!/bin/sh
# Re-project the capture layout onto the default head and rewrite the
# generated blocks of lib/face/fg_capture_layout.c.  Run after
# changing the head's shape, then rebuild (twice: the table feeds the
# head's marker binding) and re-run the head tests.
# usage: tests/face/regen_layout.sh BUILD_DIR
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)/lib/face/fg_capture_layout.c
tmp=$(mktemp)
"$1/bin/fg_head_gen_layout" > "$tmp"
python3 - "$src" "$tmp" <<'PY'
import re, sys
src, gen = sys.argv[1], open(sys.argv[2]).read()
text = open(src).read()
for tag in ("SITES", "FEATURES"):
    pat = re.compile(r"/\* BEGIN GENERATED %s \*/.*?/\* END GENERATED %s \*/" % (tag, tag), re.S)
    block = pat.search(gen).group(0)
    text, n = pat.subn(lambda _: block, text)
    assert n == 1, tag
open(src + ".tmp", "w").write(text)
PY
mv "$src.tmp" "$src"
rm -f "$tmp"
