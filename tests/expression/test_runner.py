#!/usr/bin/env python3
"""Expression stages end to end through the runner: `facegraph db`, the
sampler (patch rules re-checked from the debug `patches` output against the
database itself), determinism, the intensity curve, and bad input — each a
clear error with exit 2, never a crash; reading never modifies the file."""
import argparse, hashlib, json, math, os, shutil, sqlite3, struct, subprocess, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--runner", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--plugins", required=True)
ap.add_argument("--default-db", action="store_true", help="also build the default database (slow)")
o = ap.parse_args()
shutil.rmtree(o.work, ignore_errors=True)
os.makedirs(o.work)
failures = []
ENV = dict(os.environ, FACEGRAPH_PLUGIN_PATH=o.plugins, FACEGRAPH_CACHE_DIR=os.path.join(o.work, "cache"))


def check(cond, what, p=None):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
        if p is not None:
            print("  exit", p.returncode, "\n  stdout:", p.stdout[-1500:], "\n  stderr:", p.stderr[-1500:])


def run(*argv, env=None):
    return subprocess.run([o.runner] + list(argv), capture_output=True, text=True, env=env or ENV, cwd=o.work,
                          timeout=170)


def npy(path):
    b = open(path, "rb").read()
    hlen = struct.unpack("<H", b[8:10])[0]
    import ast
    h = ast.literal_eval(b[10:10 + hlen].decode("latin1"))
    n = 1
    for s in h["shape"]:
        n *= s
    return h["shape"], list(struct.unpack("<%df" % n, b[10 + hlen:])), b


def graph(name, nodes):
    path = os.path.join(o.work, name)
    json.dump({"facegraph": 1, "name": name, "nodes": nodes}, open(path, "w"), indent=1)
    return path


def sampler_graph(name, db, emotion="happy", seed=7, extra=None, text="Hello there, how are you today?",
                  use_audio=False, curve=None):
    p = {"database": db, "emotion": emotion, "seed": seed}
    p.update(extra or {})
    nodes = {
        "speech": {"type": "fg.tts.espeak/1", "params": {"text": text}},
        "expr": {"type": "fg.expression.sampler/1",
                 "inputs": {"audio": "speech.audio"} if use_audio else {"phonemes": "speech.phonemes"}, "params": p},
        "dump": {"type": "fg.probe/1", "inputs": {"in": "expr.motion"}, "params": {"path": "motion"}},
        "dumpp": {"type": "fg.probe/1", "inputs": {"in": "expr.patches"}, "params": {"path": "patches"}},
        "dumpph": {"type": "fg.probe/1", "inputs": {"in": "speech.phonemes"}, "params": {"path": "phonemes"}},
    }
    if curve is not None:
        nodes["inten"] = {"type": "fg.intensity.curve/1", "inputs": {"motion": "expr.motion"}, "params": {"curve": curve}}
        nodes["dumpi"] = {"type": "fg.probe/1", "inputs": {"in": "inten.motion"}, "params": {"path": "scaled"}}
        nodes["dumpc"] = {"type": "fg.probe/1", "inputs": {"in": "inten.curve"}, "params": {"path": "curve"}}
    return graph(name, nodes)


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest(), os.stat(path).st_mtime_ns


# ---- db simulate / info / check ----
db = os.path.join(o.work, "small.db")
p = run("db", "simulate", "--out", db, "--sentences", "5", "--seed", "5")
check(p.returncode == 0 and os.path.exists(db), "db simulate", p)
check("built:    yes" in p.stdout and "happy" in p.stdout and "of the variance" in p.stdout, "simulate prints info", p)
p = run("db", "check", db)
check(p.returncode == 0 and p.stdout.strip().endswith(": ok"), "db check on a good database", p)
p = run("db", "simulate", "--out", db)
check(p.returncode == 2 and "already exists" in p.stderr, "simulate refuses to overwrite", p)
p = run("db", "simulate", "--out", os.path.join(o.work, "x.db"), "--sentences", "zero")
check(p.returncode == 2 and "--sentences: expected 1..100000, got 'zero'" in p.stderr, "bad --sentences", p)
p = run("db", "frobnicate")
check(p.returncode == 2 and "unknown subcommand 'frobnicate'" in p.stderr, "unknown subcommand", p)

