#!/usr/bin/env bash
# fuzz.graph_loader: run the libFuzzer target for a bounded time on a seed
# corpus of every graph in the repo; fail on any crash, leak or sanitizer
# report (libFuzzer exits non-zero and leaves the input in WORK/crash-*).
# The fuzzer stops after SECONDS of fuzzing; on a loaded machine its start
# (running every seed) can take long too, so a wall-clock cap of SECONDS + 15
# interrupts it (SIGINT: libFuzzer exits 72 after its final stats), which
# counts as a clean end: the inputs it ran did not fail.
# usage: run_fuzz.sh FUZZER PLUGIN SOURCE_DIR WORK_DIR SECONDS
set -euo pipefail
fuzzer=$1 plugin=$2 src=$3 work=$4 secs=$5
rm -rf "$work"
mkdir -p "$work/corpus" "$work/seeds"
# Flat seed dir: every graph file we have, good and bad on purpose.
i=0
while IFS= read -r -d '' f; do
  cp "$f" "$work/seeds/$(printf '%04d' $i)-$(basename "$f")"
  i=$((i + 1))
done < <(find "$src/graphs" "$src/tests" -name '*.json' -size -64k -print0 | sort -z)
echo "fuzz: $i seed files, ${secs}s"
export FG_FUZZ_PLUGIN=$plugin
export ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
set +e
timeout --preserve-status -s INT -k 5 $((secs + 15)) \
  "$fuzzer" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -dict="$src/tests/fuzz/graph.dict" -artifact_prefix="$work/" -print_final_stats=1 \
  "$work/corpus" "$work/seeds" >"$work/fuzz.log" 2>&1
rc=$?
set -e
tail -n 25 "$work/fuzz.log"
if [ $rc -eq 72 ] && grep -q "libFuzzer: run interrupted" "$work/fuzz.log"; then
  echo "fuzz: stopped by the $((secs + 15)) s wall-clock cap (a slow machine)"
  rc=0
fi
if [ $rc -ne 0 ] || ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* >/dev/null 2>&1; then
  echo "fuzz.graph_loader: FAIL (exit $rc); reproduce with: FG_FUZZ_PLUGIN=$plugin $fuzzer $work/<artifact>"
  ls "$work" | grep -E '^(crash|leak|timeout|oom)-' || true
  exit 1
fi
echo "fuzz.graph_loader: OK"
