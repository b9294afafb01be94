#!/usr/bin/env python3
"""`facegraph db import` end to end: takes of a small simulated session are
written out as C3D (our own minimal writer below: float and scaled-integer
data, Intel and MIPS byte order, 100 and 120 fps, mm and m) and as CSV,
with TextGrid, JSON or no alignment (then the TTS times the take), imported
into a new database, checked against the source frames, built and sampled.
Then bad input: missing markers, NaN and invalid-residual samples,
truncated and non-C3D files, bad CSV cells, bad take specs, takes shorter
than one patch — each a clear error naming the file, and a failed import
adds nothing."""
import argparse, hashlib, json, math, os, shutil, sqlite3, struct, subprocess, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--runner", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--plugins", required=True)
o = ap.parse_args()
shutil.rmtree(o.work, ignore_errors=True)
os.makedirs(o.work)
W = o.work
ENV = dict(os.environ, FACEGRAPH_PLUGIN_PATH=o.plugins, FACEGRAPH_CACHE_DIR=os.path.join(W, "cache"))
failures = []


def check(cond, what, p=None):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
        if p is not None:
            print("  exit", p.returncode, "\n  stdout:", p.stdout[-1500:], "\n  stderr:", p.stderr[-1500:])


def run(*argv):
    return subprocess.run([o.runner] + list(argv), capture_output=True, text=True, env=ENV, cwd=W, timeout=120)


# ---- a minimal C3D writer (c3d.org layout: header block, parameters, data) ----
def c3d_bytes(labels, frames, rate, use_float=True, proc=84, units="mm", residual=None, scale=None, extra=b""):
    """frames: list of frames, each a list of (x, y, z) or None (invalid);
    extra: raw parameter records put first in the POINT group."""
    be = proc == 86
    e = ">" if be else "<"
    P = len(labels)
    if scale is None:
        peak = max((abs(c) for fr in frames for p in fr if p for c in p), default=1.0)
        scale = -1.0 if use_float else peak / 32000.0
    params = b""

    def fpack(v):
        if proc == 85:  # VAX F-floating: 4x the IEEE value, 16-bit words swapped
            a = struct.pack("<f", 4.0 * v)
            return bytes([a[2], a[3], a[0], a[1]])
        return struct.pack(e + "f", v)

    def rec(name, gid, body):
        n = name.encode()
        return struct.pack("bb", len(n), gid) + n + struct.pack(e + "h", len(body) + 2) + body

    def group(name, gid):
        return rec(name, -gid, b"\x00")

    def param(name, gid, typ, dims, data):
        return rec(name, gid, struct.pack("bb", typ, len(dims)) + bytes(dims) + data + b"\x00")

    lab_len = max(len(l) for l in labels)
    lab = b"".join(l.ljust(lab_len).encode() for l in labels)
    params += group("POINT", 1)
    params += extra
    params += param("USED", 1, 2, [], struct.pack(e + "h", P))
    params += param("SCALE", 1, 4, [], fpack(scale))
    params += param("RATE", 1, 4, [], fpack(rate))
    params += param("LABELS", 1, -1, [lab_len, P], lab)
    params += param("UNITS", 1, -1, [len(units)], units.encode())
    params += group("ANALOG", 2)
    params += param("USED", 2, 2, [], struct.pack(e + "h", 0))
    nblocks = (4 + len(params) + 511) // 512 + 1
    data_start = 2 + nblocks
    params += param("DATA_START", 1, 2, [], struct.pack(e + "h", data_start))
    params += struct.pack("bb", 0, 0)
    psec = struct.pack("BBBB", 1, 0x50, nblocks, proc) + params
    psec = psec.ljust(nblocks * 512, b"\x00")
    hdr = bytearray(512)
    hdr[0], hdr[1] = 2, 0x50
    struct.pack_into(e + "hhhhh", hdr, 2, P, 0, 1, len(frames), 0)
    hdr[12:16] = fpack(scale)
    struct.pack_into(e + "hh", hdr, 16, data_start, 0)
    hdr[20:24] = fpack(rate)
    k = 1000.0 if units == "m" else 1.0
    data = bytearray()
    for fi, fr in enumerate(frames):
        for pi, p in enumerate(fr):
            res = 0.5 if residual is None else residual(fi, pi)
            if p is None:
                vals, res = (0.0, 0.0, 0.0), -1.0
            else:
                vals = tuple(c / k for c in p)
            if use_float:
                data += b"".join(fpack(v) for v in (*vals, res))
            else:
                data += struct.pack(e + "4h", *(int(round(v / scale)) for v in vals), -1 if res < 0 else 1)
    body = bytes(hdr) + psec
    body = body.ljust((data_start - 1) * 512, b"\x00") + bytes(data)
    return body + b"\x00" * ((-len(body)) % 512)


