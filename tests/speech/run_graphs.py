#!/usr/bin/env python3
"""The speech nodes end to end through the runner.

run_graphs.py RUNNER SOURCE_DIR DATA_DIR WORK

1. graphs/speech/hello_en.json and hallo_de.json: exit 0; the probed
   phonemes cover [0, T] with pauses first and last, T = the audio's length,
   the α track and the motion have floor(T * fps) + 1 frames, the motion's
   weights are the α (plus the mean at weight 1), the German line's phonemes
   are German; the English audio is what the espeak-ng CLI writes for the
   same line (`espeak-ng -w`), and a second run gives the same bytes.
2. The English line as a recorded line: its audio as a WAV plus its phonemes
   as a TextGrid, a JSON list and Rhubarb TSV/JSON cues, through
   fg.speech.recorded: the phonemes come back (exactly for TextGrid/JSON,
   as cues for Rhubarb), and TextGrid/JSON drive the same α track as TTS.
3. Bad input through the runner, every case as a node of one graph: exit 2,
   no output, one line per node naming it and what is wrong — empty text,
   100,000 characters, an unknown voice, a voice or variant with "..", a
   malformed / unsorted TextGrid,
   overlapping phonemes, a WAV shorter than its alignment.
4. The voice check without espeak-ng: `facegraph validate` with a fresh
   cache dir makes espeak-ng's voice list once; later validations read it
   (and, with strace, are seen not to open libespeak-ng); a damaged list is
   made again.  What only synthesis finds fails the run (exit 1, naming the
   node): a line with nothing to speak, libespeak-ng missing.
"""
import json, math, os, re, shutil, struct, subprocess, sys, wave

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "export"))
import npy  # noqa: E402

RUNNER, SRC, DATA, WORK = sys.argv[1:5]
failures = 0


def fail(msg):
    global failures
    failures += 1
    print(f"FAIL: {msg}", file=sys.stderr)


def check(cond, msg):
    if not cond:
        fail(msg)
    return cond


