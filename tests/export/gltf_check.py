#!/usr/bin/env python3
"""Read a .glb/.gltf back (stdlib only) and check that its morph-target
animation, evaluated at frame k (time k/fps, LINEAR interpolation as a viewer
does), gives our own vertex positions at frame k within 1e-4 of the mesh's
size (its bounding box's longest side); that every weight (animated and rest) lies in [0, 1], the
range DCCs and engines clamp to; that every target has NORMAL deltas; and
that the file is in its smallest form (check_compact).
Usage: gltf_check.py FILE.glb|FILE.gltf EXPECT.json"""
import base64, json, math, os, struct, sys, urllib.parse
from array import array

COMP = {5126: ("f", 4), 5125: ("I", 4), 5123: ("H", 2), 5121: ("B", 1)}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def load(path):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        magic, version, length = struct.unpack_from("<4sII", data, 0)
        assert version == 2 and length == len(data), "bad GLB header"
        jlen, jtype = struct.unpack_from("<I4s", data, 12)
        assert jtype == b"JSON"
        doc = json.loads(data[20:20 + jlen])
        off = 20 + jlen
        blen, btype = struct.unpack_from("<I4s", data, off)
        assert btype == b"BIN\0"
        bins = [data[off + 8:off + 8 + blen]]
    else:
        doc = json.loads(data)
        bins = []
        for b in doc["buffers"]:
            uri = b["uri"]
            if uri.startswith("data:"):
                bins.append(base64.b64decode(uri.split(",", 1)[1]))
            else:  # a file beside it (a shared rig)
                here = os.path.dirname(os.path.abspath(path))
                bins.append(open(os.path.join(here, urllib.parse.unquote(uri)), "rb").read())
            assert len(bins[-1]) == b["byteLength"], f"buffer {uri[:40]}: wrong length"
    return doc, bins


def view_array(doc, bins, view, offset, code, size, n):
    v = doc["bufferViews"][view]
    start = v.get("byteOffset", 0) + offset
    assert start + n * size <= v.get("byteOffset", 0) + v["byteLength"], "accessor overruns view"
    out = array(code)
    out.frombytes(bins[v["buffer"]][start:start + n * size])
    if sys.byteorder != "little":
        out.byteswap()
    return out


def accessor(doc, bins, i):
    """An accessor's values, flat; sparse ones applied to their base (zeros
    without a bufferView)."""
    a = doc["accessors"][i]
    code, size = COMP[a["componentType"]]
    comps = NCOMP[a["type"]]
    n = a["count"] * comps
    if "bufferView" in a:
        v = doc["bufferViews"][a["bufferView"]]
        assert "byteStride" not in v or v["byteStride"] == size * comps
        out = view_array(doc, bins, a["bufferView"], a.get("byteOffset", 0), code, size, n)
    else:
        out = array(code, bytes(n * size))
    sp = a.get("sparse")
    if sp:
        ic, isz = COMP[sp["indices"]["componentType"]]
        idx = view_array(doc, bins, sp["indices"]["bufferView"], sp["indices"].get("byteOffset", 0), ic, isz,
                         sp["count"])
        val = view_array(doc, bins, sp["values"]["bufferView"], sp["values"].get("byteOffset", 0), code, size,
                         sp["count"] * comps)
        assert list(idx) == sorted(set(idx)), "sparse indices must increase"
        for k, vi in enumerate(idx):
            out[vi * comps:(vi + 1) * comps] = val[k * comps:(k + 1) * comps]
    return a, out


def check_unit_weights(w):
    lo, hi = min(w), max(w)
    assert 0 <= lo and hi <= 1, f"morph weights run from {lo} to {hi}, outside [0, 1]"


