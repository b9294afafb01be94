#!/usr/bin/env python3
"""End-to-end checks of the export nodes through the runner.

check_e2e.py outputs RUNNER GRAPH WORK VALIDATOR_SH NPM_DIR
    run GRAPH (espeak → visemes → default head → deformer → every exporter +
    probes) and check: MP4 (ffprobe: frame count = motion frames, rate, audio
    stream and duration = the speech's), WAV (rate, length, samples), glTF
    (validator: no errors; animation at frames k = our positions from the
    probes within 1e-4 of the mesh's size, what is left out summed over the
    targets under 5e-5 of it at every vertex), cue files (parse, cover the clip, agree with the
    phonemes), CSV (a row per α frame, phoneme column), and determinism (a
    second run gives byte-identical files).
check_e2e.py demo RUNNER DEMO_GRAPH WORK VALIDATOR_SH NPM_DIR
    graphs/demo.json (the README's first command) with probes added and a
    small, fast video: out/demo.mp4, demo.glb, demo.wav, the cues and the
    region map are written and check out as above; the glTF animation with
    its expression and speech targets = our positions; the CSV intensity
    columns = the intensity curves.
check_e2e.py no_ffmpeg RUNNER GRAPH WORK
    PATH without ffmpeg: exit 1, an error naming ffmpeg and the node, no MP4,
    the other outputs written.
check_e2e.py bad_camera RUNNER GRAPH WORK
    a camera inside the head: a clear error, no MP4.
check_e2e.py short_clips RUNNER WORK VALIDATOR_SH NPM_DIR
    a zero-length recorded line: exit 1 or 2, an error naming the node and the
    empty audio, no output file; a line shorter than one frame: every
    exporter writes a one-frame clip (MP4 1 frame, glTF valid, WAV).
check_e2e.py bad_out RUNNER GRAPH WORK
    an output dir that cannot be created: a clear error naming it."""
import json, os, shutil, subprocess, sys, wave

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import npy  # noqa: E402
from gltf_check import load as gltf_load, accessor, check_unit_weights, check_normal_deltas  # noqa: E402

OUTPUTS = ["clip.mp4", "clip.wav", "clip.glb", "clip_cues.tsv", "clip_cues.json", "clip_cues.csv"]


def run(runner, graph, out, env=None, expect=0, extra=()):
    p = subprocess.run([runner, "run", graph, "--out", out, "--quiet", *extra], env=env,
                       capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"runner exit {p.returncode}, expected {expect}\nstdout:\n{p.stdout}\n"
                 f"stderr:\n{p.stderr}")
    return p


def ffprobe(path):
    return json.loads(subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-show_format", "-of",
         "json", path], check=True, capture_output=True, text=True).stdout)


def frames_at(motion, fps):
    """The frame count of the motion's clip at fps (the SDK's timebase rule)."""
    if fps == motion["fps"]:
        return motion["frames"]
    return int((motion["frames"] - 1) / motion["fps"] * fps + 1e-9) + 1


def check_mp4(out, motion, audio, stem="clip", size=(320, 240), fps=30):
    info = ffprobe(f"{out}/{stem}.mp4")
    v = [s for s in info["streams"] if s["codec_type"] == "video"]
    a = [s for s in info["streams"] if s["codec_type"] == "audio"]
    assert len(v) == 1 and len(a) == 1, info["streams"]
    v, a = v[0], a[0]
    assert v["codec_name"] == "h264" and v["pix_fmt"] == "yuv420p"
    assert (v["width"], v["height"]) == size
    frames = frames_at(motion, fps)
    assert int(v["nb_read_frames"]) == frames, (v["nb_read_frames"], frames)
    assert v["r_frame_rate"] == f"{fps}/1", v["r_frame_rate"]
    assert abs(float(v["duration"]) - frames / fps) < 0.5 / fps
    assert a["codec_name"] == "aac" and int(a["channels"]) == 1
    assert int(a["sample_rate"]) == audio["sample_rate"]
    assert abs(float(a["duration"]) - audio["duration"]) < 0.05, (a["duration"], audio["duration"])
    print(f"mp4: {v['nb_read_frames']} frames at {v['r_frame_rate']} = the motion's clip; audio "
          f"{a['duration']} s vs speech {audio['duration']:.3f} s")