con = sqlite3.connect(db)
take_rows = {r[0]: (r[1], r[2]) for r in con.execute("SELECT id, emotion, frames FROM takes")}
coeffs = {}
for tid, frames, dims, blob in con.execute("SELECT take_id, frames, dims, data FROM coeffs"):
    coeffs[tid] = [struct.unpack_from("<5f", blob, 20 * f) for f in range(frames)]
con.close()
before = digest(db)

# ---- the sampler ----
T = None
g = sampler_graph("happy.json", db, curve={"keys": [[0, 0], [0.5, 1], [1.2, 0.3]], "interp": "monotone"})
p = run("run", g, "--out", "o1", "--quiet")
check(p.returncode == 0, "sampler graph runs", p)
if p.returncode == 0:
    shp, W, wbytes = npy(os.path.join(o.work, "o1", "motion.weights.npy"))
    sshape, S, _ = npy(os.path.join(o.work, "o1", "motion.shapes.npy"))
    meta = json.load(open(os.path.join(o.work, "o1", "motion.json")))
    ph = json.load(open(os.path.join(o.work, "o1", "phonemes.json")))
    T = ph["duration"]
    F = math.floor(T * 100) + 1
    check(shp == (F, 6), f"weights shape {shp}, expected ({F}, 6) for T = {T}")
    check(sshape == (6, 309) and meta["space"] == "markers", f"shapes {sshape}, space {meta.get('space')}")
    check(all(W[f * 6 + 5] == 1.0 for f in range(F)), "mean shape has weight 1 in every frame")
    # Lost markers have zero rows in every shape.
    con = sqlite3.connect(db)
    lost = [r[0] for r in con.execute("SELECT idx FROM markers WHERE lost = 1")]
    con.close()
    check(len(lost) == 11 and all(S[j * 309 + 3 * k + c] == 0 for j in range(6) for k in lost for c in range(3)),
          "lost markers are zero in every shape")
    # Patches: exactly the rules, checked against the database's sequences.
    pshape, P, _ = npy(os.path.join(o.work, "o1", "patches.npy"))
    rows = [P[i * 6:(i + 1) * 6] for i in range(pshape[0])]
    check(pshape[1] == 6 and len(rows) == 1 + math.ceil((F - 30) / 25), f"{len(rows)} patches for {F} frames")
    out = [[W[f * 6 + j] for j in range(5)] for f in range(F)]
    maxstep_db = max(math.dist(seq[f], seq[f - 1]) for seq in coeffs.values() for f in range(1, len(seq)))
    for i, (start, tid, src, matches, fallback, dist) in enumerate(rows):
        tid, start, src = int(tid), int(start), int(src)
        check(take_rows[tid][0] == "happy", f"patch {i} from take {tid} of emotion {take_rows[tid][0]}")
        seq = coeffs[tid]
        check(src + 30 <= len(seq), f"patch {i} crosses the end of take {tid}")
        check(start == (0 if i == 0 else 5 + 25 * (i - 1) + 20), f"patch {i} starts at {start}")
        # Frames between the boundary zones (this patch's first 5, cross-faded
        # with the output before, and its last 5, cross-faded with the next
        # patch) are the take's frames, unchanged.
        lo = 0 if i == 0 else start + 5
        hi = start + 30 - (5 if i + 1 < len(rows) else 0)
        for f in range(lo, min(hi, F)):
            if any(abs(out[f][j] - seq[src + f - start][j]) > 1e-6 for j in range(5)):
                check(False, f"patch {i} frame {f} differs from take {tid} frame {src + f - start}")
                break
        if i > 0:
            check((dist < 0.1) == (fallback == 0) and (matches > 0) == (fallback == 0),
                  f"patch {i}: distance {dist}, matches {matches}, fallback {fallback}")
    maxstep = max(math.dist(out[f], out[f - 1]) for f in range(1, F))
    check(maxstep <= maxstep_db, f"largest frame-to-frame change {maxstep:.4f} vs database {maxstep_db:.4f}")
    # Intensity: scaled = curve × weights, curve in [0, 2] and through its keys.
    cshape, C, _ = npy(os.path.join(o.work, "o1", "curve.npy"))
    _, Wi, _ = npy(os.path.join(o.work, "o1", "scaled.weights.npy"))
    check(cshape == (F, 1) and all(0 <= c <= 2 for c in C), "curve in [0, 2]")
    check(C[0] == 0 and abs(C[50] - 1) < 1e-6 and abs(C[120] - 0.3) < 1e-6, f"curve keys: {C[0]} {C[50]} {C[120]}")
    check(all(abs(Wi[f * 6 + j] - C[f] * W[f * 6 + j]) <= 1e-6 * (1 + abs(W[f * 6 + j])) for f in range(F)
              for j in range(6)), "intensity scales every weight")
    # Same seed: byte-identical; another seed: different; audio gives the same T.
    p = run("run", g, "--out", "o2", "--quiet")
    check(p.returncode == 0 and open(os.path.join(o.work, "o2", "motion.weights.npy"), "rb").read() == wbytes,
          "same seed, byte-identical motion", p)
    p = run("run", sampler_graph("seed8.json", db, seed=8), "--out", "o3", "--quiet")
    check(p.returncode == 0 and open(os.path.join(o.work, "o3", "motion.weights.npy"), "rb").read() != wbytes,
          "another seed, other motion", p)
    p = run("run", sampler_graph("audio.json", db, use_audio=True), "--out", "o4", "--quiet")
    check(p.returncode == 0 and npy(os.path.join(o.work, "o4", "motion.weights.npy"))[0] == (F, 6),
          "audio input gives the same duration", p)
    p = run("run", sampler_graph("fps.json", db, extra={"fps": 50}), "--out", "o5", "--quiet")
    check(p.returncode == 0 and npy(os.path.join(o.work, "o5", "motion.weights.npy"))[0] == (math.floor(T * 50) + 1, 6),
          "fps 50 resamples", p)
    # Neutral: zero expression motion.
    p = run("run", sampler_graph("neutral.json", db, emotion="neutral"), "--out", "o6", "--quiet")
    if p.returncode == 0:
        _, Sn, _ = npy(os.path.join(o.work, "o6", "motion.shapes.npy"))
        check(all(v == 0 for v in Sn), "neutral shapes are zero")
    check(p.returncode == 0, "neutral runs", p)
    # Tolerance 0: nothing matches, every patch after the first is the closest.
    p = run("run", sampler_graph("tol0.json", db, extra={"tolerance": 0}), "--out", "o7", "--quiet")
    if p.returncode == 0:
        pshape, P, _ = npy(os.path.join(o.work, "o7", "patches.npy"))
        check(all(P[i * 6 + 4] == 1 and P[i * 6 + 3] == 0 for i in range(1, pshape[0])), "tolerance 0: all fallbacks")
    check(p.returncode == 0, "tolerance 0 runs", p)

