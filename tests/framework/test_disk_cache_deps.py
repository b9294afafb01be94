#!/usr/bin/env python3
"""The disk cache and the files a node reads that no PATH param names
(host->depends_on_file): unchanged, the node comes from the cache; rewritten,
touched, removed or created, it reruns, and so does what follows it.  And
fg.head.gltf/1 names a .gltf's external buffer and image that way."""
import glob, json, os, re, struct, time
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
done()
