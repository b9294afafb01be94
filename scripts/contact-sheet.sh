#!/usr/bin/env bash
# contact-sheet.sh — renders the paper's figure graphs (graphs/paper/fig4,
# fig5a-f, fig6a-d: the same sentence, the same seed, the same frame) and
# tiles them, labelled, into one PNG.
#
#   scripts/contact-sheet.sh [OUT.png]      default: docs/contact-sheet.png
#   FACEGRAPH=path/to/facegraph             default: build/bin/facegraph
#
# Needs the built runner and plugins, and ffmpeg (drawtext + DejaVu font) for
# the tiling.  The output is replaced only once it is complete.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runner=${FACEGRAPH:-$root/build/bin/facegraph}
out=${1:-$root/docs/contact-sheet.png}
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
bold=/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf

die() { echo "contact-sheet: $*" >&2; exit 1; }
command -v ffmpeg >/dev/null 2>&1 || die "ffmpeg not found on PATH (it tiles the images; install the Debian package 'ffmpeg')"
[ -x "$runner" ] || die "runner $runner not found: build first (scripts/build.sh) or set FACEGRAPH"
[ -f "$font" ] && [ -f "$bold" ] || die "font $font not found (Debian package fonts-dejavu-core)"
mkdir -p "$(dirname "$out")" || die "cannot create $(dirname "$out")"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

figs=(fig4 fig5a fig5b fig5c fig5d fig5e fig5f fig6a fig6b fig6c fig6d)
declare -A label=(
  [fig4]="4   neutral (visual speech only)"
  [fig5a]="5(a)  L angry  |  R neutral"
  [fig5b]="5(b)  L angry  |  R sad"
  [fig5c]="5(c)  L happy  |  R neutral"
  [fig5d]="5(d)  L happy  |  R sad"
  [fig5e]="5(e)  L happy  |  R angry"
  [fig5f]="5(f)  L disgust  |  R angry"
  [fig6a]="6(a)  upper angry / lower happy"
  [fig6b]="6(b)  upper angry / lower neutral"
  [fig6c]="6(c)  upper sad / lower neutral"
  [fig6d]="6(d)  upper disgust / lower happy"
)
for f in "${figs[@]}"; do
  echo "contact-sheet: rendering graphs/paper/$f.json" >&2
  "$runner" run "$root/graphs/paper/$f.json" --out "$work" --quiet \
    || die "graphs/paper/$f.json failed (see the messages above)"
  [ -f "$work/$f.png" ] || die "graphs/paper/$f.json wrote no $f.png"
  printf '%s' "${label[$f]}" > "$work/$f.txt"
done

# The twelfth tile explains the sheet.  drawtext reads text from files, so
# nothing needs escaping.
sentence=$(sed -n 's/.*"text": "\([^"]*\)".*/\1/p' "$root/graphs/paper/fig4.json" | head -1)
frame=$(sed -n 's/.*"frame": \([0-9]*\).*/\1/p' "$root/graphs/paper/fig4.json" | head -1)
cat > "$work/legend.txt" <<TXT
Paper Figs. 4-6, facegraph

"$sentence"
frame $frame (t = $(awk "BEGIN{printf \"%.2f\", $frame/100}") s), seed 1
default head, default database

L / R are the SUBJECT's left
and right: the subject's left
is on the image's RIGHT.

graphs/paper/*.json
scripts/contact-sheet.sh
TXT

tw=400; th=450   # tile size (renders are 480x540)
inputs=() filters="" n=0
for f in "${figs[@]}"; do
  inputs+=(-i "$work/$f.png")
  filters+="[$n:v]scale=${tw}:${th},drawbox=y=0:w=iw:h=34:color=black@0.55:t=fill,"
  filters+="drawtext=fontfile=$bold:textfile=$work/$f.txt:fontsize=19:fontcolor=white:x=10:y=8[t$n];"
  n=$((n + 1))
done
inputs+=(-f lavfi -i "color=c=0x1c1f26:s=${tw}x${th}")
filters+="[$n:v]drawtext=fontfile=$font:textfile=$work/legend.txt:fontsize=17:line_spacing=7:fontcolor=white:x=22:y=40[t$n];"
filters+="[t0][t1][t2][t3]hstack=4[r0];[t4][t5][t6][t7]hstack=4[r1];[t8][t9][t10][t11]hstack=4[r2];"
filters+="[r0][r1][r2]vstack=3[sheet]"

tmp="$out.tmp.png"
ffmpeg -v error -y "${inputs[@]}" -filter_complex "$filters" -map "[sheet]" -frames:v 1 "$tmp" \
  || { rm -f "$tmp"; die "ffmpeg could not compose the sheet"; }
mv -f "$tmp" "$out"
echo "contact-sheet: wrote $out" >&2