# ---- one database, opened once per process ----
# A graph's samplers (and their validate()) share one read-only connection
# to the file they read: it is opened once per process, and each node makes
# the motion it makes alone (byte for byte).
if T is not None:
    nodes = {"speech": {"type": "fg.tts.espeak/1", "params": {"text": "Hello there, how are you today?"}}}
    for k, (emotion, seed) in enumerate((("happy", 7), ("happy", 8), ("neutral", 7))):
        nodes[f"e{k}"] = {"type": "fg.expression.sampler/1", "inputs": {"phonemes": "speech.phonemes"},
                          "params": {"database": db, "emotion": emotion, "seed": seed}}
        nodes[f"d{k}"] = {"type": "fg.probe/1", "inputs": {"in": f"e{k}.motion"}, "params": {"path": f"m{k}"}}
    g3 = graph("three.json", nodes)
    p = run("run", g3, "--out", "o-three", "--quiet", "--no-cache")
    check(p.returncode == 0, "three samplers on one database run", p)
    if p.returncode == 0:
        for k, single in enumerate(("o1", "o3", "o6")):
            mine = open(os.path.join(o.work, "o-three", f"m{k}.weights.npy"), "rb").read()
            alone = open(os.path.join(o.work, single, "motion.weights.npy"), "rb").read()
            check(mine == alone, f"sampler {k} of three: the motion it makes alone ({single})")
    if shutil.which("strace"):
        trace = os.path.join(o.work, "three.strace")
        tenv = dict(ENV, ASAN_OPTIONS=os.environ.get("ASAN_OPTIONS", "") + ":detect_leaks=0")  # no LSan under ptrace
        p = subprocess.run(["strace", "-f", "-qq", "-e", "trace=openat", "-o", trace, o.runner, "run", g3, "--out",
                            "o-three-traced", "--quiet", "--no-cache"], capture_output=True, text=True, env=tenv,
                           cwd=o.work, timeout=170)
        opens = [ln for ln in open(trace) if f'"{db}",' in ln and "ENOENT" not in ln] if p.returncode == 0 else []
        check(p.returncode == 0 and len(opens) == 1,
              f"three samplers and their validate() open the database once, not {len(opens)} times", p)
    else:
        print("note: strace not found: the count of opens is not checked")

