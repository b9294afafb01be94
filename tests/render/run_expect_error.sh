#!/usr/bin/env bash
# run_expect_error.sh RUNNER GRAPH OUT_DIR EXIT_CODE TEXT
# Runs a graph that must fail: the runner exits with EXIT_CODE, prints an
# error containing TEXT, and leaves no output file behind.
set -u
runner=$1 graph=$2 out=$3 want=$4 text=$5
rm -rf "$out" && mkdir -p "$out"
err=$("$runner" run "$graph" --out "$out" --quiet 2>&1 >/dev/null)
code=$?
if [ "$code" != "$want" ]; then echo "exit $code, want $want; stderr: $err"; exit 1; fi
case $err in *"$text"*) ;; *) echo "stderr lacks '$text': $err"; exit 1 ;; esac
left=$(find "$out" -type f | head -1)
if [ -n "$left" ]; then echo "output left behind: $left"; exit 1; fi
echo "ok: exit $code: $err"
