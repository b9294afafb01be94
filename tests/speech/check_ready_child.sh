#!/bin/sh
# The synthesis program `facegraph run` starts before it reads the graph
# (lib/speech/fg_espeak_child.h): the speech node takes it, the WAV is the
# one a forked synthesis makes, a child not taken (the speech node cached)
# is stopped and reaped, and a graph without espeak-ng starts none.
# usage: check_ready_child.sh FACEGRAPH FG_ESPEAK_CHILD GRAPH_DIR WORK
set -eu
runner=$1 program=$2 graphs=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
export FACEGRAPH_CACHE_DIR="$work/cache"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Every start of the program, with its pid and arguments, and its end:
# a child taken by the speech node ends with 0, one the runner stops does
# not end (it is killed).
cat >"$work/program.sh" <<SH
#!/bin/sh
echo "\$\$ start \$*" >>"$work/starts.log"
"$program" "\$@"
echo "\$\$ exit \$?" >>"$work/starts.log"
SH
chmod +x "$work/program.sh"
# The same, as the program itself (exec): its pid is the program's.
cat >"$work/program_exec.sh" <<SH
#!/bin/sh
echo "\$\$ start \$*" >>"$work/starts.log"
exec "$program" "\$@"
SH
chmod +x "$work/program_exec.sh"

# First a run that lists espeak-ng's voices into the cache: a process that
# has to list them loads the library itself, and then forks its synthesis.
FG_ESPEAK_CHILD=fork "$runner" run "$graphs/speech_wav.json" -q --out "$work/warm" --cache-dir "$work/nodes" \
  || fail "the first run failed"
: >"$work/starts.log"

text="The ready child speaks this line, $$."
FG_ESPEAK_CHILD="$work/program.sh" "$runner" run "$graphs/speech_wav.json" -q --out "$work/ahead" \
  --cache-dir "$work/nodes" --set "speech.text=$text" || fail "the run with the program started ahead failed"
pid=$(head -n 1 "$work/starts.log" | cut -d' ' -f1)
[ "$(grep -c start "$work/starts.log")" -eq 1 ] && grep -q -- "^$pid start --ready\$" "$work/starts.log" ||
  fail "expected one start, of the ready child: $(cat "$work/starts.log")"
grep -q "^$pid exit 0\$" "$work/starts.log" || fail "the ready child was not taken: $(cat "$work/starts.log")"

FG_ESPEAK_CHILD=fork "$runner" run "$graphs/speech_wav.json" -q --out "$work/forked" --no-cache \
  --set "speech.text=$text" || fail "the forked run failed"
cmp "$work/ahead/clip.wav" "$work/forked/clip.wav" || fail "the WAV differs from a forked synthesis's"

# The same line again: the speech node comes from the cache, the child
# started for it is not taken, and it is gone when the run is (killed so
# soon that it may not have logged its start).
: >"$work/starts.log"
FG_ESPEAK_CHILD="$work/program_exec.sh" "$runner" run "$graphs/speech_wav.json" -q --out "$work/cached" \
  --cache-dir "$work/nodes" --set "speech.text=$text" || fail "the cached run failed"
pid=$(head -n 1 "$work/starts.log" | cut -d' ' -f1)
if [ -n "$pid" ]; then
  grep -q -- "^$pid start --ready\$" "$work/starts.log" || fail "not the ready child: $(cat "$work/starts.log")"
  if kill -0 "$pid" 2>/dev/null; then fail "the child not taken (pid $pid) is still there"; fi
fi
cmp "$work/ahead/clip.wav" "$work/cached/clip.wav" || fail "the cached run's WAV differs"

# A name in the environment that is not this run's own child is ignored.
FG_ESPEAK_READY="1 2 3 4 5 $work/program.sh" FG_ESPEAK_CHILD=fork "$runner" run "$graphs/speech_wav.json" -q \
  --out "$work/forged" --no-cache --set "speech.text=$text" || fail "a run with a foreign FG_ESPEAK_READY failed"
cmp "$work/ahead/clip.wav" "$work/forged/clip.wav" || fail "the WAV with a foreign FG_ESPEAK_READY differs"

# A graph without espeak-ng starts nothing.
: >"$work/starts.log"
sed 's|fg.tts.espeak/1|fg.tts.flite/1|' "$graphs/speech_wav.json" >"$work/flite.json"
FG_ESPEAK_CHILD="$work/program.sh" "$runner" run "$work/flite.json" -q --out "$work/flite" \
  --cache-dir "$work/nodes" || fail "the Flite run failed"
if grep -q start "$work/starts.log"; then fail "a graph without espeak-ng started: $(cat "$work/starts.log")"; fi
echo "ok: taken, the same WAV as a fork's, stopped when not needed, a foreign name ignored, none without espeak-ng"
