#!/usr/bin/env python3
"""`facegraph db` against other processes: a `db build` racing a `db import`
(never a clean `db check` of a build that lacks the imported take), a build
killed with SIGKILL mid-write (the next reader rolls its journal back), and
the temporary files of killed commands (SIGTERM/SIGINT remove their own and
exit 143/130; those of dead processes are removed at the next start, those
of live ones never)."""
import argparse, json, os, re, shutil, signal, sqlite3, struct, subprocess, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--runner", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--plugins", required=True)
ap.add_argument("--races", type=int, default=8)
o = ap.parse_args()
shutil.rmtree(o.work, ignore_errors=True)
os.makedirs(o.work)
W = o.work
CACHE = os.path.join(W, "cache")
ENV = dict(os.environ, FACEGRAPH_PLUGIN_PATH=o.plugins, FACEGRAPH_CACHE_DIR=CACHE)
failures = []


def check(cond, what, p=None):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
        if p is not None:
            print("  exit", p.returncode, "\n  stdout:", (p.stdout or "")[-1500:], "\n  stderr:", (p.stderr or "")[-1500:])


def run(*argv):
    return subprocess.run([o.runner] + list(argv), capture_output=True, text=True, env=ENV, cwd=W, timeout=170)


def start(*argv):
    return subprocess.Popen([o.runner] + list(argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=ENV, cwd=W)


def finish(pr):
    out, err = pr.communicate(timeout=170)
    pr.stdout_, pr.stderr_ = out, err
    return subprocess.CompletedProcess(pr.args, pr.returncode, out, err)


# ---- a small built session, and one of its takes as an importable CSV ----
base = os.path.join(W, "base.db")
p = run("db", "simulate", "--out", base, "--sentences", "2", "--seed", "4")
check(p.returncode == 0, "simulate the base session", p)
con = sqlite3.connect(base)
names = [r[0] for r in con.execute("SELECT name FROM markers ORDER BY idx")]
lost = [r[0] == 1 for r in con.execute("SELECT lost FROM markers ORDER BY idx")]
K = len(names)
tid, sid, frames = con.execute("SELECT id, sentence_id, frames FROM takes WHERE emotion = 'happy' ORDER BY id").fetchone()
text = con.execute("SELECT text FROM sentences WHERE id = ?", (sid,)).fetchone()[0]
v = struct.unpack("<%df" % (frames * K * 3), con.execute("SELECT data FROM raw_frames WHERE take_id = ?", (tid,)).fetchone()[0])
phones = list(con.execute("SELECT symbol, t0, t1 FROM alignments WHERE take_id = ? ORDER BY idx", (tid,)))
con.close()
csv = os.path.join(W, "take.csv")
with open(csv, "w") as f:
    used = [n for n, l in zip(names, lost) if not l]
    f.write("frame,time," + ",".join(f"{n}_x,{n}_y,{n}_z" for n in used) + "\n")
    for fr in range(frames):
        cells = ["%.5f" % v[(fr * K + k) * 3 + c] for k in range(K) if not lost[k] for c in range(3)]
        f.write(f"{fr + 1},{fr / 100:.6f}," + ",".join(cells) + "\n")
align = os.path.join(W, "take.json")
json.dump({"phonemes": [{"symbol": s, "start": a, "end": b} for s, a, b in phones if s]}, open(align, "w"))
spec = f"happy:{text}:{csv}:{align}"

# ---- a build and an import started together ----
for i in range(o.races):
    db = os.path.join(W, f"race{i}.db")
    shutil.copy(base, db)
    # The import first on odd rounds, the build first on even ones.
    a = start("db", "import", "--db", db, spec) if i % 2 else start("db", "build", db)
    b = start("db", "build", db) if i % 2 else start("db", "import", "--db", db, spec)
    pa, pb = finish(a), finish(b)
    pi, pbld = (pa, pb) if i % 2 else (pb, pa)
    check(pi.returncode == 0 or "another process is writing" in pi.stderr, f"race {i}: import", pi)
    check(pbld.returncode == 0 or "another process is writing" in pbld.stderr, f"race {i}: build", pbld)
    c = sqlite3.connect(db)
    new = c.execute("SELECT id FROM takes WHERE source LIKE '%take.csv%'").fetchone()
    built = c.execute("SELECT count(*) FROM models").fetchone()[0] > 0
    in_build = new is not None and c.execute("SELECT count(*) FROM coeffs WHERE take_id = ?", new).fetchone()[0] == 1
    c.close()
    pc = run("db", "check", db)
    if built and new is not None and not in_build:
        check(pc.returncode == 2 and "is not in the build" in pc.stderr and "built from other takes" in pc.stderr,
              f"race {i}: a build without the imported take passes db check", pc)
    else:
        check(pc.returncode == 0, f"race {i}: db check of a consistent file", pc)

# ---- a build killed with SIGKILL while it writes ----
# Killed at various moments after its journal appears; whatever the moment,
# the next reader reads the build before it (rolling a hot journal back).
rolled_back = 0
for i in range(10):
    db = os.path.join(W, f"kill{i}.db")
    shutil.copy(base, db)
    journal = db + "-journal"
    pr = start("db", "build", db)
    t0 = time.time()
    while pr.poll() is None and not os.path.exists(journal) and time.time() - t0 < 60:
        time.sleep(0.0005)
    time.sleep(0.002 * i)
    if pr.poll() is not None:
        finish(pr)
        continue
    pr.send_signal(signal.SIGKILL)
    finish(pr)
    if not os.path.exists(journal):
        continue
    p = run("db", "info", db)
    check(p.returncode == 0 and "built:    yes" in p.stdout, f"kill {i}: a reader reads the build before the kill", p)
    rolled_back += not os.path.exists(journal)
    p = run("db", "check", db)
    check(p.returncode == 0, f"kill {i}: db check after a killed build", p)
print(f"killed builds: {rolled_back} hot journal(s) rolled back by a reader")
check(rolled_back > 0, "no build was killed with a hot journal in 10 tries")

# ---- SIGTERM / SIGINT: the command removes its temporary file ----
def temps(d, prefix):
    return sorted(n for n in os.listdir(d) if n.startswith("." + prefix) and ".tmp-" in n)


def wait_for_temp(pr, d, prefix, timeout=60):
    t0 = time.time()
    while pr.poll() is None and not temps(d, prefix) and time.time() - t0 < timeout:
        time.sleep(0.002)
    return bool(temps(d, prefix))


for sig, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130)):
    out = os.path.join(W, f"sig{code}.db")
    pr = start("db", "simulate", "--out", out, "--sentences", "6")
    seen = wait_for_temp(pr, W, f"sig{code}.db")
    check(seen, f"db simulate writes a temporary file first ({sig.name})")
    names = temps(W, f"sig{code}.db")
    check(all(re.fullmatch(r"\.sig%d\.db\.tmp-%d-[0-9a-f]{16}(-journal)?" % (code, pr.pid), n) for n in names),
          f"temporary names carry the pid and 16 random hex digits: {names}")
    time.sleep(0.3)
    pr.send_signal(sig)
    p = finish(pr)
    # SIGTERM ends the runner at once once the database's files are gone
    # (the runner's own handler); a first ^C lets the command say why.
    said = sig == signal.SIGTERM or "interrupted by " + sig.name in p.stderr
    check(p.returncode == code and said, f"db simulate stopped by {sig.name} exits {code}", p)
    check(not temps(W, f"sig{code}.db") and not os.path.exists(out),
          f"db simulate stopped by {sig.name} leaves nothing: {temps(W, f'sig{code}.db')}")

