#!/usr/bin/env python3
"""fg.speech.align/1 through the runner (stdlib only).

usage: check_align_graphs.py RUNNER REPO_DIR WORKDIR

1. Lip sync measured on the deformed default head: espeak-ng and Flite lines
   rich in p/b/m and open vowels are written to WAV by a TTS graph (their
   phonemes, the truth, probed); a second graph aligns the WAV
   (fg.speech.align/1, with the transcript and from the audio alone) and
   deforms the head with the viseme spline.  At each truth phoneme's
   midpoint the inner-lip gap at the mouth's midline must be closed
   (< 1 mm) for p/b/m and open (> 25 % of the line's largest) for vowels.
   The TTS's own phonemes reach 100 % of both; required here: vowels
   >= 90 %, p/b/m >= 90 % with the transcript (92 % and 96 % reached), and
   from the audio alone vowels >= 85 %, p/b/m >= 70 % (87 % and 73 %).  FG_ALIGN_DEBUG=1 lists
   the phones missed and counts why each open p/b/m was missed.
2. graphs/recorded/*.json run and write their glTF, WAV and cues; NAME.txt
   beside NAME.wav is its transcript; FLAC and OGG copies in stereo at
   44.1 kHz align as the WAV does.
3. Bad input is refused naming the node: an empty WAV (exit 2, params.audio),
   a transcript of other words (exit 1, "does not match"), German audio
   without a transcript (exit 1)."""
import json, os, shutil, subprocess, sys

runner, repo, work = sys.argv[1:4]
sys.path.insert(0, os.path.join(repo, "tests", "export"))
import npy  # noqa: E402

fails = []
cache = os.path.join(work, "cache")


def check(cond, msg):
    if not cond:
        fails.append(msg)
        print("FAIL", msg, file=sys.stderr)
    return cond


def run(graph, out, *extra):
    return subprocess.run([runner, "run", graph, "--out", out, "--quiet", "--cache-dir", cache, *extra],
                          capture_output=True, text=True)


def write(name, nodes):
    path = os.path.join(work, name + ".json")
    json.dump({"facegraph": 1, "name": name, "nodes": nodes}, open(path, "w"), ensure_ascii=False)
    return path


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

LINES = [
    ("fg.tts.espeak/1", {"voice": "en-us", "rate": 175}, "Papa bought a mop, and the boy is home."),
    ("fg.tts.espeak/1", {"voice": "en-us", "rate": 150}, "My mother made a map of the blue mountains by the bay."),
    ("fg.tts.espeak/1", {"voice": "en-us+f3", "rate": 200}, "Bob met Pam by the big maple, but Mom brought a bamboo mat."),
    ("fg.tts.flite/1", {"voice": "slt"}, "Papa bought a mop, and the boy is home."),
    ("fg.tts.flite/1", {"voice": "kal"}, "My mother made a map of the blue mountains by the bay."),
]
BILABIAL = {"p", "b", "m"}


def gaps_at(out, times):
    """Inner-lip gap (mm) at the midline at each time, and the line's largest."""
    mesh = json.load(open(os.path.join(out, "mesh.json")))
    scale = mesh["mesh_scale"]
    up, lo = mesh["feature_vertex"][7], mesh["feature_vertex"][8]
    pos, _ = npy.load(os.path.join(out, "mesh.positions.npy"))
    rest = (pos[3 * up + 1] - pos[3 * lo + 1]) / scale
    meta = json.load(open(os.path.join(out, "vmo.json")))
    S, (J, D) = npy.load(os.path.join(out, "vmo.shapes.npy"))
    W, _ = npy.load(os.path.join(out, "vmo.weights.npy"))
    F, fps = meta["frames"], meta["fps"]

    def gap(f):
        w = W[f * J:(f + 1) * J]
        du = sum(w[j] * S[j * D + 3 * up + 1] for j in range(J))
        dl = sum(w[j] * S[j * D + 3 * lo + 1] for j in range(J))
        return rest + (du - dl) / scale

    every = [gap(f) for f in range(F)]
    return [every[min(F - 1, int(round(t * fps)))] for t in times], max(every)


MISS_CLASSES = ("heard as p/b/m, mesh open", "heard as another stop/nasal", "heard as silence", "heard as another phone")
OTHER_STOPS_NASALS = {"t", "d", "k", "g", "ɡ", "n", "ŋ", "ɾ", "tʃ", "dʒ"}
misses = {mode: dict.fromkeys(MISS_CLASSES, 0) for mode in ("tts", "transcript", "alone")}


def miss_class(p, heard):
    """Why a p/b/m the mesh shows open was missed, from the phones heard over it."""
    over = {h["symbol"] for h in heard if h["end"] > p["start"] and h["start"] < p["end"]}
    if over & BILABIAL:
        return MISS_CLASSES[0]  # the recognizer heard it; the closure is elsewhere in time
    if over & OTHER_STOPS_NASALS:
        return MISS_CLASSES[1]
    if "" in over:
        return MISS_CLASSES[2]
    return MISS_CLASSES[3]