for cmd in ("info", "check"):
    p = run("db", cmd, db)
    check(p.returncode == 0, f"db {cmd} after sampling", p)
check(digest(db) == before, "reading the database (sampler, db info, db check) never modifies it (bytes and mtime)")


# ---- bad input: a clear message naming the node and the file, never a crash ----
# The sampler's validate() opens the database read-only, so what is wrong
# with the file (missing, not SQLite, damaged, another schema, not built,
# without the emotion) is invalid input: exit 2 before anything runs, one
# line naming the graph position and the param.  What only reading the
# arrays shows is a stage failure (exit 1).
def expect_error(name, dbpath, needle, code=1, param="database", **kw):
    g = sampler_graph(name + ".json", dbpath, **kw)
    p = run("run", g, "--out", "err-" + name, "--quiet")
    where = f"nodes.expr.params.{param}: " if code == 2 else "node 'expr' (fg.expression.sampler/1)"
    check(p.returncode == code and needle in p.stderr and where in p.stderr, f"{name}: exit {code} with '{needle}'", p)
    if code == 2:
        check(len(p.stderr.strip().splitlines()) == 1 and p.stderr.startswith(g + ":"),
              f"{name}: one line starting with the graph file's position", p)
        p2 = run("validate", g)
        check(p2.returncode == 2 and needle in p2.stderr and where in p2.stderr, f"{name}: validate exits 2", p2)
    check(not os.path.exists(os.path.join(o.work, "err-" + name, "motion.weights.npy")), f"{name}: no output", p)
    check("Sanitizer" not in p.stderr and "Segmentation" not in p.stderr, f"{name}: no crash", p)