db = os.path.join(W, "term-build.db")
shutil.copy(base, db)
pr = start("db", "build", db)
t0 = time.time()
while pr.poll() is None and not os.path.exists(db + "-journal") and time.time() - t0 < 60:
    time.sleep(0.0005)
pr.send_signal(signal.SIGTERM)
p = finish(pr)
check(p.returncode in (0, 143), "db build under SIGTERM: done or exit 143", p)
check(not os.path.exists(db + "-journal"), "db build under SIGTERM rolled back (no journal left)")
p = run("db", "check", db)
check(p.returncode == 0, "db check after a build stopped by SIGTERM", p)

# ---- leftovers of dead processes are removed at the next start ----
dead = subprocess.Popen(["true"])
dead.wait()
live = os.getpid()
out = os.path.join(W, "sweep.db")
stale = [f".sweep.db.tmp-{dead.pid}-0123456789abcdef", f".sweep.db.tmp-{dead.pid}-0123456789abcdef-journal",
         f".sweep.db.tmp-{dead.pid}-0123456789abcdef-wal"]
kept = [f".sweep.db.tmp-{live}-fedcba9876543210", ".sweep.db.tmp-notapid", f".sweep.db.tmp-{dead.pid}-7",
        f".sweepx.db.tmp-{dead.pid}-0000000000000000"]
for n in stale + kept:
    open(os.path.join(W, n), "w").write("x")
