#!/usr/bin/env python3
"""fg.probe writes NumPy .npy v1.0 files numpy itself would read, and JSON."""
import ast, json, os, struct
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}


def read_npy(path):
    b = open(path, "rb").read()
    check(b[:6] == b"\x93NUMPY" and b[6:8] == b"\x01\x00", f"{path}: magic and version 1.0")
    hlen = struct.unpack("<H", b[8:10])[0]
    check((10 + hlen) % 64 == 0, f"{path}: data aligned to 64 bytes")
    header = b[10:10 + hlen].decode("latin1")
    check(header.endswith("\n"), f"{path}: header ends in a newline")
    h = ast.literal_eval(header)
    check(set(h) == {"descr", "fortran_order", "shape"} and h["fortran_order"] is False, f"{path}: header keys")
    n = 1
    for s in h["shape"]:
        n *= s
    code = {"<f4": "f", "<u4": "I", "<i4": "i", "|u1": "B"}[h["descr"]]
    size = struct.calcsize(code)
    data = b[10 + hlen:]
    check(len(data) == n * size, f"{path}: {len(data)} data bytes for shape {h['shape']}")
    return h, list(struct.unpack("<%d%s" % (n, code), data))


g = write_graph(o, "probe.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source", "params": {"frames": 3, "channels": 2, "value": 0.25}},
    "ph": {"type": "test.phones"},
    "t": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "probe/track"}},
    "m": {"type": "fg.probe", "inputs": {"in": "ph.motion"}, "params": {"path": "probe/motion"}},
    "p": {"type": "fg.probe", "inputs": {"in": "ph.phonemes"}, "params": {"path": "probe/phonemes"}}}})
p = run(o, "run", g, "--out", "out", "--quiet", env=env)
check(p.returncode == 0, "probe graph runs", p)
d = os.path.join(o.work, "out", "probe")
check(sorted(os.listdir(d)) == ["motion.json", "motion.shapes.npy", "motion.weights.npy", "phonemes.json",
                                "track.json", "track.npy"], f"files: {sorted(os.listdir(d))}")

h, v = read_npy(os.path.join(d, "track.npy"))
check(h["descr"] == "<f4" and h["shape"] == (3, 2), f"track header {h}")
check(v == [0.25, 0.25, 1.25, 1.25, 2.25, 2.25], f"track values {v}")
meta = json.load(open(os.path.join(d, "track.json")))
check(meta["type"] == "fg.track/1" and meta["fps"] == 100 and meta["frames"] == 3 and meta["channels"] == 2,
      f"track json {meta}")
check(meta["arrays"] == {"data": "track.npy"}, "track json names its array file")

h, v = read_npy(os.path.join(d, "motion.shapes.npy"))
check(h["shape"] == (2, 6) and v == [float(i) for i in range(12)], f"shapes {h} {v}")
h, v = read_npy(os.path.join(d, "motion.weights.npy"))
check(h["shape"] == (3, 2) and v == [0.25 * i for i in range(6)], f"weights {h} {v}")
meta = json.load(open(os.path.join(d, "motion.json")))
check(meta["space"] == "markers" and meta["dim"] == 6 and meta["shape_count"] == 2 and meta["frames"] == 3,
      f"motion json {meta}")

ph = json.load(open(os.path.join(d, "phonemes.json")))
check(ph["type"] == "fg.phonemes/1" and ph["duration"] == 0.4 and ph["text"] == "Hi", f"phonemes json {ph}")
check([x["symbol"] for x in ph["phonemes"]] == ["", "h", "aɪ", ""], "phoneme symbols (UTF-8 kept)")
check([x["class"] for x in ph["phonemes"]] == ["pause", "h", "diphthong", "pause"], "phoneme classes")
check(ph["phonemes"][2]["start"] == 0.2 and ph["phonemes"][2]["end"] == 0.30000000000000004 or
      abs(ph["phonemes"][2]["end"] - 0.3) < 1e-12, "phoneme times")
check([x["word"] for x in ph["phonemes"]] == [-1, 0, 0, -1], "word indices")

# Empty arrays still make valid files: a 0-frame track is shape (0, 2).
g = write_graph(o, "empty.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source", "params": {"frames": 0}},
    "t": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "empty"}}}})
p = run(o, "run", g, "--out", "out", "--quiet", env=env)
h, v = read_npy(os.path.join(o.work, "out", "empty.npy"))
check(p.returncode == 0 and h["shape"] == (0, 2) and v == [], f"empty track {h}")
done()
