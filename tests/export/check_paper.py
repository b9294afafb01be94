#!/usr/bin/env python3
"""check_paper.py RUNNER PAPER_DIR WORK: the paper's figure graphs.

For every graphs/paper/fig*.json:
 - `facegraph validate` accepts it;
 - it encodes what the paper's captions say (Fig. 5: left/right, Fig. 6:
   upper/lower, the emotions below): the mixer's layout, and the emotion that
   reaches each region through its input port (an unconnected port is
   neutral), following intensity nodes back to the sampler;
 - every figure says the same sentence and renders the same frame with the
   same camera (one moment for the contact sheet);
 - run (all figures in one graph, renders and deformers left out, probes
   added): the mixer's region called "left"
   covers the SUBJECT's left (+x of the mesh: the left mouth corner and eye
   corner), "upper" the eyes and forehead, "lower" the mouth and chin; a
   neutral region gets no expression motion, an emotional one does.
Fig. 4 is speech only (no expression reaches the deformer)."""
import json, os, shutil, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import npy  # noqa: E402

# Paper §VI: Fig. 5 (a)-(f) left/right, Fig. 6 (a)-(d) upper/lower.
EXPECT = {
    "fig5a": ("left_right", {"left": "angry", "right": "neutral"}),
    "fig5b": ("left_right", {"left": "angry", "right": "sad"}),
    "fig5c": ("left_right", {"left": "happy", "right": "neutral"}),
    "fig5d": ("left_right", {"left": "happy", "right": "sad"}),
    "fig5e": ("left_right", {"left": "happy", "right": "angry"}),
    "fig5f": ("left_right", {"left": "disgusted", "right": "angry"}),
    "fig6a": ("upper_lower", {"upper": "angry", "lower": "happy"}),
    "fig6b": ("upper_lower", {"upper": "angry", "lower": "neutral"}),
    "fig6c": ("upper_lower", {"upper": "sad", "lower": "neutral"}),
    "fig6d": ("upper_lower", {"upper": "disgusted", "lower": "happy"}),
}
# Feature point indices (sdk/include/facegraph/plugin.h, fg_feature).
RIGHT_EYE_OUTER, LEFT_EYE_OUTER, RIGHT_MOUTH, LEFT_MOUTH, CHIN, FOREHEAD = 0, 3, 5, 6, 9, 10
# Which features each region must fully own (weight 1).
OWNS = {"left": [LEFT_EYE_OUTER, LEFT_MOUTH], "right": [RIGHT_EYE_OUTER, RIGHT_MOUTH],
        "upper": [LEFT_EYE_OUTER, RIGHT_EYE_OUTER, FOREHEAD], "lower": [LEFT_MOUTH, RIGHT_MOUTH, CHIN]}

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL", msg)
    return cond


def by_type(g, prefix):
    return {k: n for k, n in g["nodes"].items() if n["type"].startswith(prefix)}


def emotion_of(g, src):
    """The emotion reaching a mixer port wired to "node.port" (None: neutral)."""
    seen = set()
    while src:
        node = src.split(".")[0]
        if node in seen:
            return "?cycle"
        seen.add(node)
        n = g["nodes"][node]
        if n["type"].startswith("fg.expression.sampler/"):
            return n.get("params", {}).get("emotion", "neutral")
        src = n.get("inputs", {}).get("motion")  # intensity curves pass motion through
    return None


def static_checks(name, g, first):
    mixers = by_type(g, "fg.face.mixer/")
    deform = by_type(g, "fg.face.deformer/")
    renders = by_type(g, "fg.render.frames/")
    check(len(deform) == 1 and len(renders) == 1, f"{name}: one deformer and one render")
    tts = by_type(g, "fg.tts.")
    text = [n["params"]["text"] for n in tts.values()]
    render = next(iter(renders.values()))["params"]
    moment = {"text": text, **{k: render.get(k) for k in ("frame", "width", "height", "distance",
                                                          "yaw", "pitch", "fov")}}
    if first is not None:
        check(moment == first, f"{name}: not the same sentence/frame/camera as the others: "
                               f"{moment} vs {first}")
    check(render.get("out") == name, f"{name}: renders to {render.get('out')!r}, expected {name!r}")
    if name == "fig4":
        d = next(iter(deform.values()))
        check(not mixers and "expression" not in d.get("inputs", {}),
              "fig4: the neutral reference must have no expression input")
        return moment, None
    layout, regions = EXPECT[name]
    if not check(len(mixers) == 1, f"{name}: expected one mixer"):
        return moment, None
    mix_id, mix = next(iter(mixers.items()))
    check(mix.get("params", {}).get("layout") == layout,
          f"{name}: layout {mix.get('params', {}).get('layout')!r}, expected {layout!r}")
    ins = mix.get("inputs", {})
    for region, want in regions.items():
        got = emotion_of(g, ins.get(region))
        got = "neutral" if got is None else got
        check(got == want, f"{name}: the {region} region shows {got}, the paper says {want}")
    extra = set(ins) - set(regions) - {"mesh"}
    check(not extra, f"{name}: unexpected mixer inputs {sorted(extra)}")
    return moment, mix_id