os.symlink("/etc/hostname", os.path.join(W, f".sweep.db.tmp-{dead.pid}-abcdef0123456789"))
kept.append(f".sweep.db.tmp-{dead.pid}-abcdef0123456789")
p = run("db", "simulate", "--out", out, "--sentences", "1", "--no-build")
check(p.returncode == 0, "db simulate beside stale temporary files", p)
left = temps(W, "sweep")
check(all(n not in left for n in stale), f"temporary files of a dead process removed: {left}")
check(all(n in left for n in kept), f"a live process's file, other names and a symlink kept: {left}")

# The default database's leftovers in the cache dir, at the next use.
os.makedirs(CACHE, exist_ok=True)
shutil.copy(base, os.path.join(CACHE, "default-7.db"))
stale = [f".default-7.db.tmp-{dead.pid}-0000000000000001-journal", f".default-5.db.tmp-{dead.pid}-0011223344556677"]
kept = [f".default-7.db.tmp-{live}-8899aabbccddeeff"]
for n in stale + kept:
    open(os.path.join(CACHE, n), "w").write("x")
g = os.path.join(W, "default.json")
json.dump({"facegraph": 1, "name": "default", "nodes": {
    "speech": {"type": "fg.tts.espeak/1", "params": {"text": "Hello there."}},
    "expr": {"type": "fg.expression.sampler/1", "inputs": {"phonemes": "speech.phonemes"},
             "params": {"emotion": "happy"}},
    "dump": {"type": "fg.probe/1", "inputs": {"in": "expr.motion"}, "params": {"path": "motion"}}}}, open(g, "w"))
p = run("run", g, "--out", os.path.join(W, "out-default"), "--no-cache")
check(p.returncode == 0, "a graph on the default database", p)
left = temps(CACHE, "default-")
check(all(n not in left for n in stale) and all(n in left for n in kept),
      f"default database: dead makers' files removed, a live one's kept: {left}")

# SIGTERM while a graph makes the default database: its temporary file goes.
cache2 = os.path.join(W, "cache2")
os.makedirs(cache2)
pr = subprocess.Popen([o.runner, "run", g, "--out", os.path.join(W, "out-term"), "--no-cache"],
                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=W,
                      env=dict(ENV, FACEGRAPH_CACHE_DIR=cache2))
seen = wait_for_temp(pr, cache2, "default-", timeout=120)
check(seen, "the default database is made in a temporary file")
time.sleep(0.5)
pr.send_signal(signal.SIGTERM)
p = finish(pr)
check(p.returncode in (-signal.SIGTERM, 143, 1), "the runner stopped by SIGTERM", p)
check(not temps(cache2, "default-") and not os.path.exists(os.path.join(cache2, "default-7.db")),
      f"SIGTERM while making the default database leaves nothing: {temps(cache2, 'default-')}")

# ---- a full disk (a file size limit: writes fail with EFBIG) ----
import resource


def limited(limit):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


out = os.path.join(W, "full.db")
p = subprocess.run([o.runner, "db", "simulate", "--out", out, "--sentences", "3"], capture_output=True, text=True,
                   env=ENV, cwd=W, timeout=170, preexec_fn=limited(1 << 20))
check(p.returncode != 0 and "full.db" in p.stderr, "db simulate on a full disk fails naming the file", p)
check(not os.path.exists(out) and not temps(W, "full.db"), f"a full disk leaves nothing: {temps(W, 'full.db')}")
unbuilt = os.path.join(W, "full-build.db")
p = run("db", "simulate", "--out", unbuilt, "--sentences", "2", "--no-build")
check(p.returncode == 0, "simulate an unbuilt database", p)
size = os.path.getsize(unbuilt)
p = subprocess.run([o.runner, "db", "build", unbuilt], capture_output=True, text=True, env=ENV, cwd=W, timeout=170,
                   preexec_fn=limited(size + (64 << 10)))
check(p.returncode != 0 and "full-build.db" in p.stderr, "db build on a full disk fails naming the file", p)
p = run("db", "info", unbuilt)
check(p.returncode == 0 and "built:    no" in p.stdout, "a build that hit a full disk leaves the file unbuilt", p)
p = run("db", "check", unbuilt)
check(p.returncode == 0, "db check after a build that hit a full disk", p)

# The reports of db info and db check written to a full device.
for sub in ("info", "check"):
    with open("/dev/full", "w") as full:
        p = subprocess.run([o.runner, "db", sub, base], stdout=full, stderr=subprocess.PIPE, text=True, env=ENV,
                           cwd=W, timeout=170)
    check(p.returncode == 1 and "writing the report" in p.stderr, f"db {sub} to a full disk fails", p)

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("ok")