def write_csv(path, labels, frames, rate):
    with open(path, "w") as f:
        f.write("frame,time," + ",".join(f"{l}_x,{l}_y,{l}_z" for l in labels) + "\n")
        for i, fr in enumerate(frames):
            cells = []
            for p in fr:
                cells += ["nan"] * 3 if p is None else ["%.5f" % c for c in p]
            f.write(f"{i + 1},{i / rate:.6f}," + ",".join(cells) + "\n")


def resample(frames, src_rate, dst_rate):
    T = (len(frames) - 1) / src_rate
    out = []
    for f in range(int(math.floor(T * dst_rate + 1e-6)) + 1):
        x = f / dst_rate * src_rate
        f0 = min(int(x), len(frames) - 2)
        a = x - f0
        out.append([None if p0 is None else tuple((1 - a) * p0[c] + a * p1[c] for c in range(3))
                    for p0, p1 in zip(frames[f0], frames[f0 + 1])])
    return out


# ---- source: a small simulated session ----
src = os.path.join(W, "src.db")
p = run("db", "simulate", "--out", src, "--sentences", "2", "--seed", "11", "--no-build")
check(p.returncode == 0, "simulate the source session", p)
con = sqlite3.connect(src)
names = [r[0] for r in con.execute("SELECT name FROM markers ORDER BY idx")]
lost = [r[0] == 1 for r in con.execute("SELECT lost FROM markers ORDER BY idx")]
K = len(names)
takes = []
for tid, emo, sid, frames in con.execute("SELECT id, emotion, sentence_id, frames FROM takes ORDER BY id"):
    blob = con.execute("SELECT data FROM raw_frames WHERE take_id = ?", (tid,)).fetchone()[0]
    v = struct.unpack("<%df" % (frames * K * 3), blob)
    fr = [[None if lost[k] else tuple(v[(f * K + k) * 3:(f * K + k) * 3 + 3]) for k in range(K)] for f in range(frames)]
    text = con.execute("SELECT text FROM sentences WHERE id = ?", (sid,)).fetchone()[0]
    phones = list(con.execute("SELECT symbol, t0, t1 FROM alignments WHERE take_id = ? ORDER BY idx", (tid,)))
    takes.append(dict(id=tid, emotion=emo, text=text, frames=fr, phones=phones))
con.close()
check(len(takes) == 14, f"{len(takes)} source takes")
used_labels = [n for n, l in zip(names, lost) if not l]


def used(fr):
    return [[p for p, l in zip(f, lost) if not l] for f in fr]


