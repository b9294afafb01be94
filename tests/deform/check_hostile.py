#!/usr/bin/env python3
"""Hostile head files, special files and bad audio through the runner
(stdlib only).

usage: check_hostile.py RUNNER REPO_DIR WORKDIR SHARED_DIR

1. A glTF whose nodes share children (an exponential walk) is refused by
   `validate` and by `run` at once (exit 2), naming the file and the nodes.
2. A FIFO in place of the head file, its binding or a glTF buffer, and of
   the graph file, the plugin index, a node-cache entry or espeak-ng's
   cached voice list, ends every command quickly with a clear error (or,
   for the caches, a miss): no command blocks waiting for a writer.
3. A recorded line whose WAV holds a NaN sample or claims 2^31-1 Hz is
   invalid input at `validate` (exit 2) naming the param and the sample,
   not a late ffmpeg failure."""
import base64, glob, json, os, shutil, struct, subprocess, sys

runner, repo, work, shared = [os.path.abspath(a) for a in sys.argv[1:5]]
fails = []
TIMEOUT = int(os.environ.get("FG_TEST_TIMEOUT", "60"))


def check(cond, msg):
    if not cond:
        fails.append(msg)
        print("FAIL", msg, file=sys.stderr)
    return cond


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
cache = os.path.join(work, "cache")
env = dict(os.environ, FACEGRAPH_CACHE_DIR=cache)


def runner_cmd(*args):
    try:
        return subprocess.run([runner, *args], capture_output=True, text=True, timeout=TIMEOUT, env=env)
    except subprocess.TimeoutExpired:
        return None


def expect_refusal(what, args, *needles, code=2):
    r = runner_cmd(*args)
    if not check(r is not None, "%s: still running after %d s" % (what, TIMEOUT)):
        return
    check(r.returncode == code, "%s: exit %d, expected %d: %s" % (what, r.returncode, code, r.stderr.strip()))
    for n in needles:
        check(n in r.stderr, "%s: message lacks %r: %s" % (what, n, r.stderr.strip()))


mp_dir = os.path.join(shared, "assets", "mediapipe-canonical-face")
binding = os.path.join(repo, "graphs", "mediapipe", "canonical_face_model.binding.json")


def graph(head_file, bind_file, name="g.json"):
    g = {"facegraph": 1, "nodes": {
        "head": {"type": "fg.head.gltf/1", "params": {"file": head_file, "binding": bind_file}},
        "p": {"type": "fg.probe/1", "inputs": {"in": "head.mesh"}, "params": {"path": "mesh"}}}}
    path = os.path.join(work, name)
    json.dump(g, open(path, "w"))
    return path


def gltf(path, nodes, roots, buffer_uri=None):
    tri = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    uri = buffer_uri or "data:application/octet-stream;base64," + base64.b64encode(tri).decode()
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": roots}], "nodes": nodes,
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "buffers": [{"byteLength": 36, "uri": uri}], "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]}
    json.dump(doc, open(path, "w"), separators=(",", ":"))
    return path


# ---- 1. shared children --------------------------------------------------
nodes = [{"children": [i + 1, i + 1]} for i in range(40)] + [{}, {"mesh": 0}]
shared_gltf = gltf(os.path.join(work, "shared.gltf"), nodes, [0, 41])
g = graph(shared_gltf, binding)
for cmd in ("validate", "run"):
    extra = ["--out", os.path.join(work, "out")] if cmd == "run" else []
    expect_refusal("shared children (%s)" % cmd, [cmd, g, *extra], "head.params.file", "shared.gltf",
                   "nodes[1] is a child of both nodes[0] and nodes[0]")

# ---- 1b. a buffer uri that climbs out of the glTF's folder ------------------
tri = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
secret_dir = os.path.join(work, "secret")
os.makedirs(secret_dir)
open(os.path.join(secret_dir, "s.bin"), "wb").write(tri)
heads = os.path.join(work, "heads")
os.makedirs(heads)
open(os.path.join(heads, "own.bin"), "wb").write(tri)
os.symlink(os.path.join(secret_dir, "s.bin"), os.path.join(heads, "link.bin"))
for what, uri in (("a ../ uri", "../secret/s.bin"), ("a %2e%2e uri", "%2e%2e/secret/s.bin"),
                  ("a link out", "link.bin")):
    g = graph(gltf(os.path.join(heads, "escape.gltf"), [{"mesh": 0}], [0], uri), binding)
    expect_refusal("glTF buffer by %s" % what, ["validate", g], "head.params.file", "buffers[0]",
                   "outside the glTF file's folder")