def check_wav(out, audio, probe, stem="clip"):
    samples, _ = npy.load(f"{probe}/audio.npy")
    with wave.open(f"{out}/{stem}.wav") as w:
        assert w.getnchannels() == 1 and w.getsampwidth() == 2
        assert w.getframerate() == audio["sample_rate"]
        assert w.getnframes() == audio["count"] == len(samples)
        raw = w.readframes(w.getnframes())
    import array
    pcm = array.array("h")
    pcm.frombytes(raw)
    worst = max(abs(p / 32767.0 - max(-1.0, min(1.0, s))) for p, s in zip(pcm, samples))
    assert worst <= 1.0 / 32767 + 1e-7, worst
    print(f"wav: {len(samples)} samples at {audio['sample_rate']} Hz, max error {worst:.2g}")


def check_gltf(out, probe, motion, validator, npm_dir, stem="clip"):
    rc = subprocess.run(["sh", validator, os.path.dirname(validator), npm_dir,
                         f"{out}/{stem}.glb"]).returncode
    if rc == 77:
        print("gltf: validator skipped (npm absent); the other checks still run")
    elif rc != 0:
        sys.exit("gltf: the Khronos glTF Validator reports errors")
    base, _ = npy.load(f"{probe}/mesh.positions.npy")
    shapes, (J, D) = npy.load(f"{probe}/motion.shapes.npy")
    weights, (F, _) = npy.load(f"{probe}/motion.weights.npy")
    doc, bins = gltf_load(f"{out}/{stem}.glb")
    prim = doc["meshes"][0]["primitives"][0]
    _, gbase = accessor(doc, bins, prim["attributes"]["POSITION"])
    assert list(gbase) == list(base), "glTF rest positions differ from the mesh"
    targets = [accessor(doc, bins, t["POSITION"])[1] for t in prim["targets"]]
    assert all("NORMAL" in t for t in prim["targets"]), "a morph target without normals"
    names = doc["meshes"][0]["extras"]["targetNames"]
    # Each moving shape splits into its positive and negative part, but for
    # one whose weights already lie in [0, 1].
    want, exact = [], []  # exact: (shape, scale) of each target
    for j in range(J):
        if not any(shapes[j * D:(j + 1) * D]):
            continue
        col = [weights[k * J + j] for k in range(F)]
        if min(col) >= 0 and 0 < max(col) <= 1:
            want.append(motion["shape_names"][j])
            exact.append((j, 1.0))
            continue
        for s, scale in (("+", max(max(col), 0)), ("-", min(min(col), 0))):
            if scale != 0:
                want.append(motion["shape_names"][j] + s)
                exact.append((j, scale))
    assert names == want, (names, want)
    size = max(max(base[c::3]) - min(base[c::3]) for c in range(3))
    check_dropped(targets, exact, shapes, D, size)
    smp = doc["animations"][0]["samplers"][0]
    _, times = accessor(doc, bins, smp["input"])
    _, w = accessor(doc, bins, smp["output"])
    K = len(targets)
    assert len(times) == F and len(w) == F * K
    check_unit_weights(list(w) + doc["meshes"][0]["weights"])
    # Normals: the head's rest normals are its own, so compare the deltas'
    # change on the first targets (sparse shapes: most vertices keep theirs).
    nworst = check_normal_deltas(doc, bins, prim, list(gbase), targets, limit=2)
    print(f"gltf: normal deltas of 2 targets within {nworst:.2g}")
    worst = 0.0
    for k in sorted({0, F // 3, F // 2, F - 1}):
        assert abs(times[k] - k / motion["fps"]) < 1e-6
        for d in range(D):
            ours = base[d] + sum(weights[k * J + j] * shapes[j * D + d] for j in range(J))
            theirs = gbase[d] + sum(w[k * K + t] * targets[t][d] for t in range(K))
            worst = max(worst, abs(ours - theirs))
    print(f"gltf: {K} targets, {F} keys; max |glTF - ours| {worst:.3g} = {worst / size:.3g} "
          f"of the mesh's size")
    assert worst / size <= 1e-4


def check_dropped(targets, exact, shapes, D, size):
    """What the file leaves out of the targets (scale x shape), summed over
    the targets at each vertex, stays under 5e-5 of the mesh's size: with
    every weight in [0, 1], the bound on the error at any time.  Something
    is left out (the head's shapes fade to nothing far from the markers)."""
    lost = [0.0] * (D // 3)
    dropped = 0
    for t, (j, scale) in zip(targets, exact):
        for v in range(D // 3):
            e = [t[3 * v + c] - scale * shapes[j * D + 3 * v + c] for c in range(3)]
            lost[v] += (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) ** 0.5
            if not any(t[3 * v:3 * v + 3]) and any(shapes[j * D + 3 * v:j * D + 3 * v + 3]):
                dropped += 1
    worst = max(lost)
    print(f"gltf: {dropped} vertex displacements left out; at most {worst:.3g} = {worst / size:.3g} "
          f"of the mesh's size summed at a vertex")
    assert worst <= 5e-5 * size * (1 + 1e-3), worst / size
    assert dropped > 0, "nothing left out"


def check_cues(out, phon, stem="clip_cues", columns=10):
    items = phon["phonemes"]
    T = phon["duration"]
    cues = json.load(open(f"{out}/{stem}.json"))
    assert abs(cues["metadata"]["duration"] - round(T, 2)) < 1e-9
    mc = cues["mouthCues"]
    assert mc[0]["start"] == 0 and abs(mc[-1]["end"] - round(T, 2)) < 1e-9
    for a, b in zip(mc, mc[1:]):
        assert a["end"] == b["start"] and a["value"] != b["value"], (a, b)
    assert all(c["value"] in "ABCDEFGHX" and c["end"] > c["start"] for c in mc)
    tsv = [l.split("\t") for l in open(f"{out}/{stem}.tsv").read().splitlines()]
    assert [(float(t), s) for t, s in tsv[:len(mc)]] == [(c["start"], c["value"]) for c in mc]

    def shape_at(t):
        for c in mc:
            if c["start"] <= t < c["end"]:
                return c["value"]
        return "X"

    # Sounds whose Rhubarb shape is unambiguous, checked at their midpoints.
    fixed = {"p": "A", "b": "A", "m": "A", "f": "G", "v": "G", "l": "H", "": "X"}
    checked = 0
    for p in items:
        sym = p["symbol"].replace("\u200d", "").replace("\u02c8", "").replace("\u02cc", "")
        if sym in fixed and p["end"] - p["start"] >= 0.03:
            mid = 0.5 * (p["start"] + p["end"])
            assert shape_at(mid) == fixed[sym], (p, shape_at(mid))
            checked += 1
    assert checked >= 3, "the test sentence should have p/b/m/f/v/l/pauses"

    rows = open(f"{out}/{stem}.csv").read().splitlines()
    head = rows[0].split(",")
    assert head[:4] == ["frame", "time", "phoneme", "mouth"] and len(head) == columns, head
    for r in rows[1:]:
        f = r.split(",")
        t = float(f[1])
        ph = next((p["symbol"] for p in items if p["start"] <= t < p["end"]), "")
        assert f[2].strip('"') == ph, (r, ph)
    print(f"cues: {len(mc)} mouth cues over {T:.2f} s, {checked} fixed-shape phonemes agree; "
          f"csv {len(rows) - 1} frames")


def outputs(runner, graph, work, validator, npm_dir):
    out = f"{work}/run1"
    shutil.rmtree(work, ignore_errors=True)
    run(runner, graph, out)
    probe = f"{out}/probe"
    motion = json.load(open(f"{probe}/motion.json"))
    audio = json.load(open(f"{probe}/audio.json"))
    phon = json.load(open(f"{probe}/phonemes.json"))
    check_mp4(out, motion, audio)
    check_wav(out, audio, probe)
    check_gltf(out, probe, motion, validator, npm_dir)
    check_cues(out, phon)
    rows = len(open(f"{out}/clip_cues.csv").read().splitlines()) - 1
    assert rows == motion["frames"], (rows, motion["frames"])  # α and motion share frames
    out2 = f"{work}/run2"
    run(runner, graph, out2)
    for f in OUTPUTS:
        assert open(f"{out}/{f}", "rb").read() == open(f"{out2}/{f}", "rb").read(), f
    print("determinism: a second run gives byte-identical " + ", ".join(OUTPUTS))


def png_size(path):
    data = open(path, "rb").read(24)
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def demo(runner, graph, work, validator, npm_dir):
    g = json.load(open(graph))
    n = g["nodes"]
    for o, stem in (("video", "demo.mp4"), ("gltf", "demo.glb"), ("wav", "demo.wav")):
        assert n[o]["params"]["out"] == stem, (o, n[o]["params"])  # what the README promises
    n["video"]["params"].update(width=320, height=180, preset="ultrafast")
    probes = {"mesh": "head.mesh", "motion": "deform.motion", "audio": "speech.audio",
              "phonemes": "speech.phonemes"}
    for k, (label, node) in enumerate(zip(("upper", "lower_left", "lower_right"),
                                          ("upper_curve", "lower_left_curve", "lower_right_curve"))):
        probes[f"curve_{label}"] = f"{node}.curve"
    for p, src in probes.items():
        n[f"probe_{p}"] = {"type": "fg.probe/1", "inputs": {"in": src}, "params": {"path": f"probe/{p}"}}
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    gpath = f"{work}/demo_probed.json"
    json.dump(g, open(gpath, "w"), indent=1)
    out = f"{work}/out"
    run(runner, gpath, out)
    probe = f"{out}/probe"
    motion = json.load(open(f"{probe}/motion.json"))
    audio = json.load(open(f"{probe}/audio.json"))
    phon = json.load(open(f"{probe}/phonemes.json"))
    check_mp4(out, motion, audio, "demo", (320, 180))
    check_wav(out, audio, probe, "demo")
    check_gltf(out, probe, motion, validator, npm_dir, "demo")
    regions = {s.split(".")[0] for s in motion["shape_names"]}
    assert {"upper", "lower_left", "lower_right"} <= regions, motion["shape_names"]
    check_cues(out, phon, "demo_cues", 16)
    rows = [r.split(",") for r in open(f"{out}/demo_cues.csv").read().splitlines()]
    head = rows[0]
    for label, emotion in (("upper", "angry"), ("lower_left", "happy"), ("lower_right", "sad")):
        curve, (F, _) = npy.load(f"{probe}/curve_{label}.npy")
        e, i = head.index(f"{label}.emotion"), head.index(f"{label}.intensity")
        assert len(rows) - 1 == motion["frames"] == F, (len(rows), motion["frames"], F)
        for f in range(F):
            assert rows[1 + f][e] == emotion, rows[1 + f]
            assert abs(float(rows[1 + f][i]) - curve[f]) < 1e-5, (label, f, rows[1 + f][i], curve[f])
    assert png_size(f"{out}/demo_regions.png") == (640, 720)
    print(f"demo: {sorted(os.listdir(out))}; {motion['shape_count']} shapes over "
          f"{sorted(regions)}; csv intensities = the curves")


def short_clips(runner, work, validator, npm_dir):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    def line(stem, samples, phonemes):
        with wave.open(f"{work}/{stem}.wav", "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(22050)
            w.writeframes(b"\x00\x10" * samples)
        json.dump({"phonemes": phonemes}, open(f"{work}/{stem}.json", "w"))
        g = {"facegraph": 1, "nodes": {
            "speech": {"type": "fg.speech.recorded/1",
                       "params": {"audio": f"{work}/{stem}.wav", "alignment": f"{work}/{stem}.json"}},
            "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}},
            "head": {"type": "fg.head.default/1"},
            "deform": {"type": "fg.face.deformer/1",
                       "inputs": {"mesh": "head.mesh", "speech": "lips.motion"}},
            "wav": {"type": "fg.export.wav/1", "inputs": {"audio": "speech.audio"},
                    "params": {"out": "clip.wav"}},
            "gltf": {"type": "fg.export.gltf/1",
                     "inputs": {"mesh": "head.mesh", "motion": "deform.motion"},
                     "params": {"out": "clip.glb"}},
            "video": {"type": "fg.export.video/1",
                      "inputs": {"mesh": "head.mesh", "motion": "deform.motion",
                                 "audio": "speech.audio"},
                      "params": {"out": "clip.mp4", "width": 160, "height": 120,
                                 "preset": "ultrafast"}}}}
        json.dump(g, open(f"{work}/{stem}_graph.json", "w"))
        return f"{work}/{stem}_graph.json"

    out = f"{work}/empty_out"
    p = subprocess.run([runner, "run", line("empty", 0, []), "--out", out, "--quiet"],
                       capture_output=True, text=True)
    # Invalid input (2) when the source checks its file while validating,
    # a run-time failure (1) when only on reading it: either, never a crash.
    assert p.returncode in (1, 2), (p.returncode, p.stderr)
    assert "speech" in p.stderr and "no samples" in p.stderr, p.stderr
    assert not any(os.path.exists(f"{out}/{f}") for f in ("clip.wav", "clip.glb", "clip.mp4"))
    print("zero-length:", [l for l in p.stderr.splitlines() if "no samples" in l][0])

    out = f"{work}/tiny_out"
    run(runner, line("tiny", 100, [{"symbol": "a", "start": 0, "end": 100 / 22050}]), out)
    v = [s for s in ffprobe(f"{out}/clip.mp4")["streams"] if s["codec_type"] == "video"][0]
    assert int(v["nb_read_frames"]) == 1, v
    with wave.open(f"{out}/clip.wav") as w:
        assert w.getnframes() == 100
    rc = subprocess.run(["sh", validator, os.path.dirname(validator), npm_dir,
                         f"{out}/clip.glb"]).returncode
    assert rc in (0, 77), "the one-frame glTF does not validate"
    doc, bins = gltf_load(f"{out}/clip.glb")
    _, times = accessor(doc, bins, doc["animations"][0]["samplers"][0]["input"])
    assert list(times) == [0.0], list(times)
    print("one-frame clip: MP4 1 frame, WAV 100 samples, glTF 1 key")


def no_ffmpeg(runner, graph, work):
    shutil.rmtree(work, ignore_errors=True)
    env = dict(os.environ, PATH="/nonexistent")
    p = run(runner, graph, work, env=env, expect=1)
    assert "ffmpeg not found on PATH" in p.stderr and "video" in p.stderr, p.stderr
    assert not os.path.exists(f"{work}/clip.mp4")
    for f in OUTPUTS[1:]:
        assert os.path.getsize(f"{work}/{f}") > 0, f
    left = [f for f in os.listdir(work) if f.startswith(".") or "tmp" in f]
    assert not left, f"temporary files left: {left}"
    print("no ffmpeg:", [l for l in p.stderr.splitlines() if "ffmpeg" in l][0])


def bad_camera(runner, graph, work):
    shutil.rmtree(work, ignore_errors=True)
    p = subprocess.run([runner, "run", graph, "--out", work, "--quiet", "--set",
                        "video.distance=20"], capture_output=True, text=True)
    assert p.returncode != 0 and "inside" in p.stderr and "video" in p.stderr, p.stderr
    assert not os.path.exists(f"{work}/clip.mp4")
    print("camera inside:", [l for l in p.stderr.splitlines() if "inside" in l][0])


def bad_out(runner, graph, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    blocker = f"{work}/file"
    open(blocker, "w").write("not a directory\n")
    p = subprocess.run([runner, "run", graph, "--out", f"{blocker}/out", "--quiet"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "file/out" in p.stderr, (p.returncode, p.stderr)
    print("unwritable out:", p.stderr.strip().splitlines()[0])


if __name__ == "__main__":
    mode, args = sys.argv[1], sys.argv[2:]
    {"outputs": outputs, "demo": demo, "short_clips": short_clips, "no_ffmpeg": no_ffmpeg, "bad_camera": bad_camera,
     "bad_out": bad_out}[mode](*args)