def vertex_normals(pos, idx):
    """Area-weighted unit vertex normals (+z where none), as the exporter."""
    acc = [0.0] * len(pos)
    for t in range(0, len(idx), 3):
        a, b, c = (idx[t + k] for k in range(3))
        u = [pos[3 * b + i] - pos[3 * a + i] for i in range(3)]
        v = [pos[3 * c + i] - pos[3 * a + i] for i in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        for k in (a, b, c):
            for i in range(3):
                acc[3 * k + i] += n[i]
    out = []
    for k in range(0, len(acc), 3):
        l = math.sqrt(sum(x * x for x in acc[k:k + 3]))
        out += [x / l for x in acc[k:k + 3]] if l > 1e-20 else [0.0, 0.0, 1.0]
    return out


def check_normal_deltas(doc, bins, prim, base, targets, limit=None):
    """At weight 1, rest normal + delta is the normal of rest + target
    (for the first `limit` targets, or all)."""
    if "NORMAL" not in prim["attributes"]:
        return 0.0
    _, idx = accessor(doc, bins, prim["indices"])
    rest = vertex_normals(base, idx)
    worst = 0.0
    for t, d in list(zip(prim["targets"], targets))[:limit]:
        _, nd = accessor(doc, bins, t["NORMAL"])
        moved = vertex_normals([b + x for b, x in zip(base, d)], idx)
        worst = max(worst, max(abs(r + n - m) for r, n, m in zip(rest, nd, moved)))
    assert worst < 1e-4, f"normal deltas off by {worst}"
    return worst


def smallest_type(largest, restart=False):
    """The smallest index type that holds `largest`; primitive indices
    (restart) are unsigned short or int, each type's largest value reserved."""
    if not restart and largest <= 0xff:
        return 5121
    return 5123 if largest < 0xffff + (0 if restart else 1) else 5125


def check_compact(doc, bins, prim):
    """The file is in its smallest exact form: indices in the smallest type,
    no two sparse index lists with the same vertices, and no target that is
    zero everywhere stored as data."""
    acc = doc["accessors"]
    V = acc[prim["attributes"]["POSITION"]]["count"]
    ia = acc[prim["indices"]]
    assert ia["componentType"] == smallest_type(V - 1, restart=True), "triangle indices not in the smallest type"
    lists = {}
    for t in prim["targets"]:
        for key in ("POSITION", "NORMAL"):
            a, values = accessor(doc, bins, t[key])
            sp = a.get("sparse")
            if not sp:
                assert "bufferView" not in a or any(values), f"a {key} target of zeros stored as data"
                continue
            ic, isz = COMP[sp["indices"]["componentType"]]
            idx = tuple(view_array(doc, bins, sp["indices"]["bufferView"], 0, ic, isz, sp["count"]))
            assert sp["indices"]["componentType"] == smallest_type(idx[-1]), "sparse indices not in the smallest type"
            view = sp["indices"]["bufferView"]
            assert lists.setdefault(idx, view) == view, "two sparse index views list the same vertices"


def main():
    doc, bins = load(sys.argv[1])
    want = json.load(open(sys.argv[2]))
    mesh = doc["meshes"][0]
    prim = mesh["primitives"][0]
    pa, base = accessor(doc, bins, prim["attributes"]["POSITION"])
    assert "min" in pa and "max" in pa, "POSITION needs min/max"
    targets = []
    for t in prim["targets"]:
        assert "NORMAL" in t, "a morph target without NORMAL deltas"
        assert accessor(doc, bins, t["NORMAL"])[0]["count"] == pa["count"]
        ta, d = accessor(doc, bins, t["POSITION"])
        assert "min" in ta and "max" in ta, "target POSITION needs min/max"
        assert ta["count"] == pa["count"]
        targets.append(d)
    J = len(targets)
    check_compact(doc, bins, prim)
    nworst = check_normal_deltas(doc, bins, prim, base, targets)
    assert mesh["extras"]["targetNames"] == want["targets"], mesh["extras"]["targetNames"]
    assert len(mesh["weights"]) == J
    anim = doc["animations"][0]
    ch = anim["channels"][0]
    assert ch["target"]["path"] == "weights" and ch["target"]["node"] == 0
    assert doc["nodes"][0]["mesh"] == 0
    smp = anim["samplers"][ch["sampler"]]
    assert smp.get("interpolation", "LINEAR") == "LINEAR"
    _, times = accessor(doc, bins, smp["input"])
    _, w = accessor(doc, bins, smp["output"])
    assert len(times) == want["frames"] and len(w) == want["frames"] * J
    check_unit_weights(list(w) + mesh["weights"])

    def weights_at(t):  # glTF LINEAR sampling, held outside the keys
        if t <= times[0]:
            return w[0:J]
        if t >= times[-1]:
            return w[(len(times) - 1) * J:len(times) * J]
        lo, hi = 0, len(times) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if times[mid] <= t:
                lo = mid
            else:
                hi = mid
        u = (t - times[lo]) / (times[hi] - times[lo])
        return [(1 - u) * w[lo * J + j] + u * w[hi * J + j] for j in range(J)]

    # The exporter leaves out displacements too small to show, within 1e-4
    # of the mesh's size (its bounding box's longest side) at any time.
    size = max(max(base[c::3]) - min(base[c::3]) for c in range(3))
    worst = 0.0
    for k, exp in want["positions"].items():
        k = int(k)
        t = struct.unpack("f", struct.pack("f", k / want["fps"]))[0]
        assert times[k] == t, f"key {k} at {times[k]}, expected {t}"
        wk = weights_at(t)
        for d in range(len(base)):
            x = base[d] + sum(wk[j] * targets[j][d] for j in range(J))
            worst = max(worst, abs(x - exp[d]))
    rel = worst / size
    print(f"{sys.argv[1]}: {J} targets, {len(times)} keys, {len(want['positions'])} frames "
          f"checked, max |error| {worst:.3g} = {rel:.3g} of the mesh's size; normal deltas within "
          f"{nworst:.2g}")
    assert rel <= 1e-4, "animation does not reproduce our frames"


if __name__ == "__main__":
    main()