def merged_graph(figs):
    """One graph holding every figure's mixer and what feeds it (the renders
    and deformers left out), identical nodes shared — the sentence, the head
    and equal samplers run once — with probes of each mixer and the head."""
    nodes, key_of = {}, {}

    def add(name, g, nid, ids):
        if nid in ids:
            return ids[nid]
        n = g["nodes"][nid]
        inputs = {}
        for port, src in sorted(n.get("inputs", {}).items()):
            up, out = src.split(".", 1)
            inputs[port] = f"{add(name, g, up, ids)}.{out}"
        node = {"type": n["type"], "params": n.get("params", {}), "inputs": inputs}
        key = json.dumps(node, sort_keys=True)
        if key not in key_of:
            key_of[key] = f"{name}_{nid}"
            nodes[key_of[key]] = node
        ids[nid] = key_of[key]
        return ids[nid]

    for name, g, mix_id in figs:
        ids = {}
        mix = add(name, g, mix_id, ids)
        head = g["nodes"][mix_id]["inputs"]["mesh"].split(".")[0]
        for p, src in {"mesh": f"{ids[head]}.mesh", "weights": f"{mix}.weights",
                       "motion": f"{mix}.motion"}.items():
            nodes[f"probe_{name}_{p}"] = {"type": "fg.probe/1", "inputs": {"in": src},
                                          "params": {"path": f"probe/{name}/{p}"}}
    return {"facegraph": 1, "name": "check_paper.py: every figure's regions", "nodes": nodes}


def run_all(runner, figs, work):
    """Run the merged graph once; False if it failed."""
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    gpath = f"{work}/figures.json"
    json.dump(merged_graph(figs), open(gpath, "w"), indent=1)
    p = subprocess.run([runner, "run", gpath, "--out", work, "--quiet"], capture_output=True,
                       text=True)
    return check(p.returncode == 0, f"{gpath}: run failed ({p.returncode}): {p.stderr.strip()}")


def run_checks(name, work):
    """The regions of one figure, from the merged run's probes."""
    out = f"{work}/probe/{name}"
    mesh = json.load(open(f"{out}/mesh.json"))
    pos, _ = npy.load(f"{out}/mesh.positions.npy")
    wj = json.load(open(f"{out}/weights.json"))
    w, (V, R) = npy.load(f"{out}/weights.npy")
    names = wj["names"]
    fv = mesh["feature_vertex"]
    # +x is the subject's left (plugin.h): the left features must be there.
    check(pos[3 * fv[LEFT_MOUTH]] > 0 and pos[3 * fv[LEFT_EYE_OUTER]] > 0 and
          pos[3 * fv[RIGHT_MOUTH]] < 0, f"{name}: the head's left features are not at +x")
    _, regions = EXPECT[name]
    for region in regions:
        if not check(region in names, f"{name}: no region {region!r} in the weights ({names})"):
            continue
        r = names.index(region)
        for f in OWNS[region]:
            check(abs(w[fv[f] * R + r] - 1) < 1e-6,
                  f"{name}: region {region!r} has weight {w[fv[f] * R + r]:.3f} at feature {f}")
    mj = json.load(open(f"{out}/motion.json"))
    shapes, shp = npy.load(f"{out}/motion.shapes.npy")
    reg, _ = npy.load(f"{out}/motion.shape_region.npy") if os.path.exists(
        f"{out}/motion.shape_region.npy") else ([], None)
    J = mj.get("shape_count", shp[0])
    D = shp[1] if len(shp) > 1 else 0
    for region, want in regions.items():
        r = names.index(region) if region in names else -1
        energy = sum(abs(shapes[j * D + d]) for j in range(J) if reg and reg[j] == r
                     for d in range(D))
        if want == "neutral":
            check(energy == 0, f"{name}: the neutral {region} region has expression motion")
        else:
            check(energy > 0, f"{name}: the {want} {region} region has no expression motion")
            sn = [mj["shape_names"][j] for j in range(J) if reg and reg[j] == r]
            check(sn and all(s.startswith(f"{region}.{want}.") for s in sn),
                  f"{name}: the {region} region's shapes are {sn}, expected {region}.{want}.*")
    print(f"{name}: regions {names} over {V} vertices, {J} expression shapes; "
          + ", ".join(f"{r}={e}" for r, e in regions.items()))


def main():
    runner, paper, work = sys.argv[1:4]
    figs = sorted(f[:-5] for f in os.listdir(paper) if f.startswith("fig") and f.endswith(".json"))
    want = ["fig4"] + sorted(EXPECT)
    check(figs == want, f"graphs/paper holds {figs}, expected {want}")
    os.makedirs(work, exist_ok=True)
    first, runs = None, []
    for name in figs:
        path = f"{paper}/{name}.json"
        p = subprocess.run([runner, "validate", path], capture_output=True, text=True)
        if not check(p.returncode == 0, f"{name}: facegraph validate: {p.stderr.strip()}"):
            continue
        g = json.load(open(path))
        moment, mix_id = static_checks(name, g, first)
        first = first or moment
        if mix_id:
            runs.append((name, g, mix_id))
    if runs and run_all(runner, runs, work):
        for name, _, _ in runs:
            run_checks(name, work)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print(f"ok: {len(figs)} figure graphs validate and encode the paper's captions "
          f"(same moment: {first})")


if __name__ == "__main__":
    main()
