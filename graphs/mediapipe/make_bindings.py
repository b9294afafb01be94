#!/usr/bin/env python3
"""Write the two MediaPipe binding files (stdlib only).

canonical_face_model.binding.json names vertices by index (the OBJ's order,
kept by canonical_face_model.glb).  The assimp conversion reorders vertices,
so canonical_face_model.assimp.binding.json names the same points by
position, read from the index-ordered .glb; fg.head.gltf/1 matches each to
the nearest vertex.  It also checks that consecutive contour vertices are
joined by mesh edges.

usage: make_bindings.py [ASSETS_DIR]   (default ../../../shared/assets/mediapipe-canonical-face)
"""
import json, os, struct, sys

# MediaPipe landmark indices (see the asset README for the feature points;
# contours follow MediaPipe's face-mesh lip and eye connection lists).
FEATURES = {
    "right_eye_outer": 33, "right_eye_inner": 133, "left_eye_inner": 362,
    "left_eye_outer": 263, "nose_tip": 4, "right_mouth_corner": 61,
    "left_mouth_corner": 291, "upper_lip_inner": 13, "lower_lip_inner": 14,
    "chin": 152, "forehead": 10,
}
UPPER_INNER_LIP = [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308]
LOWER_INNER_LIP = [78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308]
EYELIDS = [
    {"upper": [33, 246, 161, 160, 159, 158, 157, 173, 133],
     "lower": [33, 7, 163, 144, 145, 153, 154, 155, 133]},
    {"upper": [263, 466, 388, 387, 386, 385, 384, 398, 362],
     "lower": [263, 249, 390, 373, 374, 380, 381, 382, 362]},
]


def read_glb(path):
    b = open(path, "rb").read()
    n = struct.unpack_from("<I", b, 12)[0]
    j = json.loads(b[20:20 + n])
    binoff = 20 + n + 8
    def acc(i):
        a = j["accessors"][i]
        bv = j["bufferViews"][a["bufferView"]]
        off = binoff + bv.get("byteOffset", 0) + a.get("byteOffset", 0)
        comps = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[a["type"]]
        fmt = {5126: "f", 5125: "I", 5123: "H"}[a["componentType"]]
        vals = struct.unpack_from("<%d%s" % (a["count"] * comps, fmt), b, off)
        return [vals[k:k + comps] for k in range(0, len(vals), comps)]
    prim = j["meshes"][0]["primitives"][0]
    pos = acc(prim["attributes"]["POSITION"])
    idx = [v[0] for v in acc(prim["indices"])]
    return pos, idx


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    assets = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../../shared/assets/mediapipe-canonical-face")
    pos, idx = read_glb(os.path.join(assets, "canonical_face_model.glb"))
    edges = set()
    for t in range(0, len(idx), 3):
        for e in range(3):
            a, b = idx[t + e], idx[t + (e + 1) % 3]
            edges.add((min(a, b), max(a, b)))
    for name, c in [("upper_inner_lip", UPPER_INNER_LIP), ("lower_inner_lip", LOWER_INNER_LIP)] + \
            [("eyelid", l[k]) for l in EYELIDS for k in ("upper", "lower")]:
        for a, b in zip(c, c[1:]):
            if (min(a, b), max(a, b)) not in edges:
                sys.exit("%s: %d-%d is not a mesh edge" % (name, a, b))
    by_index = {"fg_binding": 1, "mesh": "canonical_face_model.glb", "features": FEATURES,
                "upper_inner_lip": UPPER_INNER_LIP, "lower_inner_lip": LOWER_INNER_LIP, "eyelids": EYELIDS}
    P = lambda i: [round(x, 6) for x in pos[i]]
    by_pos = {"fg_binding": 1, "mesh": "canonical_face_model.assimp.glb",
              "features": {k: P(v) for k, v in FEATURES.items()},
              "upper_inner_lip": [P(i) for i in UPPER_INNER_LIP],
              "lower_inner_lip": [P(i) for i in LOWER_INNER_LIP],
              "eyelids": [{k: [P(i) for i in l[k]] for k in ("upper", "lower")} for l in EYELIDS]}
    def dump(obj, name):
        text = json.dumps(obj, indent=1)
        with open(os.path.join(here, name), "w") as f:
            f.write(text + "\n")
    dump(by_index, "canonical_face_model.binding.json")
    dump(by_pos, "canonical_face_model.assimp.binding.json")


if __name__ == "__main__":
    main()
