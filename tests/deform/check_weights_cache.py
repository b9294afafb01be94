#!/usr/bin/env python3
"""The deformer's weights and deformed shapes are kept on disk between runs.

usage: check_weights_cache.py RUNNER WORKDIR

A speech-only graph with the node cache off (so the deformer runs in each
process), its motion probed: the first run writes
$FACEGRAPH_CACHE_DIR/deform-weights/<key>.bin; a second process reads it
and gives a byte-identical motion; a damaged or truncated file is ignored
(the weights are rebuilt, the motion is the same, the file is replaced); a
changed deformer param gets a file of its own.  The same for the deformed
shapes in deform-shapes/<key>.bin, which another line reuses: a shapes
file with a NaN is refused too."""
import glob, json, os, shutil, struct, subprocess, sys

runner, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
cache = os.path.join(work, "cache")
env = dict(os.environ, FACEGRAPH_CACHE_DIR=cache)
graph = {"facegraph": 1, "nodes": {
    "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Bob met Pam."}},
    "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}},
    "head": {"type": "fg.head.default/1"},
    "deform": {"type": "fg.face.deformer/1", "inputs": {"mesh": "head.mesh", "speech": "lips.motion"}},
    "probe": {"type": "fg.probe/1", "inputs": {"in": "deform.motion"}, "params": {"path": "motion"}}}}
gpath = os.path.join(work, "g.json")
json.dump(graph, open(gpath, "w"))


def run(name, *extra):
    out = os.path.join(work, name)
    p = subprocess.run([runner, "run", gpath, "--out", out, "--quiet", "--no-cache", *extra], env=env,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return b"".join(open(f, "rb").read() for f in sorted(glob.glob(os.path.join(out, "motion*"))))


def files(kind="weights"):
    return sorted(glob.glob(os.path.join(cache, "deform-" + kind, "*.bin")))


first = run("first")
assert len(files()) == 1, files()
(path,) = files()
size = os.path.getsize(path)
assert run("second") == first, "the motion from cached weights differs"
for damage in (b"garbage", open(path, "rb").read()[:size // 2]):
    open(path, "wb").write(damage)
    assert run("damaged") == first, "a damaged weights file changed the motion"
    assert os.path.getsize(path) == size, "the damaged file was not replaced"
assert len(files("shapes")) == 1, files("shapes")
(shapes,) = files("shapes")
shapes_size = os.path.getsize(shapes)
other = run("other", "--set", "speech.text=Tom saw Kim.")
assert other != first and files("shapes") == [shapes], "another line did not reuse the shapes"
HEADER = 48  # magic, key, V, J, coefficient and region counts
nan = bytearray(open(shapes, "rb").read())
nan[HEADER + 4 * 1000:HEADER + 4 * 1001] = struct.pack("<f", float("nan"))
for damage in (b"garbage", bytes(nan[:shapes_size // 2]), bytes(nan)):
    open(shapes, "wb").write(damage)
    assert run("damaged_shapes") == first, "a damaged shapes file changed the motion"
    assert os.path.getsize(shapes) == shapes_size, "the damaged shapes file was not replaced"
    assert open(shapes, "rb").read() != damage, "the damaged shapes file was kept"
run("radius", "--set", "deform.radius=30")
assert len(files()) == 2, files()
assert len(files("shapes")) == 2, files("shapes")
print(f"weights file {os.path.basename(path)} ({size} bytes) and shapes file ({shapes_size} bytes): reused "
      f"(the shapes by another line too), damaged copies ignored and replaced, other params get their own")
