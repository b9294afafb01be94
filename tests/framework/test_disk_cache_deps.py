#!/usr/bin/env python3
"""The disk cache and the files a node reads that no PATH param names
(host->depends_on_file): unchanged, the node comes from the cache; rewritten,
touched, removed or created, it reruns, and so does what follows it.  And
fg.head.gltf/1 names a .gltf's external buffer and image that way; fg.tts.espeak/1
its dictionaries and, through host->depends_on_env, $ESPEAK_DATA_PATH."""
import glob, json, os, re, shutil, struct, subprocess, time
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}
CACHE = os.path.join(o.work, "node-cache")
ROW = re.compile(r"^(\S+)\s+\S+\s+(ran|cached \(disk\)|cached \(memory\)|FAILED|-)\s+[\d.]+\s")
DISK = "cached (disk)"


def settle(*paths):
    """Wait until the files are older than the runtime's settle time (2 s)."""
    while True:
        newest = max(max(os.stat(p).st_mtime, os.stat(p).st_ctime) for p in paths if os.path.exists(p))
        if newest + 2.2 < time.time():
            return
        time.sleep(0.2)


def run_report(graph, out, expect=0):
    p = run(o, "run", graph, "--out", out, "--report", "--cache-dir", CACHE, env=env)
    check(p.returncode == expect if expect is not None else p.returncode != 0, f"run {out}: exit {p.returncode}", p)
    rows = {}
    for line in p.stdout.splitlines()[1:]:
        m = ROW.match(line)
        if m:
            rows[m.group(1)] = m.group(2)
    return p, rows


def dump(out, name):
    return open(os.path.join(o.work, out, name + ".npy"), "rb").read()


# 1. test.reader reads the file its STRING param names and tells the host.
data = os.path.join(o.work, "lib.dat")
with open(data, "w") as f:
    f.write("abc")
g = write_graph(o, "reader.json", {"facegraph": 1, "nodes": {
    "read": {"type": "test.reader", "params": {"data": "lib.dat"}},
    "scale": {"type": "test.scale", "inputs": {"in": "read.out"}, "params": {"factor": 2}},
    "dump": {"type": "fg.probe", "inputs": {"in": "scale.out"}, "params": {"path": "scaled"}}}})
RAN = {"read": "ran", "scale": "ran", "dump": "ran"}
CACHED = {"read": DISK, "scale": DISK, "dump": "ran"}
p, rows = run_report(g, "r1")
check(rows == RAN, f"first run: {rows}", p)
p, rows = run_report(g, "r1")
check(rows == RAN, f"a file just written: its reader's outputs are not kept on disk yet: {rows}", p)
settle(data)
p, rows = run_report(g, "r1")
check(rows == RAN, f"settled: computed and kept: {rows}", p)
first = dump("r1", "scaled")
p, rows = run_report(g, "r2")
check(rows == CACHED and dump("r2", "scaled") == first, f"unchanged file: from disk: {rows}", p)

# Rewritten with other bytes of the same length: the reader and what
# follows rerun (the scale node's own key did not change: only the
# reader's outputs did), with the new content.
with open(data, "w") as f:
    f.write("xyz")
p, rows = run_report(g, "r3")
check(rows == RAN, f"file rewritten: the reader and its downstream rerun: {rows}", p)
check(dump("r3", "scaled") != first, "file rewritten: new outputs")
settle(data)
run_report(g, "r3")
p, rows = run_report(g, "r3")
check(rows == CACHED, f"rewritten file, settled: from disk again: {rows}", p)
# Touched only (same bytes), then removed, then created again.
os.utime(data, None)
settle(data)
p, rows = run_report(g, "r4")
check(rows == RAN, f"file touched: reruns: {rows}", p)
os.remove(data)
p, rows = run_report(g, "r5")
check(rows == RAN, f"file removed: reruns: {rows}", p)
p, rows = run_report(g, "r5")
check(rows == CACHED, f"file still missing: from disk: {rows}", p)
with open(data, "w") as f:
    f.write("xyz")
settle(data)
p, rows = run_report(g, "r6")
check(rows == RAN and dump("r6", "scaled") == dump("r3", "scaled"), f"file created again: reruns: {rows}", p)

# 2. A .gltf with an external .bin and an image: rewriting only the .bin
#    (or only the image) reruns the head node.
mp = os.environ.get("FG_MEDIAPIPE_DIR", "")
glb = os.path.join(mp, "canonical_face_model.glb")
binding = os.path.join(o.source, "graphs", "mediapipe", "canonical_face_model.binding.json")
if not os.path.exists(glb):
    print("note: no MediaPipe face (FG_MEDIAPIPE_DIR): glTF part not run")