raw = open(db, "rb").read()
corrupt = os.path.join(o.work, "corrupt.db")
open(corrupt, "wb").write(raw[:100] + bytes((b * 7 + 13) % 256 for b in raw[100:4096]) + raw[4096:])
trunc = os.path.join(o.work, "truncated.db")
open(trunc, "wb").write(raw[:len(raw) // 3])
garbage = os.path.join(o.work, "garbage.db")
open(garbage, "wb").write(b"this is not a database at all\n" * 100)
other = os.path.join(o.work, "other.db")
c = sqlite3.connect(other)
c.execute("CREATE TABLE things(x)")
c.commit()
c.close()
future = os.path.join(o.work, "future.db")
shutil.copy(db, future)
c = sqlite3.connect(future)
c.execute("PRAGMA user_version = 7")
c.commit()
c.close()
nosad = os.path.join(o.work, "nosad.db")
shutil.copy(db, nosad)
c = sqlite3.connect(nosad)
# Without its sad takes, then rebuilt: a build records the takes it read,
# and one whose takes were deleted afterwards is refused as stale.
for table in ("alignments", "raw_frames", "sim_truth"):
    c.execute(f"DELETE FROM {table} WHERE take_id IN (SELECT id FROM takes WHERE emotion = 'sad')")
c.execute("DELETE FROM takes WHERE emotion = 'sad'")
c.commit()
c.close()
p = run("db", "build", nosad)
check(p.returncode == 0, "build a database without sad takes", p)
unbuilt = os.path.join(o.work, "unbuilt.db")
p = run("db", "simulate", "--out", unbuilt, "--sentences", "2", "--no-build")
check(p.returncode == 0 and "built:    no" in p.stdout, "simulate --no-build", p)

# A database from before the sampler's stored index (schema 1): refused by
# readers with the way out, upgraded and rebuilt by `db build`.
old1 = os.path.join(o.work, "schema1.db")
shutil.copy(db, old1)
c = sqlite3.connect(old1)
c.execute("DROP TABLE sampler")
c.execute("PRAGMA user_version = 1")
c.commit()
c.close()
# Schema 2 as first released (3bd3a7c): a sampler table without
# bucket_items.  Readers refuse it the same way (not a raw SQL error at
# process()); `db build` makes the table anew.
old2 = os.path.join(o.work, "schema2.db")
shutil.copy(db, old2)
c = sqlite3.connect(old2)
c.execute("DROP TABLE sampler")
c.execute("CREATE TABLE sampler(emotion INTEGER PRIMARY KEY, patch INTEGER NOT NULL, boundary INTEGER NOT NULL,"
          " take_count INTEGER NOT NULL, frames INTEGER NOT NULL, candidates INTEGER NOT NULL, takes BLOB NOT NULL,"
          " coeffs BLOB NOT NULL, candidate_order BLOB NOT NULL)")
c.execute("PRAGMA user_version = 2")
c.commit()
c.close()
# A damaged sampler row claiming 1e8 frames: refused from the blobs'
# lengths before anything is allocated for it (under a 1 GiB address-space
# limit where the sanitizers allow one, else ASan's allocation cap).
huge = os.path.join(o.work, "hugerow.db")
shutil.copy(db, huge)
c = sqlite3.connect(huge)
c.execute("UPDATE sampler SET frames = 100000000 WHERE emotion = 1")
c.commit()
c.close()
noidx = os.path.join(o.work, "noindex.db")
shutil.copy(db, noidx)
c = sqlite3.connect(noidx)
c.execute("DELETE FROM sampler WHERE emotion = 1")
c.commit()
c.close()
badorder = os.path.join(o.work, "badorder.db")
shutil.copy(db, badorder)
c = sqlite3.connect(badorder)
blob = bytearray(c.execute("SELECT candidate_order FROM sampler WHERE emotion = 1").fetchone()[0])
blob[40:44], blob[80:84] = blob[80:84], blob[40:44]  # two entries swapped
c.execute("UPDATE sampler SET candidate_order = ? WHERE emotion = 1", (bytes(blob),))
c.commit()
c.close()
badfps = os.path.join(o.work, "badfps.db")
shutil.copy(db, badfps)
c = sqlite3.connect(badfps)
c.execute("UPDATE meta SET value = '100x' WHERE key = 'fps'")
c.commit()
c.close()

for name, path, needle in [("corrupt", corrupt, "corrupt.db"), ("truncated", trunc, "truncated.db"),
                           ("garbage", garbage, "not a readable SQLite database"),
                           ("other", other, "not a facegraph expression database (no table 'meta')"),
                           ("future", future, "schema version 7, this facegraph reads version 3"),
                           ("schema1", old1, "schema version 1, made by an older facegraph (this one reads version 3):"
                                             " rebuild it with 'facegraph db build"),
                           ("schema2", old2, "schema version 2, made by an older facegraph (this one reads version 3):"
                                             " rebuild it with 'facegraph db build"),
                           ("unbuilt", unbuilt, "not built (no PCA models); run 'facegraph db build")]:
    expect_error(name, path, needle, code=2)
expect_error("noindex", noidx, "has no sampler index for emotion 'happy'; rebuild it with 'facegraph db build",
             code=2, param="emotion")
expect_error("badorder", badorder, "stored candidate order is wrong at entry")
expect_error("badfps", badfps, "bad fps '100x' in meta")
sanitized = b"libasan" in open(o.runner, "rb").read()


def limit_memory():
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))