specs, expect = [], {}
for i, t in enumerate(takes):
    base = os.path.join(W, f"take{i}")
    kind = i % 4
    if kind == 0:    # float C3D, Intel, 100 fps, with a TextGrid
        mk = base + ".c3d"
        open(mk, "wb").write(c3d_bytes(used_labels, used(t["frames"]), 100.0))
        al = base + ".TextGrid"
        ph = t["phones"]
        tg = ['File type = "ooTextFile"', 'Object class = "TextGrid"', "", "xmin = 0", f"xmax = {ph[-1][2]}",
              "tiers? <exists>", "size = 1", "item []:", "    item [1]:", '        class = "IntervalTier"',
              '        name = "phones"', "        xmin = 0", f"        xmax = {ph[-1][2]}",
              f"        intervals: size = {len(ph)}"]
        for j, (s, a, b) in enumerate(ph):
            tg += [f"        intervals [{j + 1}]:", f"            xmin = {a}", f"            xmax = {b}",
                   f'            text = "{s}"']
        open(al, "w").write("\n".join(tg) + "\n")
        specs.append(f"{t['emotion']}:{t['text']}:{mk}:{al}")
        expect[mk] = (t["frames"], 1e-4)
    elif kind == 1:  # scaled-integer C3D, MIPS byte order, 120 fps, in metres, JSON alignment
        mk = base + ".c3d"
        fr120 = resample(used(t["frames"]), 100.0, 120.0)
        open(mk, "wb").write(c3d_bytes(used_labels, fr120, 120.0, use_float=False, proc=86, units="m",
                                       scale=0.00001))
        al = base + ".json"
        json.dump({"phonemes": [{"symbol": s, "start": a, "end": b} for s, a, b in t["phones"] if s]}, open(al, "w"))
        specs.append(f"{t['emotion']}:{t['text']}:{mk}:{al}")
        expect[mk] = (None, 0.6)  # 100 -> 120 -> 100 fps: linear resampling of 0.1 mm noise
    elif kind == 2:  # CSV at 100 fps, no alignment: the TTS times it
        mk = base + ".csv"
        write_csv(mk, used_labels, used(t["frames"]), 100.0)
        specs.append(f"{t['emotion']}:{t['text']}:{mk}")
        expect[mk] = (t["frames"], 1e-4)
    else:            # float C3D, DEC (VAX floats) at 100 fps, labels in upper case, an extra marker
        mk = base + ".c3d"
        fr = [f + [(1.0, 2.0, 3.0)] for f in used(t["frames"])]
        open(mk, "wb").write(c3d_bytes([n.upper() for n in used_labels] + ["EXTRA"], fr, 100.0, proc=85))
        specs.append(f"{t['emotion']}:{t['text']}:{mk}")
        expect[mk] = (t["frames"], 1e-4)

imp = os.path.join(W, "imported.db")
p = run("db", "import", "--db", imp, *specs)
check(p.returncode == 0 and "imported 14 take(s)" in p.stdout, "import 14 takes (C3D float/int, Intel/MIPS, CSV)", p)
if p.returncode == 0:
    con = sqlite3.connect(imp)
    check(con.execute("SELECT count(*) FROM sentences").fetchone()[0] == 2, "takes of one sentence share its row")
    check(con.execute("SELECT value FROM meta WHERE key = 'fps'").fetchone()[0] == "100", "database at 100 fps")
    for tid, frames, source in con.execute("SELECT id, frames, source FROM takes"):
        blob = con.execute("SELECT data FROM raw_frames WHERE take_id = ?", (tid,)).fetchone()[0]
        v = struct.unpack("<%df" % (frames * K * 3), blob)
        ref, tol = expect[source]
        nph = con.execute("SELECT count(*) FROM alignments WHERE take_id = ?", (tid,)).fetchone()[0]
        check(nph > 3, f"{source}: {nph} phonemes")
        last = con.execute("SELECT max(t1) FROM alignments WHERE take_id = ?", (tid,)).fetchone()[0]
        check(abs(last - (frames - 1) / 100) < 1e-6, f"{source}: alignment ends at {last}, take at {(frames - 1) / 100}")
        if ref is None:  # 120 fps source: compare with the 100 fps original, resampling error only
            src_t = takes[[os.path.join(W, f"take{i}.c3d") for i in range(len(takes))].index(source)]
            ref = src_t["frames"]
            check(abs(frames - len(ref)) <= 1, f"{source}: {frames} frames after 120 -> 100 fps, source {len(ref)}")
        worst = 0.0
        for f in range(min(frames, len(ref))):
            for k in range(K):
                if lost[k]:
                    check(all(math.isnan(x) for x in v[(f * K + k) * 3:(f * K + k) * 3 + 3]), "lost marker NaN")
                    continue
                for c in range(3):
                    worst = max(worst, abs(v[(f * K + k) * 3 + c] - ref[f][k][c]))
        check(worst < tol, f"{source}: marker error {worst:.5f} mm (tolerance {tol})")
    con.close()
    p = run("db", "check", imp)
    check(p.returncode == 0, "db check on the imported database", p)
    p = run("db", "build", imp)
    check(p.returncode == 0 and "built:    yes" in p.stdout and "of the variance" in p.stdout, "db build on it", p)
    p = run("db", "info", imp)
    check(p.returncode == 0 and "source:   imported" in p.stdout, "db info names the source", p)
    g = os.path.join(W, "g.json")
    json.dump({"facegraph": 1, "nodes": {
        "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Well, hello."}},
        "expr": {"type": "fg.expression.sampler/1", "inputs": {"phonemes": "speech.phonemes"},
                 "params": {"database": imp, "emotion": "sad"}},
        "dump": {"type": "fg.probe/1", "inputs": {"in": "expr.motion"}, "params": {"path": "m"}}}}, open(g, "w"))
    p = run("run", g, "--out", "o", "--quiet")
    check(p.returncode == 0, "the sampler runs on the imported database", p)

