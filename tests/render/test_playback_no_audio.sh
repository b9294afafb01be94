#!/usr/bin/env bash
# Playback where ALSA has no such device (as with no sound card): one line
# saying it plays silently, none of alsa-lib's own error lines.
# Usage: test_playback_no_audio.sh RUNNER WORK_DIR
set -u
runner=$1 work=$2
rm -rf "$work" && mkdir -p "$work" || exit 1
cat >"$work/play.json" <<'JSON'
{"facegraph": 1, "nodes": {
  "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Hi."}},
  "head": {"type": "fg.head.default/1"},
  "play": {"type": "fg.playback/1", "inputs": {"mesh": "head.mesh", "audio": "speech.audio"},
           "params": {"width": 64, "height": 48, "max_seconds": 0.2}}}}
JSON
err=$(cd "$work" && SDL_VIDEODRIVER=offscreen SDL_AUDIODRIVER=alsa AUDIODEV=facegraph_no_such_pcm \
      FACEGRAPH_CACHE_DIR="$work/cache" "$runner" run play.json --out out --no-cache 2>&1)
rc=$?
fail() { echo "FAIL: $1"; echo "$err"; exit 1; }
[ $rc -eq 0 ] || fail "exit $rc"
[ "$(grep -c 'ALSA lib' <<<"$err")" -eq 0 ] || fail "alsa-lib's error lines on stderr"
[ "$(grep -c '^play: no audio device: playing silently (' <<<"$err")" -eq 1 ] || fail "no one-line notice"
echo "ok: $(grep -c '' <<<"$err") lines, one about the audio"