henv = dict(ENV, ASAN_OPTIONS=os.environ.get("ASAN_OPTIONS", "") + ":allocator_may_return_null=1:max_allocation_size_mb=1024")
p = subprocess.run([o.runner, "run", sampler_graph("hugerow.json", huge), "--out", "err-huge", "--quiet", "--no-cache"],
                   capture_output=True, text=True, env=henv, cwd=o.work, timeout=170,
                   preexec_fn=None if sanitized else limit_memory)
check(p.returncode == 1 and "sampler index of 'happy': coeffs has" in p.stderr and "expected 2000000000" in p.stderr,
      "a sampler row claiming 1e8 frames: refused by its blob's length, no huge allocation", p)
p = run("db", "check", badorder)
check(p.returncode == 2 and "sampler 'happy': stored candidate order is wrong" in p.stderr, "db check finds a bad order", p)
p = run("db", "check", noidx)
check(p.returncode == 2 and "model 'happy' has no sampler index" in p.stderr, "db check finds a missing index", p)
# An order made for another index grid (an older facegraph): indexed at
# open instead, the same motion; db check says so.
othergrid = os.path.join(o.work, "othergrid.db")
shutil.copy(db, othergrid)
c = sqlite3.connect(othergrid)
c.execute("UPDATE sampler SET bucket_items = 8")
c.commit()
c.close()
p = run("run", sampler_graph("othergrid.json", othergrid), "--out", "o10", "--quiet")
check(p.returncode == 0 and open(os.path.join(o.work, "o10", "motion.weights.npy"), "rb").read() == wbytes,
      "an order for another grid: indexed at open, the same motion", p)
p = run("db", "check", othergrid)
check(p.returncode == 2 and "order made for 8 candidates per bucket" in p.stderr, "db check names the other grid", p)
# Another patch or boundary than the stored index's: indexed at open, same rules.
p = run("run", sampler_graph("p20.json", db, extra={"patch_frames": 20, "boundary_frames": 4}), "--out", "o8", "--quiet")
if p.returncode == 0:
    pshape, P, _ = npy(os.path.join(o.work, "o8", "patches.npy"))
    check(all(int(P[i * 6]) == (0 if i == 0 else 16 * i) for i in range(pshape[0])), "patch 20 / boundary 4 seams")
check(p.returncode == 0, "patch 20 / boundary 4 runs", p)
for v, path in ((1, old1), (2, old2)):
    p = run("db", "build", path)
    check(p.returncode == 0 and "built:    yes" in p.stdout, f"db build upgrades a schema-{v} database", p)
    p = run("db", "check", path)
    check(p.returncode == 0, f"the upgraded schema-{v} database checks", p)
    p = run("run", sampler_graph(f"upgraded{v}.json", path), "--out", f"o9-{v}", "--quiet")
    check(p.returncode == 0 and open(os.path.join(o.work, f"o9-{v}", "motion.weights.npy"), "rb").read() == wbytes,
          f"the upgraded schema-{v} database samples the same motion", p)
    c = sqlite3.connect(path)
    ver = c.execute("PRAGMA user_version").fetchone()[0]
    cols = [r[1] for r in c.execute("PRAGMA table_info(sampler)")]
    c.close()
    check(ver == 3 and "bucket_items" in cols, f"schema-{v} upgraded to 3 (version {ver}, columns {cols})")
