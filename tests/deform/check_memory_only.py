#!/usr/bin/env python3
"""The deformer's motion and the viseme spline's curves stay out of the
node cache on disk.

usage: check_memory_only.py RUNNER WORKDIR

The deformer's weights are cached apart, so the motion (megabytes per
line) is quicker to compute again than to write and read back, and so are
a line's few curves from its phonemes: both nodes ask the host to keep
their outputs in memory only.  Two processes run the same graph with a
node cache: the second takes speech, head and the curve after the
deformer from disk (the curve's key, built from the deformer's, is the
same in both), runs the spline and the deformer again, and probes the same
motion; no entry on disk holds their outputs."""
import glob, json, os, re, shutil, struct, subprocess, sys

runner, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
nodes_dir = os.path.join(work, "nodes")
env = dict(os.environ, FACEGRAPH_CACHE_DIR=os.path.join(work, "cache"))
graph = {"facegraph": 1, "nodes": {
    "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Bob met Pam."}},
    "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}},
    "head": {"type": "fg.head.default/1"},
    "deform": {"type": "fg.face.deformer/1", "inputs": {"mesh": "head.mesh", "speech": "lips.motion"}},
    "curve": {"type": "fg.intensity.curve/1", "inputs": {"motion": "deform.motion"},
              "params": {"curve": {"generator": "constant", "value": 0.5}}},
    "probe": {"type": "fg.probe/1", "inputs": {"in": "curve.motion"}, "params": {"path": "motion"}}}}
gpath = os.path.join(work, "g.json")
json.dump(graph, open(gpath, "w"))
ROW = re.compile(r"^(\S+)\s+\S+\s+(ran|cached \(disk\)|cached \(memory\)|FAILED|-)\s+[\d.]+\s")


def run(name):
    out = os.path.join(work, name)
    p = subprocess.run([runner, "run", gpath, "--out", out, "--report", "--cache-dir", nodes_dir], env=env,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = {m.group(1): m.group(2) for m in map(ROW.match, p.stdout.splitlines()) if m}
    motion = b"".join(open(f, "rb").read() for f in sorted(glob.glob(os.path.join(out, "motion*"))))
    return rows, motion


def stored_types():
    """The node type of every entry: "FGNC", u32 format, u64 key, then the type (u64 length + 1, bytes)."""
    types = []
    for f in glob.glob(os.path.join(nodes_dir, "*.fgn")):
        head = open(f, "rb").read(4096)
        (n,) = struct.unpack_from("<Q", head, 16)
        types.append(head[24:24 + n - 1].decode())
    return sorted(types)


first_rows, first = run("first")
assert first_rows["deform"] == "ran", first_rows
assert first, "no motion probed"
types = stored_types()
assert "fg.face.deformer/1" not in types, f"the deformer's motion was written to disk: {types}"
assert "fg.viseme.spline/1" not in types, f"the spline's curves were written to disk: {types}"
assert "fg.intensity.curve/1" in types and "fg.head.default/1" in types, types
rows, second = run("second")
want = {"speech": "cached (disk)", "lips": "ran", "head": "cached (disk)", "deform": "ran",
        "curve": "cached (disk)", "probe": "ran"}
assert rows == want, f"second run: {rows}"
assert second == first, "the second process probed another motion"
print(f"deformer and spline kept in memory only; stored: {', '.join(types)}; the curve after them comes from disk")
