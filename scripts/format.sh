#!/usr/bin/env bash
# Formats the C and C++ sources with the repository's .clang-format.
# Usage: scripts/format.sh          reformat every source in place
#        scripts/format.sh --check  print the files that would change; exit 1 if any
# CLANG_FORMAT names the binary (default: clang-format, from Debian's clang-format).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cf=${CLANG_FORMAT:-clang-format}
command -v "$cf" >/dev/null || { echo "format.sh: $cf not found (apt-get install clang-format)" >&2; exit 2; }
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "usage: scripts/format.sh [--check]" >&2; exit 2 ;;
esac
# The project's own sources, as git knows them (build trees are never listed).
mapfile -t files < <(git ls-files -- sdk framework runner lib plugins tools tests bench editor \
                       | grep -E '\.(c|h|cpp)$')
if [ "$check" = 0 ]; then
  printf '%s\0' "${files[@]}" | xargs -0 -n 16 -P "$(nproc)" "$cf" --style=file -i
  exit 0
fi
# One file per line of output, for every file clang-format would change.
differ=$(printf '%s\0' "${files[@]}" \
  | xargs -0 -n 1 -P "$(nproc)" sh -c '"$0" --style=file "$1" | cmp -s "$1" - || echo "$1"' "$cf" | sort)
if [ -n "$differ" ]; then
  echo "$differ"
  echo "format.sh: $(echo "$differ" | wc -l) of ${#files[@]} files differ from .clang-format (run scripts/format.sh)" >&2
  exit 1
fi