def run(graph, out, expect=0, extra=()):
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run([RUNNER, "run", graph, "--out", out, "--quiet", *extra],
                       capture_output=True, text=True, timeout=120)
    if p.returncode != expect:
        fail(f"{graph}: exit {p.returncode}, expected {expect}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def load(out, name):
    return json.load(open(os.path.join(out, name + ".json"), encoding="utf-8"))


def check_line(graph, out, voice):
    """Checks every probe of one TTS graph; returns (phonemes, audio, α)."""
    run(graph, out)
    ph, au, al, mo = (load(out, n) for n in ("phonemes", "audio", "alpha", "motion"))
    samples, _ = npy.load(os.path.join(out, "audio.npy"))
    alpha, ashape = npy.load(os.path.join(out, "alpha.npy"))
    weights, wshape = npy.load(os.path.join(out, "motion.weights.npy"))
    shapes, sshape = npy.load(os.path.join(out, "motion.shapes.npy"))
    T, items = ph["duration"], ph["phonemes"]
    name = os.path.basename(graph)
    check(ph.get("language") == voice, f"{name}: language {ph.get('language')}, expected {voice}")
    # Audio: its length is T; not silent; within [-1, 1].
    check(au["sample_rate"] == 22050, f"{name}: sample rate {au['sample_rate']}")
    check(au["count"] == len(samples) > 0, f"{name}: {au['count']} samples, {len(samples)} in the file")
    check(abs(T - au["count"] / au["sample_rate"]) < 1e-9, f"{name}: T {T} != audio length")
    check(abs(au["duration"] - T) < 1e-9, f"{name}: audio duration {au['duration']} != T {T}")
    peak = max(abs(x) for x in samples)
    check(0.1 < peak <= 1.0, f"{name}: audio peak {peak}")
    # Phonemes: contiguous over [0, T], pauses at both ends, classes known.
    check(items[0]["start"] == 0 and items[-1]["end"] == T, f"{name}: phonemes do not span [0, T]")
    check(items[0]["class"] == "pause" and items[-1]["class"] == "pause", f"{name}: no pause at the ends")
    for a, b in zip(items, items[1:]):
        check(b["start"] == a["end"] and b["end"] >= b["start"], f"{name}: gap/overlap at {b}")
    classes = {p["class"] for p in items}
    check(classes <= {"pause", "vowel", "diphthong", "consonant", "h"}, f"{name}: classes {classes}")
    check(sum(p["class"] in ("vowel", "diphthong") for p in items) >= 8, f"{name}: too few vowels")
    # Pauses are silent in the audio (the phoneme times are the audio's).
    sr = au["sample_rate"]
    for p in items:
        if p["class"] == "pause" and p["end"] - p["start"] > 0.03:
            seg = samples[int((p["start"] + 0.005) * sr):int((p["end"] - 0.005) * sr)]
            rms = math.sqrt(sum(x * x for x in seg) / max(1, len(seg)))
            check(rms < 3e-3, f"{name}: pause {p['start']:.3f}-{p['end']:.3f} s has rms {rms:.4f}")
    # α track and motion: floor(T * fps) + 1 frames (frame f at f / fps).
    fps = al["fps"]
    frames = math.floor(T * fps + 1e-9) + 1
    check(fps == 100 and al["frames"] == frames and al["channels"] == 6,
          f"{name}: α {al['frames']}×{al['channels']} at {fps}, expected {frames}×6 at 100")
    check(tuple(ashape) == (frames, 6), f"{name}: alpha.npy shape {ashape}")
    check(all(math.isfinite(x) for x in alpha), f"{name}: α not finite")
    check(mo["frames"] == frames and mo["fps"] == fps and mo["shape_count"] == 7, f"{name}: motion {mo}")
    check(tuple(wshape) == (frames, 7) and tuple(sshape) == (7, mo["dim"]), f"{name}: {wshape} {sshape}")
    for f in range(frames):
        if weights[f * 7 + 6] != 1.0 or any(weights[f * 7 + c] != alpha[f * 6 + c] for c in range(6)):
            fail(f"{name}: motion weights at frame {f} are not the α")
            break
    print(f"{name}: {len(items)} phonemes, T {T:.3f} s = {au['count']} samples at {sr} Hz, "
          f"α {frames}×6 at {fps} fps")
    return items, samples, alpha, T


def wav_samples(path):
    with wave.open(path) as w:
        assert w.getnchannels() == 1 and w.getsampwidth() == 2, path
        raw = w.readframes(w.getnframes())
        return struct.unpack(f"<{len(raw) // 2}h", raw), w.getframerate()


def write_wav(path, samples, sr):
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(sr)
        w.writeframes(struct.pack(f"<{len(samples)}h",
                                  *(max(-32768, min(32767, round(x * 32768))) for x in samples)))


def graph_file(path, nodes):
    with open(path, "w", encoding="utf-8") as f:
        json.dump({"facegraph": 1, "nodes": nodes}, f, ensure_ascii=False)
    return path


def tts_nodes(nid, params):
    return {nid: {"type": "fg.tts.espeak/1", "params": params}}


def recorded_nodes(nid, audio, alignment, fmt="auto", probe=True):
    nodes = {nid: {"type": "fg.speech.recorded/1",
                   "params": {"audio": audio, "alignment": alignment, "format": fmt}}}
    if probe:
        nodes[nid + "_lips"] = {"type": "fg.viseme.spline/1", "inputs": {"phonemes": nid + ".phonemes"}}
        nodes[nid + "_dump"] = {"type": "fg.probe/1", "inputs": {"in": nid + ".phonemes"},
                                "params": {"path": nid + "_phonemes"}}
        nodes[nid + "_dump_alpha"] = {"type": "fg.probe/1", "inputs": {"in": nid + "_lips.alpha"},
                                      "params": {"path": nid + "_alpha"}}
    return nodes


# Rhubarb's mouth shapes from our visemes (Rhubarb Lip Sync's documented set).
RHUBARB = {"sil": "X", "PP": "A", "kk": "B", "DD": "B", "SS": "B", "nn": "H", "TH": "B",
           "CH": "B", "RR": "E", "FF": "G", "aa": "D", "E": "C", "I": "B", "O": "E", "U": "F"}


def rhubarb_shape(sym, cls):
    if cls == "pause":
        return "X"
    base = sym.rstrip("ːˑ")
    for letters, shape in (("pbm", "A"), ("fv", "G"), ("l", "H"), ("uʊwy", "F"), ("oɔ", "E"),
                           ("ɑaæʌɐ", "D"), ("ɛeəɜ", "C")):
        if base and base[0] in letters:
            return shape
    return "B"


def main():
    os.makedirs(WORK, exist_ok=True)
    en_graph = os.path.join(SRC, "graphs/speech/hello_en.json")
    de_graph = os.path.join(SRC, "graphs/speech/hallo_de.json")

    # 1. English and German lines.
    en_out, de_out = os.path.join(WORK, "en"), os.path.join(WORK, "de")
    en, en_audio, en_alpha, en_T = check_line(en_graph, en_out, "en-us")
    de, _, _, _ = check_line(de_graph, de_out, "de")
    de_syms = {p["symbol"] for p in de}
    # "Guten Tag! Wie geht es dir? Mir geht es sehr gut." read as German: long
    # monophthongs, "Wie" with [v], "sehr" with [z]; an English reading
    # would give w, aɪ, dʒ, eɪ, ɚ, æ.
    for s in ("uː", "ɑː", "iː", "eː", "v", "z"):
        check(s in de_syms, f"hallo_de: no German \"{s}\" among {sorted(de_syms)}")
    english = de_syms & {"w", "aɪ", "dʒ", "eɪ", "ɚ", "æ", "ð"}
    check(not english, f"hallo_de: English phonemes {sorted(english)} in {sorted(de_syms)}")
    # Same bytes on a second run.
    run(en_graph, en_out + "2")
    for n in ("phonemes.json", "audio.npy", "alpha.npy", "motion.weights.npy"):
        a = open(os.path.join(en_out, n), "rb").read()
        b = open(os.path.join(en_out + "2", n), "rb").read()
        check(a == b, f"hello_en: {n} differs between two runs")
    # The audio is what the espeak-ng CLI writes for the line.
    cli = shutil.which("espeak-ng")
    if check(cli is not None, "the espeak-ng command is missing (scripts/install-deps.sh installs it)"):
        g = json.load(open(en_graph, encoding="utf-8"))["nodes"]["speech"]["params"]
        wav = os.path.join(WORK, "cli.wav")
        subprocess.run([cli, "-v", g["voice"], "-s", str(g["rate"]), "-w", wav, g["text"]], check=True)
        pcm, sr = wav_samples(wav)
        ours = [round(x * 32768) for x in en_audio]
        check(sr == 22050 and len(pcm) == len(ours), f"CLI wav {len(pcm)} samples at {sr}, ours {len(ours)}")
        diff = max(abs(a - b) for a, b in zip(pcm, ours))
        check(diff == 0, f"audio differs from `espeak-ng -w` by up to {diff} LSB")
        print(f"hello_en: audio = `espeak-ng -w` output ({len(pcm)} samples, max difference {diff})")

    # 2. The English line as a recorded line, in every alignment format.
    rec = os.path.join(WORK, "recorded")
    os.makedirs(rec, exist_ok=True)
    wav = os.path.join(rec, "line.wav")
    write_wav(wav, en_audio, 22050)
    words = {}
    for p in en:
        if p["word"] >= 0:
            w = words.setdefault(p["word"], [p["start"], p["end"]])
            w[1] = p["end"]
    with open(os.path.join(rec, "line.TextGrid"), "w", encoding="utf-8") as f:
        f.write(f'File type = "ooTextFile"\nObject class = "TextGrid"\n\nxmin = 0\nxmax = {en_T!r}\n'
                f'tiers? <exists>\nsize = 2\nitem []:\n')
        wl = []
        t = 0.0
        for k in sorted(words):
            a, b = words[k]
            if a > t:
                wl.append((t, a, ""))
            wl.append((a, b, f"w{k}"))
            t = b
        if t < en_T:
            wl.append((t, en_T, ""))
        for i, (tier, rows) in enumerate((("words", wl), ("phones", [(p["start"], p["end"], p["symbol"])
                                                                    for p in en]))):
            f.write(f'    item [{i + 1}]:\n        class = "IntervalTier"\n        name = "{tier}"\n'
                    f'        xmin = 0\n        xmax = {en_T!r}\n        intervals: size = {len(rows)}\n')
            for j, (a, b, s) in enumerate(rows):
                f.write(f'        intervals [{j + 1}]:\n            xmin = {a!r}\n            xmax = {b!r}\n'
                        f'            text = "{s}"\n')
    json.dump({"phonemes": [{"symbol": p["symbol"], "start": p["start"], "end": p["end"], "word": p["word"]}
                            for p in en]}, open(os.path.join(rec, "line.json"), "w", encoding="utf-8"),
              ensure_ascii=False)
    cues = []
    for p in en:
        shape = rhubarb_shape(p["symbol"], p["class"])
        if cues and cues[-1][2] == shape:
            cues[-1][1] = p["end"]
        else:
            cues.append([p["start"], p["end"], shape])
    with open(os.path.join(rec, "line.tsv"), "w") as f:
        for a, _, s in cues:
            f.write(f"{a!r}\t{s}\n")
        f.write(f"{en_T!r}\tX\n")
    json.dump({"metadata": {"soundFile": "line.wav", "duration": en_T},
               "mouthCues": [{"start": a, "end": b, "value": s} for a, b, s in cues]},
              open(os.path.join(rec, "line_rhubarb.json"), "w"))
    # One graph with a recorded-line node per format.
    formats = (("textgrid", "line.TextGrid"), ("json", "line.json"), ("rhubarb_tsv", "line.tsv"),
               ("rhubarb_json", "line_rhubarb.json"))
    nodes = {}
    for fmt, name in formats:
        nodes.update(recorded_nodes(fmt, "line.wav", name, fmt))
    out = os.path.join(rec, "out")
    run(graph_file(os.path.join(rec, "formats.json"), nodes), out)
    for fmt, name in formats:
        if not os.path.exists(os.path.join(out, fmt + "_phonemes.json")):
            fail(f"{fmt}: no probe output")
            continue
        got = load(out, fmt + "_phonemes")
        items = got["phonemes"]
        check(abs(got["duration"] - en_T) < 1e-12, f"{fmt}: T {got['duration']} != {en_T}")
        if fmt in ("textgrid", "json"):
            same = len(items) == len(en) and all(
                a["symbol"] == b["symbol"] and abs(a["start"] - b["start"]) < 1e-12 and
                abs(a["end"] - b["end"]) < 1e-12 and a["class"] == b["class"] and
                a["word"] == b["word"] for a, b in zip(items, en))
            check(same, f"{fmt} ({name}): the phonemes do not round-trip")
            alpha, _ = npy.load(os.path.join(out, fmt + "_alpha.npy"))
            worst = max(abs(a - b) for a, b in zip(alpha, en_alpha))
            check(len(alpha) == len(en_alpha) and worst < 1e-6, f"{fmt}: α differs from TTS by {worst}")
        else:
            got_cues = [(p["start"], rhubarb_shape(p["symbol"], p["class"])) for p in items]
            want = [(a, s) for a, _, s in cues]
            check(len(got_cues) == len(want) and all(abs(a[0] - b[0]) < 1e-12 and a[1] == b[1]
                                                     for a, b in zip(got_cues, want)),
                  f"{fmt}: the cues do not round-trip:\n {got_cues}\n {want}")
        print(f"recorded line, {fmt} ({name}): {len(items)} phonemes round-trip")

    # 3. Errors: exit 2, one line naming the node and the problem.
    big = ("hello world. " * 8000)[:100000]
    short = os.path.join(rec, "short.wav")
    write_wav(short, en_audio[:len(en_audio) // 2], 22050)
    d = os.path.abspath(DATA)
    # Every bad node in one graph: validation reports each, one line apiece.
    cases = [
        ("empty text", tts_nodes("e_empty", {"text": "  "}), "nodes.e_empty.params.text: text is empty"),
        ("100,000 characters", tts_nodes("e_big", {"text": big}),
         "nodes.e_big.params.text: text is 100000 bytes long; the limit is 16384"),
        ("unknown voice", tts_nodes("e_voice", {"text": "Hello.", "voice": "xx-nope"}),
         "nodes.e_voice.params.voice: espeak-ng: unknown voice \"xx-nope\""),
        ("a variant that climbs out of the data", tts_nodes("e_climb", {"text": "Hi.", "voice": "en+" + "../" * 8 + "etc/passwd"}),
         "nodes.e_climb.params.voice: espeak-ng: voice \"en+../../../../../../../../etc/passwd\" has a '/' in its variant"),
        ("a voice that climbs out of the data", tts_nodes("e_up", {"text": "Hi.", "voice": "../" * 8 + "etc/passwd"}),
         "nodes.e_up.params.voice: espeak-ng: voice \"../../../../../../../../etc/passwd\" has a part that starts with '.'"),
        ("malformed TextGrid", recorded_nodes("e_tg", wav, f"{d}/malformed.TextGrid", probe=False),
         "nodes.e_tg.params.alignment: " + f"{d}/malformed.TextGrid:21:20: malformed TextGrid"),
        ("unsorted TextGrid", recorded_nodes("e_unsorted", wav, f"{d}/unsorted.TextGrid", probe=False),
         "nodes.e_unsorted.params.alignment: " + f"{d}/unsorted.TextGrid:19: interval 3 of tier \"phones\" "
         "starts at 0.4 before the previous one ends at 1"),
        ("overlapping phonemes", recorded_nodes("e_overlap", wav, f"{d}/overlap.json", probe=False),
         "nodes.e_overlap.params.alignment: " + f"{d}/overlap.json: phonemes[1].start: 0.2 is before the "
         "previous entry ends at 0.3"),
        ("WAV shorter than its alignment",
         recorded_nodes("e_short", short, os.path.join(rec, "line.json"), probe=False),
         "nodes.e_short.params.alignment: " + os.path.join(rec, "line.json") + ": phonemes[14].end: 1.34136 s is "
         "0.045 s after the audio's end at 1.296 s"),
    ]
    nodes = {}
    for _, n, _ in cases:
        nodes.update(n)
    p = run(graph_file(os.path.join(WORK, "errors.json"), nodes), os.path.join(WORK, "err_out"), expect=2)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    check(len(lines) == len(cases), f"expected {len(cases)} error lines, got:\n{p.stderr}")
    check(not os.path.exists(os.path.join(WORK, "err_out")) or not os.listdir(os.path.join(WORK, "err_out")),
          "an invalid graph wrote outputs")
    check("root:" not in p.stderr, f"a voice param made espeak-ng print /etc/passwd:\n{p.stderr}")
    for what, _, needle in cases:
        hit = [ln for ln in lines if needle in ln]
        check(len(hit) == 1, f"{what}: no line containing {needle!r} in:\n{p.stderr}")
        print(f"{what}: exit {p.returncode}: {hit[0] if hit else ''}")

    # 4. Validation without espeak-ng; what fails only at run time.
    cache = os.path.join(WORK, "cache")
    shutil.rmtree(cache, ignore_errors=True)
    env = dict(os.environ, FACEGRAPH_CACHE_DIR=cache)
    bad_voice = graph_file(os.path.join(WORK, "bad_voice.json"), tts_nodes("s", {"text": "Hi.", "voice": "xx-nope"}))

    def validate(graph, expect, what, prefix=()):
        p = subprocess.run([*prefix, RUNNER, "validate", graph], capture_output=True, text=True, env=env, timeout=60)
        check(p.returncode == expect, f"{what}: validate exit {p.returncode}, expected {expect}:\n{p.stderr}")
        return p

    validate(en_graph, 0, "first validation (makes the voice list)")
    lists = [f for f in os.listdir(cache) if f.startswith("espeak-voices-")] if os.path.isdir(cache) else []
    check(len(lists) == 1, f"no espeak-ng voice list in {cache}: {lists}")
    p = validate(bad_voice, 2, "unknown voice, list cached")
    check("nodes.s.params.voice: espeak-ng: unknown voice \"xx-nope\"" in p.stderr, f"unknown voice: {p.stderr}")
    if shutil.which("strace"):
        trace = os.path.join(WORK, "validate.strace")
        saved = env.get("ASAN_OPTIONS")  # LeakSanitizer cannot run under ptrace
        env["ASAN_OPTIONS"] = (saved + ":" if saved else "") + "detect_leaks=0"
        validate(en_graph, 0, "validation under strace", ("strace", "-f", "-qq", "-e", "trace=openat", "-o", trace))
        env.pop("ASAN_OPTIONS") if saved is None else env.update(ASAN_OPTIONS=saved)
        opened = open(trace, encoding="utf-8", errors="replace").read()
        check("libespeak-ng" not in opened, "validation opened libespeak-ng although the voice list is cached")
        check("fg_flite.so" not in opened and "fg_recorded.so" not in opened,
              "validating an espeak-ng graph loaded the Flite or recorded-line plugin")
    if lists:
        with open(os.path.join(cache, lists[0]), "w") as f:
            f.write("facegraph espeak-ng voices 1\nkey damaged\n")
        validate(bad_voice, 2, "unknown voice, damaged list")
        validate(en_graph, 0, "known voice, damaged list")
        check("key damaged" not in open(os.path.join(cache, lists[0])).read(), "the damaged voice list was not remade")
    # A cache dir too long for the voice list's file name: the list is made
    # and not kept, and no file appears outside the cache dir (a shortened
    # name would have been a file in one of its parents).
    long_root = os.path.join(WORK, "long_cache")
    shutil.rmtree(long_root, ignore_errors=True)
    long_cache = os.path.join(long_root, *(["c" * 200] * 5), "c" * 60)
    os.makedirs(long_cache)
    p = subprocess.run([RUNNER, "validate", en_graph], capture_output=True, text=True,
                       env=dict(env, FACEGRAPH_CACHE_DIR=long_cache), timeout=60)
    check(p.returncode == 0, f"validation with a {len(long_cache)}-byte cache dir: exit {p.returncode}:\n{p.stderr}")
    strays = [os.path.join(d, f) for d, _, fs in os.walk(long_root) for f in fs if "espeak-voices" in f or
              not d.startswith(long_cache)]
    check(not strays, f"files made for a cache dir too long for their names: {strays}")
    mute = graph_file(os.path.join(WORK, "mute.json"), tts_nodes("mute", {"text": "..."}))
    p = subprocess.run([RUNNER, "run", mute, "--out", os.path.join(WORK, "mute_out"), "--quiet"],
                       capture_output=True, text=True, env=env, timeout=60)
    check(p.returncode == 1 and "mute" in p.stderr and "nothing to speak" in p.stderr,
          f"a line with nothing to speak: exit {p.returncode}, expected 1:\n{p.stderr}")
    print(f"nothing to speak: exit {p.returncode}: {p.stderr.strip()}")
    # `run` forks the synthesis as soon as the speech node is checked; a
    # graph whose later node is then refused kills that child (and under
    # ASan, leaks nothing) and exits 2 with the refusal.
    late_bad = graph_file(os.path.join(WORK, "late_bad.json"), {
        **tts_nodes("speech", {"text": "The rest of this graph is wrong."}),
        "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}, "params": {"fps": "x"}}})
    trace = os.path.join(WORK, "late_bad.strace")
    prefix = ("strace", "-f", "-qq", "-e", "trace=clone,clone3,fork,vfork,kill", "-o", trace) \
        if shutil.which("strace") else ()
    tenv = dict(env)
    if prefix:  # LeakSanitizer cannot run under ptrace
        tenv["ASAN_OPTIONS"] = (env.get("ASAN_OPTIONS", "") + ":detect_leaks=0").lstrip(":")
    for how, pre, e in (("", (), env), (" (traced)", prefix, tenv)):
        if how and not pre:
            continue
        p = subprocess.run([*pre, RUNNER, "run", late_bad, "--out", os.path.join(WORK, "late_bad_out"), "--quiet"],
                           capture_output=True, text=True, env=e, timeout=60)
        check(p.returncode == 2 and "nodes.lips.params.fps" in p.stderr,
              f"a graph refused after the speech started{how}: exit {p.returncode}, expected 2:\n{p.stderr}")
    if prefix:
        calls = open(trace, encoding="utf-8", errors="replace").read()
        check(re.search(r"\b(clone|clone3|fork)\(", calls) and "SIGKILL" in calls,
              f"the synthesis did not start early, or was not stopped when the graph was refused:\n{calls}")
    nolib = dict(env, FG_ESPEAK_LIBRARY="libfg-no-such-espeak.so.1")
    p = subprocess.run([RUNNER, "run", en_graph, "--out", os.path.join(WORK, "nolib_out"), "--quiet"],
                       capture_output=True, text=True, env=nolib, timeout=60)
    check(p.returncode == 1 and "speech" in p.stderr and "cannot load libfg-no-such-espeak.so.1" in p.stderr,
          f"espeak-ng missing: exit {p.returncode}, expected 1:\n{p.stderr}")
    print(f"espeak-ng missing: exit {p.returncode}: {p.stderr.strip()}")

    print("speech graphs: all checks passed" if not failures else f"speech graphs: {failures} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
