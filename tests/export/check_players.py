#!/usr/bin/env python3
"""Blender plays our glTF as written.

check_players.py blender|threejs RUNNER DEMO_GRAPH WORK EVAL [PICTURE.png|--rig]
    run graphs/demo.json (its glTF, with probes; no video), import
    demo.glb with Blender's own glTF importer (tests/support/blender_eval.py,
    headless) and evaluate the mesh at five times: the widest mouth opening,
    the tightest closure during speech and three spread through the clip.
    Blender's vertices must equal our own evaluation (rest + Σ w·shape, the
    head pose and the node scale applied) within 1 % of that frame's largest
    displacement.  With --rig, the glTF is written as a shared rig
    (demo.gltf reading rig-<hash>.bin beside it) and played from there.  With
    PICTURE, also writes our renderer's frame at the widest opening beside
    Blender's Workbench render of it.  Skips (77) without Blender."""
import json, math, os, shutil, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import npy  # noqa: E402
from gltf_check import load as gltf_load  # noqa: E402

UPPER_LIP, LOWER_LIP = 7, 8  # fg_feature_point indices (inner lip midpoints)


def run_graph(runner, graph, work, picture_frame=None, rig=False):
    g = json.load(open(graph))
    n = g["nodes"]
    if rig:
        n["gltf"]["params"].update({"out": "demo.gltf", "rig": "shared"})
    for name in ("video", "regions", "cues"):
        n.pop(name, None)
    pose = n["gltf"]["inputs"].get("pose")
    probes = [("mesh", "head.mesh"), ("motion", "deform.motion")] + ([("pose", pose)] if pose else [])
    for p, src in probes:
        n[f"probe_{p}"] = {"type": "fg.probe/1", "inputs": {"in": src},
                           "params": {"path": f"probe/{p}"}}
    if picture_frame is not None:
        n["ours"] = {"type": "fg.render.frames/1",
                     "inputs": {"mesh": "head.mesh", "motion": "deform.motion"},
                     "params": {"out": "ours", "frame": picture_frame, "width": 640, "height": 720,
                                "background": "#404040"}}
        if pose:
            n["ours"]["inputs"]["pose"] = pose
    gpath = f"{work}/demo_blender.json"
    json.dump(g, open(gpath, "w"), indent=1)
    out = f"{work}/out"
    p = subprocess.run([runner, "run", gpath, "--out", out, "--quiet"], capture_output=True,
                       text=True)
    if p.returncode != 0:
        sys.exit(f"runner exit {p.returncode}\n{p.stderr}")
    return out


class Ours:
    """Our evaluation of the deformer's motion, from the probes."""

    def __init__(self, probe):
        self.base, _ = npy.load(f"{probe}/mesh.positions.npy")
        self.shapes, (self.J, self.D) = npy.load(f"{probe}/motion.shapes.npy")
        self.weights, (self.F, _) = npy.load(f"{probe}/motion.weights.npy")
        meta = json.load(open(f"{probe}/motion.json"))
        self.fps = meta["fps"]
        self.feature = json.load(open(f"{probe}/mesh.json"))["feature_vertex"]
        self.pose = None
        if os.path.exists(f"{probe}/pose.json"):
            names = json.load(open(f"{probe}/pose.json"))["names"]
            data, (_, C) = npy.load(f"{probe}/pose.npy")
            self.pose = (data, C, [names.index(c) for c in ("qx", "qy", "qz", "qw", "tx", "ty", "tz")])

    def posed(self, k, x):
        """x (model units) under the head pose of frame k: R(q) x + t."""
        if not self.pose:
            return x
        data, C, ix = self.pose
        row = data[k * C:(k + 1) * C]
        qx, qy, qz, qw = (row[i] for i in ix[:4])
        n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
        R = [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),
             2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
             2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]
        t = [row[i] for i in ix[4:]]
        out = []
        for v in range(len(x) // 3):
            p = x[3 * v:3 * v + 3]
            out += [R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2] + t[i] for i in range(3)]
        return out

    def at(self, k):
        x = list(self.base)
        for j in range(self.J):
            w = self.weights[k * self.J + j]
            if w:
                s = self.shapes[j * self.D:(j + 1) * self.D]
                for d in range(self.D):
                    x[d] += w * s[d]
        return x

    def opening(self, k):
        """Inner-lip distance at frame k (only the two vertices evaluated)."""
        pts = []
        for v in (self.feature[UPPER_LIP], self.feature[LOWER_LIP]):
            p = [self.base[3 * v + c] for c in range(3)]
            for j in range(self.J):
                w = self.weights[k * self.J + j]
                for c in range(3):
                    p[c] += w * self.shapes[j * self.D + 3 * v + c]
            pts.append(p)
        return math.dist(*pts)