g = graph(gltf(os.path.join(heads, "own.gltf"), [{"mesh": 0}], [0], "own.bin"), binding)
r = runner_cmd("validate", g)
check(r is not None and "outside the glTF file's folder" not in r.stderr,
      "a buffer beside the glTF is read: %s" % (r and r.stderr.strip()))

# ---- 2. FIFOs --------------------------------------------------------------
fifo = os.path.join(work, "fifo")
os.mkfifo(fifo)
head = os.path.join(mp_dir, "canonical_face_model.glb")
out = os.path.join(work, "out")
expect_refusal("FIFO as the head file", ["validate", graph(fifo, binding)], "head.params.file", "not a regular file")
expect_refusal("FIFO as the binding", ["validate", graph(head, fifo)], "head.params.binding", "not a regular file")
os.symlink(fifo, os.path.join(work, "buf.bin"))
g = graph(gltf(os.path.join(work, "fifo_buffer.gltf"), [{"mesh": 0}], [0], "buf.bin"), binding)
expect_refusal("FIFO as a glTF buffer", ["validate", g], "buffers[0]", "not a regular file")
expect_refusal("FIFO as the graph", ["validate", fifo], "not a regular file")

# The caches: a FIFO in place of an entry is a miss (the run succeeds).
g = graph(head, binding)
r = runner_cmd("run", g, "--out", out)
check(r is not None and r.returncode == 0, "a good run: %s" % (r and r.stderr))
speech = os.path.join(work, "speech.json")
json.dump({"facegraph": 1, "nodes": {"s": {"type": "fg.tts.espeak/1", "params": {"text": "hi", "voice": "en"}}}},
          open(speech, "w"))
r = runner_cmd("validate", speech)
check(r is not None and r.returncode == 0, "validate an espeak graph: %s" % (r and r.stderr))
entries = glob.glob(os.path.join(cache, "**", "*.fgn"), recursive=True)
index = os.path.join(cache, "plugin-index-2.json")
voices = glob.glob(os.path.join(cache, "**", "espeak-voices-*.txt"), recursive=True)
check(entries and os.path.exists(index) and voices, "no cache entries, plugin index or voice list in %s" % cache)
for p in entries + [index] + voices:
    os.unlink(p)
    os.mkfifo(p)
r = runner_cmd("run", g, "--out", out)
check(r is not None, "run with FIFOs in the cache: still running after %d s" % TIMEOUT)
check(r is None or r.returncode == 0, "run with FIFOs in the cache: exit %s: %s" % (r and r.returncode, r and r.stderr))
r = runner_cmd("plugins")
check(r is not None and r.returncode == 0, "plugins with a FIFO index: %s" % (r and r.returncode))
for p in voices:
    if os.path.lexists(p):
        os.unlink(p)
    os.mkfifo(p)
r = runner_cmd("validate", speech)
check(r is not None and r.returncode == 0, "validate with a FIFO voice list: %s" % (r and r.stderr))

# ---- 3. bad audio -----------------------------------------------------------
def wav(tag, rate, bits, data):
    fmt = struct.pack("<HHIIHH", tag, 1, rate, (rate * bits // 8) & 0xffffffff, bits // 8, bits)
    body = b"WAVEfmt " + struct.pack("<I", 16) + fmt + b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


cues = os.path.join(work, "line.json")
json.dump({"phonemes": [{"symbol": "a", "start": 0, "end": 0.001}]}, open(cues, "w"))
for name, data, needle in (
        ("nan.wav", wav(3, 16000, 32, struct.pack("<4f", 0.1, float("nan"), 0, 0) * 100), "sample 1 (channel 1) is nan"),
        ("rate.wav", wav(1, 2147483647, 16, b"\0\0" * 400), "sample rate 2147483647 Hz is outside 8000..192000 Hz")):
    audio = os.path.join(work, name)
    open(audio, "wb").write(data)
    g = os.path.join(work, "line_%s.json" % name)
    json.dump({"facegraph": 1, "nodes": {"line": {"type": "fg.speech.recorded/1",
                                                   "params": {"audio": audio, "alignment": cues}}}}, open(g, "w"))
    expect_refusal("recorded line %s" % name, ["validate", g], "line.params.audio", needle)

if fails:
    print("%d check(s) failed" % len(fails), file=sys.stderr)
    sys.exit(1)
print("hostile: all checks passed")