# A database path that does not exist is caught when the graph is validated.
p = run("run", sampler_graph("missing.json", os.path.join(o.work, "nope.db")), "--out", "err-missing", "--quiet")
check(p.returncode == 2 and "nodes.expr.params.database: cannot read" in p.stderr and "nope.db" in p.stderr,
      "missing database: exit 2 naming the param", p)
# Paths too long for the sampler's buffers are refused, never shortened
# (a shortened path names another file): a database that exists at such a
# path, and a cache dir too long for the default database's name.
deep = o.work
while len(deep) < 1300:
    deep = os.path.join(deep, "d" * 200)
os.makedirs(deep, exist_ok=True)
long_db = os.path.join(deep, "small.db")
os.link(db, long_db)
p = run("run", sampler_graph("longdb.json", long_db), "--out", "err-longdb", "--quiet")
check(p.returncode == 2 and "nodes.expr.params.database" in p.stderr and "the path is longer than 1199 bytes" in p.stderr,
      "database path too long: exit 2 naming the param", p)
p = run("db", "check", long_db)
check(p.returncode == 2 and "the path is longer than SQLite opens" in p.stderr, "db check: SQLite's path limit named", p)
p = run("run", sampler_graph("longcache.json", ""), "--out", "err-longcache", "--quiet",
        env=dict(ENV, FACEGRAPH_CACHE_DIR=deep))
check(p.returncode == 1 and "default database: the cache directory's path is too long" in p.stderr,
      "cache dir too long for the default database: a clear error", p)
check(not any(n.startswith("default-") for n in os.listdir(deep)), "nothing made in the long cache dir")
expect_error("nosad", nosad, "has no PCA model for emotion 'sad'", code=2, param="emotion", emotion="sad")
expect_error("short", db, "no take is as long as one patch (5000 frames", extra={"patch_frames": 5000, "boundary_frames": 5})
p = run("run", sampler_graph("badenum.json", db, emotion="joyful"), "--out", "err-enum", "--quiet")
check(p.returncode == 2 and "joyful" in p.stderr and "happy" in p.stderr, "unknown emotion", p)
p = run("run", sampler_graph("badbound.json", db, extra={"patch_frames": 10, "boundary_frames": 10}), "--out", "e", "--quiet")
check(p.returncode == 2 and "boundary_frames (10) must be below patch_frames (10)" in p.stderr, "boundary >= patch", p)
p = run("run", sampler_graph("badcurve.json", db, curve={"keys": [[0, 0], [1, 2.5]]}), "--out", "e", "--quiet")
check(p.returncode == 2 and "params.curve.keys[1][1]" in p.stderr and "intensity must be in [0, 2], got 2.5" in p.stderr,
      "bad curve: JSON path and message", p)
p = run("run", sampler_graph("badcurve2.json", db, curve={"keys": [[1, 0], [0.5, 1]]}), "--out", "e", "--quiet")
check(p.returncode == 2 and "params.curve.keys[1][0]" in p.stderr, "unsorted curve keys", p)
for name, path in [("corrupt", corrupt), ("truncated", trunc), ("garbage", garbage), ("other", other),
                   ("future", future)]:
    p = run("db", "check", path)
    check(p.returncode == 2 and p.stderr.strip(), f"db check {name}: exit 2", p)
    p = run("db", "info", path)
    check(p.returncode == 2 and p.stderr.strip(), f"db info {name}: exit 2", p)

