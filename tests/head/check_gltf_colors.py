#!/usr/bin/env python3
"""A character's own vertex colours through fg.head.gltf/1 and back out.

The ICT FaceKit character carries COLOR_0 (normalized unsigned bytes,
VEC4).  A graph reads it with fg.head.gltf/1 and writes it with
fg.export.gltf/1: the export's COLOR_0 must be the character's RGB, vertex
for vertex (within the 1/255 steps' float rounding), not the skin and lip
palette a head without colours gets.  The MediaPipe face, which has no
COLOR_0, still gets that palette.

Usage: check_gltf_colors.py RUNNER REPO OUT_DIR SHARED_DIR"""
import json, os, struct, subprocess, sys

runner, repo, out, shared = sys.argv[1:5]
failures = []


def check(cond, msg):
    print(("ok   " if cond else "FAIL ") + msg)
    if not cond:
        failures.append(msg)


def read_glb(path):
    data = open(path, "rb").read()
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    off = 20 + jlen
    blen = struct.unpack_from("<I", data, off)[0]
    return doc, data[off + 8:off + 8 + blen]


def colours(doc, bin_):
    """COLOR_0 of the first mesh's first primitive as RGB floats, or None."""
    prim = doc["meshes"][0]["primitives"][0]
    if "COLOR_0" not in prim["attributes"]:
        return None
    a = doc["accessors"][prim["attributes"]["COLOR_0"]]
    v = doc["bufferViews"][a["bufferView"]]
    nc = {"VEC3": 3, "VEC4": 4}[a["type"]]
    fmt, size, scale = {5126: ("f", 4, 1.0), 5121: ("B", 1, 255.0), 5123: ("H", 2, 65535.0)}[a["componentType"]]
    stride = v.get("byteStride", nc * size)
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    rgb = []
    for i in range(a["count"]):
        px = struct.unpack_from("<3" + fmt, bin_, start + i * stride)
        rgb.append([c / scale for c in px])
    return rgb


def export_head(name, head_file, binding):
    graph = {
        "facegraph": 1,
        "nodes": {
            "head": {"type": "fg.head.gltf/1", "params": {"file": head_file, "binding": binding}},
            "gltf": {"type": "fg.export.gltf/1", "inputs": {"mesh": "head.mesh"}, "params": {"out": name + ".glb"}},
        },
    }
    os.makedirs(out, exist_ok=True)
    gpath = os.path.join(out, name + ".json")
    with open(gpath, "w") as f:
        json.dump(graph, f)
    p = subprocess.run([runner, "run", gpath, "--out", out, "--no-cache", "--quiet"], capture_output=True, text=True)
    check(p.returncode == 0, "%s: the graph runs (%s)" % (name, p.stderr.strip()[-300:]))
    return os.path.join(out, name + ".glb")


ict = os.path.join(shared, "assets", "ict-facekit", "ict_face_arkit.glb")
src = colours(*read_glb(ict))
check(src is not None and len(src) > 0, "the ICT character has COLOR_0")
got_path = export_head("ict_colors", ict, os.path.join(repo, "graphs", "ict", "ict_face.binding.json"))
if os.path.exists(got_path):
    doc, bin_ = read_glb(got_path)
    got = colours(doc, bin_)
    check(got is not None, "the export has COLOR_0")
    if got is not None and src is not None:
        check(len(got) == len(src), "one colour per vertex (%d, the character has %d)" % (len(got), len(src)))
        worst = max(abs(a - b) for g, s in zip(got, src) for a, b in zip(g, s))
        check(worst < 1e-6, "the export's colours are the character's (worst difference %.2g)" % worst)
        distinct = len({tuple(round(c, 4) for c in g) for g in got})
        check(distinct > 2, "more than the two palette colours (%d distinct)" % distinct)

mp = os.path.join(shared, "assets", "mediapipe-canonical-face", "canonical_face_model.glb")
mp_path = export_head("mediapipe_colors", mp, os.path.join(repo, "graphs", "mediapipe",
                                                           "canonical_face_model.binding.json"))
if os.path.exists(mp_path):
    got = colours(*read_glb(mp_path))
    distinct = len({tuple(round(c, 4) for c in g) for g in got}) if got else 0
    check(got is not None and distinct <= 3, "a face without COLOR_0 gets the part palette (%d colours)" % distinct)

print("%d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