def pick_frames(ours):
    opening = [ours.opening(k) for k in range(ours.F)]
    rest = opening[0]
    widest = max(range(ours.F), key=lambda k: opening[k])
    # Speech frames: the mouth has moved from rest; the tightest of them.
    moved = [k for k in range(ours.F) if abs(opening[k] - rest) > 0.02 * (opening[widest] - rest)]
    tightest = min(moved or range(ours.F), key=lambda k: opening[k])
    spread = [ours.F // 4, ours.F // 2, (3 * ours.F) // 4]
    return widest, sorted({widest, tightest, *spread})


def blender_env():
    """Blender's embedded Python finds its library through the python3 on
    PATH; a Python that put its own bin directory first (pyenv does) would
    hand it the wrong one.  Drop that directory for Blender."""
    mine = os.path.dirname(os.path.realpath(sys.executable))
    path = [d for d in os.environ.get("PATH", "").split(os.pathsep)
            if d and os.path.realpath(d) != mine and "/.pyenv/" not in d]
    return dict(os.environ, PATH=os.pathsep.join(path))


THREE_DIR = "/usr/share/javascript/three"
CHROMIUM = "chromium-headless-shell"


def play_blender(script, glb, times, work, picture_time):
    env = blender_env()
    blender = shutil.which("blender", path=env["PATH"])
    if not blender:
        print("SKIP: blender not installed (scripts/install-deps.sh installs it)")
        sys.exit(77)
    cmd = [blender, "-b", "--factory-startup", "--python", script, "--", "--glb", glb,
           "--times", ",".join(repr(t) for t in times), "--out", f"{work}/blender.json"]
    if picture_time is not None:
        cmd += ["--render", f"{work}/blender.png", "--render-time", repr(picture_time)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0 or not os.path.exists(f"{work}/blender.json"):
        sys.exit(f"blender exit {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    got = json.load(open(f"{work}/blender.json"))
    for m in got["meshes"]:
        m["targets"] = m["shape_keys"][1:]  # the first is the basis
    return got, f"blender {got['blender']}"


def play_threejs(page, glb, times):
    chromium = shutil.which(CHROMIUM)
    if not chromium or not os.path.exists(f"{THREE_DIR}/examples/js/loaders/GLTFLoader.js"):
        print(f"SKIP: {CHROMIUM} or libjs-three not installed (scripts/install-deps.sh)")
        sys.exit(77)
    url = (f"file://{os.path.abspath(page)}?glb=file://{os.path.abspath(glb)}"
           f"&times={','.join(repr(t) for t in times)}&three=file://{THREE_DIR}")
    p = subprocess.run([chromium, "--no-sandbox", "--allow-file-access-from-files",
                        "--disable-gpu", "--virtual-time-budget=120000", "--dump-dom", url],
                       capture_output=True, text=True, timeout=240)
    dom = p.stdout
    start, end = dom.find('<pre id="out">'), dom.find("</pre>")
    if p.returncode != 0 or start < 0 or end < 0:
        sys.exit(f"{CHROMIUM} exit {p.returncode}\n{p.stderr[-3000:]}")
    got = json.loads(dom[start + len('<pre id="out">'):end].replace("&quot;", '"'))
    if "error" in got:
        sys.exit(f"three.js: {got['error']}")
    return got, f"three.js r{got['three']}"


def main():
    player, runner, graph, work, script = sys.argv[1:6]
    rig = sys.argv[6:] == ["--rig"]
    picture = sys.argv[6] if len(sys.argv) > 6 and player == "blender" and not rig else None
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = run_graph(runner, graph, work, rig=rig)
    ours = Ours(f"{out}/probe")
    widest, frames = pick_frames(ours)
    if picture:  # the same run again, with our renderer's frame
        out = run_graph(runner, graph, work, widest)
    glb = f"{out}/demo.gltf" if rig else f"{out}/demo.glb"
    doc, _ = gltf_load(glb)
    if rig:
        # A .glb cannot refer to a rig: refused before anything runs.
        g = json.load(open(graph))
        g["nodes"]["gltf"]["params"].update({"out": "demo.glb", "rig": "shared"})
        bad = f"{work}/rig_glb.json"
        json.dump(g, open(bad, "w"))
        p = subprocess.run([runner, "validate", bad], capture_output=True, text=True)
        assert p.returncode == 2 and "nodes.gltf.params.out: a shared rig is read by a .gltf" in p.stderr, p
        uri = doc["buffers"][0]["uri"]
        assert uri.startswith("rig-") and uri.endswith(".bin") and os.path.exists(f"{out}/{uri}"), uri
        assert doc["buffers"][1]["uri"].startswith("data:"), "the animation is not embedded"
    scale = doc["nodes"][0].get("scale", [1, 1, 1])[0]
    times = [k / ours.fps for k in frames]
    if player == "blender":
        got, who = play_blender(script, glb, times, work, widest / ours.fps if picture else None)
    else:
        got, who = play_threejs(script, glb, times)
    assert len(got["meshes"]) == 1, [m["name"] for m in got["meshes"]]
    mesh = got["meshes"][0]
    V = ours.D // 3
    assert mesh["vertex_count"] == V, f"{who} has {mesh['vertex_count']} vertices, we {V}"
    assert mesh["targets"] == doc["meshes"][0]["extras"]["targetNames"], "target names differ"
    bad = []
    for k, fr in zip(frames, mesh["frames"]):
        x = ours.at(k)
        disp = max(math.dist(x[3 * v:3 * v + 3], ours.base[3 * v:3 * v + 3]) for v in range(V))
        x = ours.posed(k, x)
        b = fr["positions"]
        err = max(math.dist([scale * c for c in x[3 * v:3 * v + 3]], b[3 * v:3 * v + 3])
                  for v in range(V))
        rel = err / (scale * disp) if disp > 0 else (0 if err == 0 else math.inf)
        print(f"frame {k} (t={fr['t']:.3f} s, opening {ours.opening(k):.2f}): largest "
              f"displacement {scale * disp:.3g}, {who}'s worst vertex error {err:.3g} = "
              f"{100 * rel:.3g} %")
        if not rel < 0.01:
            bad.append(k)
    if picture:
        subprocess.run(["ffmpeg", "-v", "error", "-y", "-i", f"{out}/ours.png", "-i",
                        f"{work}/blender.png", "-filter_complex", "hstack", picture], check=True)
        print(f"picture: {picture} (ours left, Blender right, frame {widest})")
    if bad:
        sys.exit(f"{who}'s mesh differs from ours by >= 1 % at frames {bad}")
    print(f"{who}: {len(frames)} frames equal ours within 1 %")


if __name__ == "__main__":
    main()