tally = {"tts": [0, 0, 0, 0], "transcript": [0, 0, 0, 0], "alone": [0, 0, 0, 0]}  # vowels open, vowels, bilabials closed, bilabials
for i, (tts, params, text) in enumerate(LINES):
    wav = "line%d.wav" % i
    truth_dir = os.path.join(work, "truth%d" % i)
    g = write("truth%d" % i, {
        "speech": {"type": tts, "params": dict(params, text=text)},
        "pp": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "phonemes"}},
        "wav": {"type": "fg.export.wav/1", "inputs": {"audio": "speech.audio"}, "params": {"out": wav}}})
    r = run(g, truth_dir)
    if not check(r.returncode == 0, "%s %s: TTS graph failed: %s" % (tts, params, r.stderr)):
        continue
    truth = json.load(open(os.path.join(truth_dir, "phonemes.json")))["phonemes"]
    vowels = [p for p in truth if p["class"] in ("vowel", "diphthong")]
    bilabials = [p for p in truth if p["symbol"] in BILABIAL]
    for mode in ("tts", "transcript", "alone"):
        align = {"audio": os.path.join(truth_dir, wav)}
        if mode == "transcript":
            align["transcript"] = text
        source = {"type": "fg.speech.align/1", "params": align}
        if mode == "tts":  # the truth's own phonemes: what an aligner can reach at best
            source = {"type": tts, "params": dict(params, text=text)}
        out = os.path.join(work, "%s%d" % (mode, i))
        g = write("%s%d" % (mode, i), {
            "speech": source,
            "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}},
            "head": {"type": "fg.head.default/1"},
            "deform": {"type": "fg.face.deformer/1", "inputs": {"mesh": "head.mesh", "speech": "lips.motion",
                                                               "phonemes": "speech.phonemes"}},
            "pm": {"type": "fg.probe/1", "inputs": {"in": "head.mesh"}, "params": {"path": "mesh"}},
            "pv": {"type": "fg.probe/1", "inputs": {"in": "deform.motion"}, "params": {"path": "vmo"}},
            "pp": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "phonemes"}}})
        r = run(g, out)
        if not check(r.returncode == 0, "%s %s (%s): align graph failed: %s" % (tts, params, mode, r.stderr)):
            continue
        mids = [0.5 * (p["start"] + p["end"]) for p in vowels + bilabials]
        at, largest = gaps_at(out, mids)
        va, ba = at[:len(vowels)], at[len(vowels):]
        if os.environ.get("FG_ALIGN_DEBUG"):
            for p, g in zip(bilabials, ba):
                if g >= 1.0:
                    print("  open p/b/m: %s %.3f-%.3f gap %.2f mm" % (p["symbol"], p["start"], p["end"], g))
            for p, g in zip(vowels, va):
                if g <= 0.25 * largest:
                    print("  closed vowel: %s %.3f-%.3f gap %.2f mm" % (p["symbol"], p["start"], p["end"], g))
            heard = json.load(open(os.path.join(out, "phonemes.json")))["phonemes"]
            for p, g in zip(bilabials, ba):
                if g >= 1.0:
                    misses[mode][miss_class(p, heard)] += 1
        t = tally[mode]
        t[0] += sum(g > 0.25 * largest for g in va)
        t[1] += len(va)
        t[2] += sum(g < 1.0 for g in ba)
        t[3] += len(ba)
        print("%s %s, %s: vowels open %d/%d, p/b/m closed %d/%d (largest gap %.1f mm)"
              % (tts, params.get("voice"), mode, sum(g > 0.25 * largest for g in va), len(va),
                 sum(g < 1.0 for g in ba), len(ba), largest))

for mode, need_v, need_b in (("tts", 1.0, 1.0), ("transcript", 0.90, 0.90), ("alone", 0.85, 0.70)):
    vo, vn, bc, bn = tally[mode]
    print("%s: vowels open %.0f %% (%d/%d), p/b/m closed %.0f %% (%d/%d)"
          % (mode, 100.0 * vo / max(vn, 1), vo, vn, 100.0 * bc / max(bn, 1), bc, bn))
    check(vn > 30 and vo >= need_v * vn, "%s: vowels open %d/%d" % (mode, vo, vn))
    check(bn > 15 and bc >= need_b * bn, "%s: p/b/m closed %d/%d" % (mode, bc, bn))
    if os.environ.get("FG_ALIGN_DEBUG"):
        print("  p/b/m missed: " + ", ".join("%s %d" % kv for kv in misses[mode].items()))

# ---- 2. the example graphs ----------------------------------------------
for name in ("textgrid", "transcript", "audio_only"):
    out = os.path.join(work, "recorded_" + name)
    r = run(os.path.join(repo, "graphs", "recorded", name + ".json"), out)
    check(r.returncode == 0, "graphs/recorded/%s.json failed: %s" % (name, r.stderr))
    for f in (name + ".glb", name + ".wav", name + "_cues.tsv", name + "_cues.json"):
        p = os.path.join(out, f)
        check(os.path.exists(p) and os.path.getsize(p) > 100, "graphs/recorded/%s.json: %s missing" % (name, f))