else:
    raw = open(glb, "rb").read()
    chunks, at = {}, 12
    while at < len(raw):
        n, kind = struct.unpack_from("<I4s", raw, at)
        chunks[kind] = raw[at + 8:at + 8 + n]
        at += 8 + n
    doc = json.loads(chunks[b"JSON"])
    check(len(doc["buffers"]) == 1 and "uri" not in doc["buffers"][0], "the .glb holds its buffer")
    doc["buffers"][0]["uri"] = "face%20data.bin"
    doc["images"] = [{"uri": "skin.png"}]
    gdir = os.path.join(o.work, "head")
    os.makedirs(gdir)
    gltf, bin_, png = (os.path.join(gdir, n) for n in ("face.gltf", "face data.bin", "skin.png"))
    json.dump(doc, open(gltf, "w"))
    open(bin_, "wb").write(chunks[b"BIN\0"][:doc["buffers"][0]["byteLength"]])
    open(png, "wb").write(b"not decoded")
    settle(gltf, bin_, png)
    gh = write_graph(o, "head.json", {"facegraph": 1, "nodes": {
        "head": {"type": "fg.head.gltf", "params": {"file": gltf, "binding": binding}},
        "dump": {"type": "fg.probe", "inputs": {"in": "head.mesh"}, "params": {"path": "mesh"}}}})
    p, rows = run_report(gh, "h1")
    check(rows == {"head": "ran", "dump": "ran"}, f"glTF head, first run: {rows}", p)
    p, rows = run_report(gh, "h2")
    check(rows == {"head": DISK, "dump": "ran"}, f"glTF head, second run: {rows}", p)
    check(dump("h1", "mesh.positions") == dump("h2", "mesh.positions"), "glTF head from disk: same mesh")
    for name, path in (("external .bin", bin_), ("image", png)):
        same = open(path, "rb").read()
        open(path, "wb").write(same)  # the same bytes, written again
        settle(path)
        p, rows = run_report(gh, "h3")
        check(rows == {"head": "ran", "dump": "ran"}, f"only the {name} rewritten: the head reruns: {rows}", p)
        p, rows = run_report(gh, "h3")
        check(rows == {"head": DISK, "dump": "ran"}, f"the {name} unchanged since: {rows}", p)
    os.remove(bin_)
    p, rows = run_report(gh, "h4", expect=None)
    check("face data.bin" in p.stderr, "the .bin removed: the head fails naming it, not served from disk", p)

# 3. espeak-ng reads files and environment no param names: its dictionaries
#    (<lang>_dict) and the data directory $ESPEAK_DATA_PATH picks.  A private
#    copy of its data with en_dict replaced (by de_dict: other phonemes).
ver = subprocess.run(["espeak-ng", "--version"], capture_output=True, text=True) if shutil.which("espeak-ng") else None
real = ver.stdout.split("Data at:")[-1].strip() if ver and "Data at:" in ver.stdout else ""
if not os.path.isdir(real):
    print("note: no espeak-ng data directory: espeak part not run")
else:
    data_a, data_b = os.path.join(o.work, "espeak-a"), os.path.join(o.work, "espeak-b")
    shutil.copytree(real, data_a, symlinks=True)
    shutil.copytree(real, data_b, symlinks=True)
    shutil.copyfile(os.path.join(real, "de_dict"), os.path.join(data_b, "en_dict"))
    ge = write_graph(o, "espeak.json", {"facegraph": 1, "nodes": {
        "tts": {"type": "fg.tts.espeak", "params": {"text": "Hello world, this is a test.", "voice": "en-us"}},
        "dump": {"type": "fg.probe", "inputs": {"in": "tts.phonemes"}, "params": {"path": "ph"}}}})
    SPOKE = {"tts": "ran", "dump": "ran"}
    FROM_DISK = {"tts": DISK, "dump": "ran"}

    def speak(out, data):
        env["ESPEAK_DATA_PATH"] = data
        p, rows = run_report(ge, out)
        return p, rows, open(os.path.join(o.work, out, "ph.json")).read()

    settle(*(os.path.join(d, n) for d in (data_a, data_b) for n in ("en_dict", "phontab", "voices")))
    p, rows, first = speak("e1", data_a)
    check(rows == SPOKE, f"espeak, first run: {rows}", p)
    p, rows, again = speak("e2", data_a)
    check(rows == FROM_DISK and again == first, f"espeak, same data: from disk: {rows}", p)
    p, rows, other = speak("e3", data_b)
    check(rows == SPOKE, f"$ESPEAK_DATA_PATH names another data directory: espeak reruns: {rows}", p)
    check(other != first, "another data directory (another en_dict): other phonemes")
    shutil.copyfile(os.path.join(real, "de_dict"), os.path.join(data_a, "en_dict"))
    settle(os.path.join(data_a, "en_dict"))
    p, rows, changed = speak("e4", data_a)
    check(rows == SPOKE, f"en_dict changed: espeak reruns: {rows}", p)
    check(changed != first and changed == other, "en_dict changed: the new dictionary's phonemes")
    p, rows, _ = speak("e5", data_a)
    check(rows == FROM_DISK, f"en_dict unchanged since: from disk: {rows}", p)
    del env["ESPEAK_DATA_PATH"]
done()