# ---- bad input ----
t0 = takes[0]
good_mk = os.path.join(W, "take0.c3d")


def bad_import(name, spec, needle, db=None, extra=()):
    dbp = db or os.path.join(W, f"bad-{name}.db")
    before = open(dbp, "rb").read() if os.path.exists(dbp) else None
    p = run("db", "import", "--db", dbp, *extra, *spec)
    check(p.returncode == 2 and needle in p.stderr, f"{name}: exit 2 with '{needle}'", p)
    check("Sanitizer" not in p.stderr and "Segmentation" not in p.stderr, f"{name}: no crash", p)
    if before is None:
        check(not os.path.exists(dbp), f"{name}: no database left behind")
    else:
        check(open(dbp, "rb").read() == before, f"{name}: the database is unchanged")


fr = used(t0["frames"])
# A used marker missing from the file.
mk = os.path.join(W, "missing.c3d")
open(mk, "wb").write(c3d_bytes(used_labels[1:], [f[1:] for f in fr], 100.0))
bad_import("missing", [f"neutral:x:{mk}"], f"missing.c3d: no marker '{used_labels[0]}'")
# NaN frame in a float C3D (the sample is invalid) and a negative residual.
mk = os.path.join(W, "nan.c3d")
frn = [list(f) for f in fr]
frn[7][3] = (float("nan"),) * 3
open(mk, "wb").write(c3d_bytes(used_labels, frn, 100.0))
bad_import("nan", [f"neutral:x:{mk}"], f"nan.c3d: frame 8: marker '{used_labels[3]}' has no sample")
mk = os.path.join(W, "invalid.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr, 100.0, residual=lambda f, p: -1.0 if (f, p) == (12, 5) else 0.5))
bad_import("invalid", [f"neutral:x:{mk}"], f"invalid.c3d: frame 13: marker '{used_labels[5]}' has no sample")
# Truncated and non-C3D files.
raw = c3d_bytes(used_labels, fr, 100.0)
mk = os.path.join(W, "truncated.c3d")
open(mk, "wb").write(raw[:len(raw) // 2])
bad_import("truncated", [f"neutral:x:{mk}"], "truncated.c3d: truncated C3D file")
mk = os.path.join(W, "short-header.c3d")
open(mk, "wb").write(raw[:300])
bad_import("short-header", [f"neutral:x:{mk}"], "short-header.c3d: not a C3D file")
mk = os.path.join(W, "text.c3d")
open(mk, "w").write("hello, not a capture\n" * 50)
bad_import("text", [f"neutral:x:{mk}"], "text.c3d: not a C3D file")
mk = os.path.join(W, "garbage.c3d")
open(mk, "wb").write(bytes([2, 0x50]) + bytes((i * 37 + 11) % 256 for i in range(5000)))
bad_import("garbage", [f"neutral:x:{mk}"], "garbage.c3d:")
# CSV problems, reported with file:line.
mk = os.path.join(W, "bad.csv")
write_csv(mk, used_labels, fr[:20], 100.0)
lines = open(mk).read().splitlines()
cells = lines[5].split(",")
cells[4] = "oops"
lines[5] = ",".join(cells)
open(mk, "w").write("\n".join(lines) + "\n")
bad_import("csv-cell", [f"neutral:x:{mk}"], "bad.csv:6: column 5: expected a number, got 'oops'")
mk = os.path.join(W, "notime.csv")
open(mk, "w").write("a_x,a_y,a_z\n1,2,3\n")
bad_import("csv-time", [f"neutral:x:{mk}"], "notime.csv:1: no 'time' column")
mk = os.path.join(W, "gap.csv")
write_csv(mk, used_labels, [fr[i] for i in range(30) if i != 10], 100.0)
lines = open(mk).read().splitlines()
fixed = [lines[0]] + [",".join([str(i + 1), "%.6f" % ((i if i < 10 else i + 1) / 100)] + l.split(",")[2:])
                      for i, l in enumerate(lines[1:])]
open(mk, "w").write("\n".join(fixed) + "\n")
bad_import("csv-gap", [f"neutral:x:{mk}"], "not uniformly sampled")
# Take specs and options.
bad_import("emotion", [f"joyful:x:{good_mk}"], "unknown emotion 'joyful'")
bad_import("ambiguous", [f"s:x:{good_mk}"], "unknown emotion 's'")  # sad or surprised
# An emotion as people type it: case ignored, or a unique prefix.
p = run("db", "import", "--db", os.path.join(W, "typed.db"), f"Disgust:{t0['text']}:{good_mk}",
        f"HAPPY:{t0['text']}:{good_mk}")
check(p.returncode == 0, "import 'Disgust' and 'HAPPY'", p)
p = run("db", "info", os.path.join(W, "typed.db"))
rows = {l.split()[0]: l.split()[1] for l in p.stdout.splitlines()[7:]}
check(rows.get("disgusted") == "1" and rows.get("happy") == "1", f"imported as disgusted and happy: {rows}", p)
bad_import("spec", [good_mk], "expected EMOTION:SENTENCE:MARKERS")
bad_import("type", [f"happy:x:{os.path.join(W, 'take0.TextGrid')}x"], "unknown marker file type")
bad_import("lostname", [f"happy:x:{good_mk}"], "--lost: no marker 'nose_q_9'", extra=["--lost", "nose_q_9"])
# A failed take in a batch adds nothing to an existing database.
p = run("db", "import", "--db", os.path.join(W, "batch.db"), f"neutral:{t0['text']}:{good_mk}")
check(p.returncode == 0, "import one take", p)
bad_import("batch", [f"happy:{t0['text']}:{good_mk}", f"sad:x:{os.path.join(W, 'nan.c3d')}"], "nan.c3d: frame 8",
           db=os.path.join(W, "batch.db"))
# Memory bugs of the C3D reader.  A name length byte of 0x80 (-128: a locked
# parameter of 128 characters) is legal and read like any other.
body = struct.pack("bb", 2, 0) + struct.pack("<h", 1) + b"\x00"
mk = os.path.join(W, "name128.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr, 100.0, extra=bytes([0x80, 1]) + b"N" * 128 +
                               struct.pack("<h", len(body) + 2) + body))
p = run("db", "import", "--db", os.path.join(W, "name128.db"), f"neutral:x:{mk}")
check(p.returncode == 0 and "Sanitizer" not in p.stderr, "a C3D parameter name of 128 characters (length byte 0x80)", p)
# A one-frame take (it was resampled from past its end) and one too short
# for two frames at the database's rate.
mk = os.path.join(W, "oneframe.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr[:1], 100.0))
bad_import("c3d-one-frame", [f"neutral:x:{mk}"], "oneframe.c3d: 1 frame(s): a take needs at least 2")
mk = os.path.join(W, "oneframe.csv")
write_csv(mk, used_labels, fr[:1], 100.0)
bad_import("csv-one-frame", [f"neutral:x:{mk}"], "oneframe.csv: 1 data row(s) (a take needs at least 2)")
mk = os.path.join(W, "blink.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr[:2], 1000.0))
bad_import("c3d-blink", [f"neutral:x:{mk}"], "blink.c3d: 2 frames at 1000 fps last 0.0010 s: less than 2 frames at "
           "the database's 100 fps")
# Samples no capture makes are refused where they are read (frame and
# marker), even on a marker the layout does not use; a NaN coordinate is a
# gap, as is a negative residual.
for name, val in (("inf", float("inf")), ("huge", 1e30), ("far", 1.5e5)):
    mk = os.path.join(W, f"{name}.c3d")
    frb = [list(f) + [(1.0, 2.0, 3.0)] for f in fr]
    frb[4][2] = (1.0, val, 3.0)
    frb[6][-1] = (val, 2.0, 3.0)
    open(mk, "wb").write(c3d_bytes(used_labels + ["EXTRA"], frb, 100.0, scale=-1.0))
    bad_import(f"c3d-{name}", [f"neutral:x:{mk}"], f"{name}.c3d: frame 5, marker '{used_labels[2]}': y = {val:g} mm "
               "is outside +-100000 mm")
    frb[4][2] = fr[4][2]
    open(mk, "wb").write(c3d_bytes(used_labels + ["EXTRA"], frb, 100.0, scale=-1.0))
    bad_import(f"c3d-{name}-unused", [f"neutral:x:{mk}"], f"{name}.c3d: frame 7, marker 'EXTRA': x = {val:g} mm")
mk = os.path.join(W, "scale.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr, 100.0, use_float=False, scale=0.01)
                     .replace(struct.pack("<f", 0.01), struct.pack("<f", 1e30)))
bad_import("c3d-int-scale", [f"neutral:x:{mk}"], "scale.c3d: frame 1, marker ")
mk = os.path.join(W, "nanres.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr, 100.0, residual=lambda f, p: float("nan") if (f, p) == (2, 4) else 0.5))
bad_import("c3d-nan-residual", [f"neutral:x:{mk}"], f"nanres.c3d: frame 3, marker '{used_labels[4]}': the residual "
           "word is not a number")
for name, rate, needle in (("slow", 5.0, "5 frames per second (expected 10..10000)"),
                           ("fast", 50000.0, "50000 frames per second (expected 10..10000)")):
    mk = os.path.join(W, f"{name}.c3d")
    open(mk, "wb").write(c3d_bytes(used_labels, fr, rate))
    bad_import(f"c3d-rate-{name}", [f"neutral:x:{mk}"], f"{name}.c3d: {needle}")
# The same in CSV (file:row: column), and cells that would shift the
# columns after them.
for name, cell, needle in (("inf", "inf", "'inf' is not a finite number"), ("nan-sign", "-nan", "'-nan' is not a finite number"),
                           ("huge", "1e30", "coordinate 1e+30 mm is outside +-100000 mm"),
                           ("overflow", "1e999", "'1e999' is not a finite number")):
    mk = os.path.join(W, f"{name}.csv")
    write_csv(mk, used_labels, fr[:20], 100.0)
    lines = open(mk).read().splitlines()
    cells = lines[5].split(",")
    cells[7] = cell
    lines[5] = ",".join(cells)
    open(mk, "w").write("\n".join(lines) + "\n")
    bad_import(f"csv-{name}", [f"neutral:x:{mk}"], f"{name}.csv:6: column 8: {needle}")
mk = os.path.join(W, "extra.csv")
write_csv(mk, used_labels, fr[:20], 100.0)
lines = open(mk).read().splitlines()
ncol = len(lines[0].split(","))
cells = lines[6].split(",")
cells.insert(9, cells[9])  # a stray cell: every later one moves a column right
lines[6] = ",".join(cells)
open(mk, "w").write("\n".join(lines) + "\n")
bad_import("csv-extra-cell", [f"neutral:x:{mk}"], f"extra.csv:7: column {ncol + 1}: an extra cell '{cells[-1]}' "
           f"(the header has {ncol} columns)")
cells = lines[6].split(",")[:ncol - 1]
lines[6] = ",".join(cells)
open(mk, "w").write("\n".join(lines) + "\n")
bad_import("csv-short-row", [f"neutral:x:{mk}"], f"extra.csv:7: column {ncol}: missing (the row has {ncol - 1} cells")
mk = os.path.join(W, "dup.csv")
write_csv(mk, used_labels, fr[:20], 100.0)
lines = open(mk).read().splitlines()
hdr = lines[0].split(",")
hdr[5] = hdr[2]
lines[0] = ",".join(hdr)
open(mk, "w").write("\n".join(lines) + "\n")
bad_import("csv-dup-column", [f"neutral:x:{mk}"], f"dup.csv:1: column 6: '{hdr[2]}' repeats column 3")
mk = os.path.join(W, "noaxis.csv")
write_csv(mk, used_labels, fr[:20], 100.0)
lines = [",".join(c for i, c in enumerate(l.split(",")) if i != 4) for l in open(mk).read().splitlines()]
open(mk, "w").write("\n".join(lines) + "\n")
bad_import("csv-no-axis", [f"neutral:x:{mk}"], f"noaxis.csv:1: marker '{used_labels[0]}' has no '{used_labels[0]}_z' column")
mk = os.path.join(W, "twice.csv")
write_csv(mk, used_labels + [used_labels[3].upper()], [f + [f[3]] for f in fr[:20]], 100.0)
bad_import("csv-marker-twice", [f"neutral:x:{mk}"], f"twice.csv: marker '{used_labels[3]}' is there twice")

# Text from the file is quoted without control bytes (one-line messages).
mk = os.path.join(W, "ctl.c3d")
frb = [list(f) + [(1.0, 2.0, 3.0)] for f in fr]
frb[6][-1] = (1e30, 2.0, 3.0)
open(mk, "wb").write(c3d_bytes(used_labels + ["EX\nTRA\x1b"], frb, 100.0))
bad_import("c3d-control-label", [f"neutral:x:{mk}"], "ctl.c3d: frame 7, marker 'EX?TRA?': x = 1e+30 mm")
mk = os.path.join(W, "ctl.csv")
write_csv(mk, used_labels, fr[:20], 100.0)
lines = open(mk).read().splitlines()
cells = lines[3].split(",")
cells[4] = "1\x1b[2J\r2"
lines[3] = ",".join(cells)
open(mk, "w", newline="").write("\n".join(lines) + "\n")
bad_import("csv-control-cell", [f"neutral:x:{mk}"], "ctl.csv:4: column 5: expected a number, got '1?[2J?2'")

# Capture files are regular files: a FIFO would block the import forever.
for ext in ("c3d", "csv"):
    mk = os.path.join(W, f"fifo.{ext}")
    os.mkfifo(mk)
    bad_import(f"{ext}-fifo", [f"neutral:x:{mk}"], f"fifo.{ext}: not a regular file")
    os.remove(mk)
mk = os.path.join(W, "dir.csv")
os.mkdir(mk)
bad_import("csv-directory", [f"neutral:x:{mk}"], "dir.csv: not a regular file")

# A wide header is read in n log n (its columns were matched pairwise).
mk = os.path.join(W, "wide.csv")
nw = 60000
with open(mk, "w") as f:
    f.write("time," + ",".join(f"m{i}_{a}" for i in range(nw) for a in "xyz") + "\n")
    for r in range(2):
        f.write(f"{r / 100}," + ",".join(["1"] * (3 * nw)) + "\n")
t_wide = time.monotonic()
bad_import("csv-wide", [f"neutral:x:{mk}"], f"wide.csv: no marker '{names[0]}'")
t_wide = time.monotonic() - t_wide
check(t_wide < 20, f"a {3 * nw}-column CSV refused in {t_wide:.1f} s (at most 20)")

# A database whose rate is not a sane number (NaN sized the resampled take).
for bad_fps in ("nan", "1e9", "100x"):
    dbp = os.path.join(W, "badfps.db")
    shutil.copy(os.path.join(W, "batch.db"), dbp)
    con = sqlite3.connect(dbp)
    con.execute("UPDATE meta SET value = ? WHERE key = 'fps'", (bad_fps,))
    con.commit()
    con.close()
    bad_import(f"db-fps-{bad_fps}", [f"neutral:x:{good_mk}"], f"badfps.db: bad fps '{bad_fps}' in the database's meta",
               db=dbp)

# Takes shorter than one patch import fine; the sampler says why it cannot use them.
short = os.path.join(W, "short.db")
mk = os.path.join(W, "short.c3d")
open(mk, "wb").write(c3d_bytes(used_labels, fr[:20], 100.0))
p = run("db", "import", "--db", short, f"neutral:short line:{mk}", f"happy:short line:{mk}")
check(p.returncode == 0, "import two 20-frame takes", p)
p = run("db", "build", short)
check(p.returncode == 0, "build the short database", p)
g = os.path.join(W, "short.json")
json.dump({"facegraph": 1, "nodes": {
    "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Hi."}},
    "expr": {"type": "fg.expression.sampler/1", "inputs": {"phonemes": "speech.phonemes"},
             "params": {"database": short, "emotion": "happy"}},
    "dump": {"type": "fg.probe/1", "inputs": {"in": "expr.motion"}, "params": {"path": "m"}}}}, open(g, "w"))
p = run("run", g, "--out", "os", "--quiet")
check(p.returncode != 0 and "no take is as long as one patch (30 frames; the longest of 1 takes has 20)" in p.stderr,
      "sampler on takes shorter than a patch", p)

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("ok")