# ---- 2b. the transcript beside the audio (NAME.txt for NAME.wav) ---------
beside = os.path.join(work, "beside")
os.makedirs(beside)
shutil.copy(os.path.join(work, "truth0", "line0.wav"), os.path.join(beside, "line0.wav"))
open(os.path.join(beside, "line0.txt"), "w").write(LINES[0][2] + "\n")
g = write("beside", {"speech": {"type": "fg.speech.align/1", "params": {"audio": os.path.join(beside, "line0.wav")}},
                     "pp": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "ph"}}})
r = subprocess.run([runner, "run", g, "--out", os.path.join(work, "beside_out"), "--cache-dir", cache],
                   capture_output=True, text=True)
check(r.returncode == 0, "transcript beside the audio: %s" % r.stderr)
check("aligned with PocketSphinx" in r.stderr, "transcript beside the audio not used: %r" % r.stderr.strip())
if r.returncode == 0:
    ph = json.load(open(os.path.join(work, "beside_out", "ph.json")))
    check(ph.get("text", "").strip() == LINES[0][2], "beside: text %r" % ph.get("text"))

# ---- 2c. FLAC and OGG, stereo at 44.1 kHz: the same alignment as the WAV ---
def aligned(audio, tag):
    g = write("fmt_" + tag, {"speech": {"type": "fg.speech.align/1", "params": {"audio": audio, "transcript": LINES[0][2]}},
                             "pp": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "ph"}}})
    out = os.path.join(work, "fmt_" + tag)
    r = run(g, out)
    if not check(r.returncode == 0, "%s: %s" % (tag, r.stderr)):
        return None
    return [p for p in json.load(open(os.path.join(out, "ph.json")))["phonemes"] if p["symbol"]]


ref = aligned(os.path.join(beside, "line0.wav"), "wav")
for ext in ("flac", "ogg"):
    conv = os.path.join(work, "line0_stereo." + ext)
    r = subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i", os.path.join(beside, "line0.wav"), "-ac", "2",
                        "-ar", "44100", conv], capture_output=True, text=True)
    if not check(r.returncode == 0, "ffmpeg %s: %s" % (ext, r.stderr)):
        continue
    got = aligned(conv, ext)
    if ref and got:
        same = len(got) == len(ref) and all(a["symbol"] == b["symbol"] for a, b in zip(got, ref))
        diffs = sorted(abs(a["start"] - b["start"]) for a, b in zip(got, ref)) if same else [float("inf")]
        med, worst = diffs[len(diffs) // 2], diffs[-1]
        print("%s, stereo 44.1 kHz: %d phones, starts %.1f ms from the WAV's (median; worst %.1f ms)"
              % (ext, len(got), 1e3 * med, 1e3 * worst))
        # Vorbis is lossy: a boundary or two may move; the line may not.
        check(same and med <= 0.005 and worst <= (0.02 if ext == "flac" else 0.1),
              "%s: the alignment differs from the WAV's (%d vs %d phones, median %.3f s, worst %.3f s)"
              % (ext, len(got), len(ref), med, worst))

# ---- 3. bad input ---------------------------------------------------------
open(os.path.join(work, "empty.wav"), "wb").close()
de_dir = os.path.join(work, "de")
g = write("de_tts", {"speech": {"type": "fg.tts.espeak/1", "params": {"text": "Guten Tag, wie geht es dir?", "voice": "de"}},
                     "wav": {"type": "fg.export.wav/1", "inputs": {"audio": "speech.audio"}, "params": {"out": "de.wav"}}})
check(run(g, de_dir).returncode == 0, "German TTS graph failed")
cases = [
    ({"audio": os.path.join(work, "empty.wav")}, 2, ["speech", "params.audio", "the audio file is empty"]),
    ({"audio": os.path.join(work, "truth0", "line0.wav"), "transcript": "The rain in Spain stays mainly in the plain."},
     1, ["speech", "the transcript does not match the audio"]),
    ({"audio": os.path.join(de_dir, "de.wav"), "voice": "de"}, 1, ["speech", "a transcript is needed"]),
]
for params, code, words in cases:
    g = write("bad", {"speech": {"type": "fg.speech.align/1", "params": params},
                      "pp": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "ph"}}})
    r = run(g, os.path.join(work, "bad"))
    check(r.returncode == code, "%s: exit %d, expected %d (%s)" % (params, r.returncode, code, r.stderr.strip()))
    for w in words:
        check(w in r.stderr, "%s: message %r lacks %r" % (params, r.stderr.strip(), w))
    print("refused: " + r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "refused: (no message)")

if fails:
    print("%d check(s) failed" % len(fails), file=sys.stderr)
    sys.exit(1)
print("align graphs: all checks passed")