# ---- the default database's file is a dependency of the sampler's output ----
# No PATH param names it, so the sampler names it to the host: a cached
# output is reused only while the file is unchanged.  (A small database
# stands in for it: made under the default's name, nothing is simulated.)
cache = os.path.join(o.work, "cache")
os.makedirs(cache, exist_ok=True)
dflt = os.path.join(cache, "default-7.db")
# Another file: the same database with the happy mean shape moved 1 mm.
other_db = os.path.join(o.work, "moved.db")
shutil.copy(db, other_db)
c = sqlite3.connect(other_db)
mean = c.execute("SELECT mean FROM models WHERE emotion = 'happy'").fetchone()[0]
c.execute("UPDATE models SET mean = ? WHERE emotion = 'happy'",
          (struct.pack("<%df" % (len(mean) // 4), *[v + 1 for v in struct.unpack("<%df" % (len(mean) // 4), mean)]),))
c.commit()
c.close()
def shapes(out):
    path = os.path.join(o.work, out, "motion.shapes.npy")
    return open(path, "rb").read() if os.path.exists(path) else None
p = run("run", sampler_graph("moved.json", other_db), "--out", "o11", "--quiet")
check(p.returncode == 0, "the moved database samples", p)
s0 = shapes("o1")
s6 = shapes("o11")
check(s6 is not None and s6 != s0, "the moved mean changes the shapes")
shutil.copy(db, dflt + ".tmp")
os.replace(dflt + ".tmp", dflt)
gd = sampler_graph("dflt.json", "")
for k in range(2):
    p = run("run", gd, "--out", f"od{k}", "--quiet")
    check(p.returncode == 0 and shapes(f"od{k}") == s0, f"the default database (run {k + 1}) samples as the file it is", p)
shutil.copy(other_db, dflt + ".tmp")
os.replace(dflt + ".tmp", dflt)
p = run("run", gd, "--out", "od2", "--quiet")
check(p.returncode == 0 and s6 is not None and shapes("od2") == s6,
      "the default database replaced: the sampler runs again on the new file (no stale cached output)", p)
# The node cache kept in one place (--cache-dir) while FACEGRAPH_CACHE_DIR
# moves: the sampler reads another default database, so it runs again.
nodes = os.path.join(o.work, "nodes")
elsewhere = os.path.join(o.work, "cache-elsewhere")
os.makedirs(elsewhere, exist_ok=True)
shutil.copy(db, dflt)
shutil.copy(other_db, os.path.join(elsewhere, "default-7.db"))
settle_at = time.time() + 2.2  # files changed in the last 2 s are not cached on disk
while time.time() < settle_at:
    time.sleep(0.1)
p = run("run", gd, "--out", "oe0", "--quiet", "--cache-dir", nodes)
check(p.returncode == 0 and shapes("oe0") == s0, "the default database through --cache-dir samples", p)
p = run("run", gd, "--out", "oe1", "--quiet", "--cache-dir", nodes,
        env=dict(ENV, FACEGRAPH_CACHE_DIR=elsewhere))
check(p.returncode == 0 and s6 is not None and shapes("oe1") == s6,
      "FACEGRAPH_CACHE_DIR moved: the sampler reads the other default database (no stale cached output)", p)
os.remove(dflt)

# ---- the default database: built on first use, reused after ----
if o.default_db:
    g = sampler_graph("default.json", "")
    p = run("run", g, "--out", "d1", "--quiet")
    cache = os.path.join(o.work, "cache")
    dbs = [f for f in os.listdir(cache)] if os.path.isdir(cache) else []
    check(p.returncode == 0 and any(f.startswith("default-") and f.endswith(".db") for f in dbs),
          f"default database created in the cache ({dbs})", p)
    made = [os.path.join(cache, f) for f in dbs if f.endswith(".db")]
    if made:
        d0 = digest(made[0])
        p = run("run", g, "--out", "d2", "--quiet")
        check(p.returncode == 0 and digest(made[0]) == d0, "default database reused, unchanged", p)
        check(not [f for f in os.listdir(cache) if ".tmp-" in f], "no temporary files left in the cache")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("ok")
