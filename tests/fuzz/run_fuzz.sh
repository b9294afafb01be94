#!/usr/bin/env bash
# fuzz.NAME: run a libFuzzer target for a bounded time on a seed corpus and
# fail on any crash, leak, timeout, out-of-memory or sanitizer report
# (libFuzzer exits non-zero and leaves the input in WORK/crash-*, leak-*,
# timeout-* or oom-*).  The fuzzer stops after SECONDS of fuzzing; on a
# loaded machine its start (running every seed) can take long too, so a
# wall-clock cap of SECONDS + 30 interrupts it (SIGINT: libFuzzer exits 72
# after its final stats), which counts as a clean end: the inputs it ran
# did not fail.
#
# usage: run_fuzz.sh NAME FUZZER WORK_DIR SECONDS [options]
#   --seeds DIR     copy DIR's files (recursively, under 64 KiB) into the
#                   seed corpus; repeatable
#   --glob PATTERN  only seed files whose name matches (default: all)
#   --dict FILE     a libFuzzer dictionary
#   --max-len N     the longest input libFuzzer makes
#   --env VAR=VAL   set in the fuzzer's environment; repeatable
# The FG_FUZZ_SECONDS environment variable, when set, overrides SECONDS
# (longer local runs: run the script by hand, ctest's TIMEOUT would stop it).
set -euo pipefail
name=$1 fuzzer=$2 work=$3 secs=${FG_FUZZ_SECONDS:-$4}
shift 4
seed_dirs=() glob='*' opts=()
while [ $# -gt 0 ]; do
  case $1 in
    --seeds) seed_dirs+=("$2"); shift 2 ;;
    --glob) glob=$2; shift 2 ;;
    --dict) opts+=("-dict=$2"); shift 2 ;;
    --max-len) opts+=("-max_len=$2"); shift 2 ;;
    --env) export "${2?}"; shift 2 ;;
    *) echo "run_fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
rm -rf "$work"
mkdir -p "$work/corpus" "$work/seeds"
# A flat seed dir (numbered: two dirs may hold the same name).
i=0
for dir in "${seed_dirs[@]}"; do
  while IFS= read -r -d '' f; do
    cp "$f" "$work/seeds/$(printf '%04d' $i)-$(basename "$f")"
    i=$((i + 1))
  done < <(find "$dir" -type f -name "$glob" -size -64k -print0 | sort -z)
done
echo "fuzz.$name: $i seed files, ${secs}s"
export ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cap=$((secs + 30))
set +e
timeout --preserve-status -s INT -k 5 $cap \
  "$fuzzer" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 "${opts[@]}" \
  -artifact_prefix="$work/" -print_final_stats=1 \
  "$work/corpus" "$work/seeds" >"$work/fuzz.log" 2>&1
rc=$?
set -e
tail -n 25 "$work/fuzz.log"
if [ $rc -eq 72 ] && grep -q "libFuzzer: run interrupted" "$work/fuzz.log"; then
  echo "fuzz.$name: stopped by the $cap s wall-clock cap (a slow machine)"
  rc=0
fi
if [ $rc -ne 0 ] || ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* >/dev/null 2>&1; then
  echo "fuzz.$name: FAIL (exit $rc); reproduce with: $fuzzer $work/<artifact>"
  ls "$work" | grep -E '^(crash|leak|timeout|oom)-' || true
  echo "(keep a fixed input as a regression: tests/fuzz/regressions/$name/)"
  exit 1
fi
echo "fuzz.$name: OK"
