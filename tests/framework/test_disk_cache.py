#!/usr/bin/env python3
"""Node outputs cached on disk across runner processes: what is reused, what
reruns (an edited param, an edited or touched input file, a rebuilt plugin, a
damaged cache file), sinks always running, identical outputs either way."""
import glob, os, re, shutil, subprocess, time
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}
CACHE = os.path.join(os.environ["FACEGRAPH_CACHE_DIR"], "nodes")
ROW = re.compile(r"^(\S+)\s+\S+\s+(ran|cached \(disk\)|cached \(memory\)|FAILED|-)\s+[\d.]+\s")



def settle(*paths):
    """Wait until the files are older than the runtime's settle time (2 s):
    what is computed from a fresher file is not written to disk, since one
    more write within the file system's clock tick could keep its stamps."""
    while True:
        newest = max(max(os.stat(p).st_mtime, os.stat(p).st_ctime) for p in paths)
        if newest + 2.2 < time.time():
            return
        time.sleep(0.2)


data = os.path.join(o.work, "input.txt")
with open(data, "w") as f:
    f.write("first version\n")
settle(data)
g = write_graph(o, "chain.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source", "params": {"frames": 50, "channels": 3, "file": "input.txt",
                                              "label": "warn:watch out", "noise": True}},
    "a": {"type": "test.scale", "inputs": {"in": "src.out"}, "params": {"factor": 2}},
    "b": {"type": "test.scale", "inputs": {"in": "a.out"}, "params": {"factor": 3}},
    "dump_b": {"type": "fg.probe", "inputs": {"in": "b.out"}, "params": {"path": "b"}},
    "dump_src": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "src"}}}})


def run_report(out, *extra, graph=g, e=None, expect=0):
    p = run(o, "run", graph, "--out", out, "--report", *extra, env=dict(env, **(e or {})))
    check(p.returncode == expect, f"run {out} {extra}: exit {p.returncode}", p)
    rows = {}
    for line in p.stdout.splitlines()[1:]:
        m = ROW.match(line)
        if m:
            rows[m.group(1)] = m.group(2)
    return p, rows


def outputs(out):
    d = os.path.join(o.work, out)
    return {f: open(os.path.join(d, f), "rb").read() for f in sorted(os.listdir(d))}


def entries(cache=CACHE):
    return sorted(glob.glob(os.path.join(cache, "*.fgn")))


RAN_ALL = {"src": "ran", "a": "ran", "b": "ran", "dump_b": "ran", "dump_src": "ran"}
DISK = "cached (disk)"
FROM_DISK = {"src": DISK, "a": DISK, "b": DISK, "dump_b": "ran", "dump_src": "ran"}

# 1. A first run computes everything and keeps the three buffer nodes (not
#    the two probes: their effect is their files).
p, rows = run_report("out1")
check(rows == RAN_ALL, f"first run: {rows}", p)
check("5 nodes, 5 ran, 0 cached" in p.stderr, "first run summary", p)
check("src: warning: watch out\n" in p.stderr, "the source's warning", p)
check(len(entries()) == 3, f"three cache files, not the sinks': {entries()}")
first = outputs("out1")
check("b.npy" in first and "src.npy" in first, f"probe files {sorted(first)}")

# 2. A second process reuses them; the sinks run again and write the same
#    bytes; the cached node's warning is shown again.
p, rows = run_report("out2")
check(rows == FROM_DISK, f"second run: {rows}", p)
check("5 nodes, 2 ran, 3 cached" in p.stderr, "second run summary", p)
check("src: warning: watch out\n" in p.stderr, "a node from the disk cache shows its warning again", p)
check(outputs("out2") == first, "second run: byte-identical outputs")
p = run(o, "run", g, "--out", "out2q", "--quiet", env=env)
check(p.returncode == 0 and p.stderr == "src: warning: watch out\n", f"--quiet keeps warnings only: {p.stderr!r}", p)

# 3. One changed param reruns that node and what depends on it, only.
p, rows = run_report("out3", "--set", "b.factor=4")
check(rows == dict(FROM_DISK, b="ran"), f"--set b.factor=4: {rows}", p)
check(outputs("out3")["src.npy"] == first["src.npy"] and outputs("out3")["b.npy"] != first["b.npy"],
      "--set b.factor=4 changes b's output only")
p, rows = run_report("out3b", "--set", "b.factor=4")
check(rows == FROM_DISK, f"--set b.factor=4 again: all from disk: {rows}", p)
check(outputs("out3b") == outputs("out3"), "--set b.factor=4 again: same outputs")
p, rows = run_report("out3c", "--set", "src.value=1.5")
check(rows == RAN_ALL, f"a changed source reruns everything downstream: {rows}", p)

# 4. The input file of a PATH param: rewritten (same size), touched, or
#    changed behind an mtime set back (ctime still moves): the reader reruns.
def rewrite(text, mtime=None):
    with open(data, "w") as f:
        f.write(text)
    if mtime is not None:
        os.utime(data, (mtime, mtime))


rewrite("other version\n")  # same length
p, rows = run_report("out4")
check(rows == RAN_ALL, f"input file rewritten: {rows}", p)
p, rows = run_report("out4")
check(rows == RAN_ALL, f"input file just written: not kept on disk yet: {rows}", p)
settle(data)
p, rows = run_report("out4")
check(rows == RAN_ALL, f"input file settled: computed and kept: {rows}", p)
p, rows = run_report("out4")
check(rows == FROM_DISK, f"input file unchanged since: {rows}", p)
os.utime(data, None)
settle(data)
p, rows = run_report("out4")
check(rows == RAN_ALL, f"input file touched: {rows}", p)
old = time.time() - 3600
rewrite("first version\n", old)
settle(data)
run_report("out4")
p, rows = run_report("out4")
check(rows == FROM_DISK, f"input file with an old mtime, unchanged: {rows}", p)
rewrite("third version\n", old)  # mtime put back, as `touch -r` or `cp -p` would
settle(data)
p, rows = run_report("out4")
check(rows == RAN_ALL, f"input file changed with its mtime put back: {rows}", p)
check(outputs("out4") == first, "the file is unused by the node: same outputs")

# 5. Damaged cache files are misses: recomputed, rewritten, same outputs.
rewrite("first version\n", old)
settle(data)
run_report("out5")
for i, path in enumerate(entries()):
    b = bytearray(open(path, "rb").read())
    if i == 0:
        b = b[:len(b) // 2]           # cut short
    elif i == 1:
        b[len(b) // 2] ^= 0x40        # one flipped bit
    else:
        b = b"not a cache file"       # rubbish
    open(path, "wb").write(bytes(b))
p, rows = run_report("out5")
check(rows == RAN_ALL, f"damaged cache files: recomputed: {rows}", p)
check("Sanitizer" not in p.stderr and outputs("out5") == first, "damaged cache files: same outputs", p)
p, rows = run_report("out5b")
check(rows == FROM_DISK, f"damaged cache files were rewritten: {rows}", p)
check(outputs("out5b") == first, "rewritten cache files: same outputs")

# 6. --no-cache: memory only, nothing read or written.
stamps = {f: os.stat(f).st_mtime_ns for f in entries()}
p, rows = run_report("out6", "--no-cache")
check(rows == RAN_ALL and outputs("out6") == first, f"--no-cache: every node runs: {rows}", p)
check({f: os.stat(f).st_mtime_ns for f in entries()} == stamps, "--no-cache: the cache is left alone")

# 7. --cache-dir, FACEGRAPH_CACHE_MAX.
other = os.path.join(o.work, "other-cache")
p, rows = run_report("out7", "--cache-dir", other)
check(rows == RAN_ALL and len(entries(other)) == 3, f"--cache-dir: a cache of its own: {rows}", p)
p, rows = run_report("out7", f"--cache-dir={other}")
check(rows == FROM_DISK, f"--cache-dir=DIR: {rows}", p)
p = run(o, "run", g, "--out", "out7", env=dict(env, FACEGRAPH_CACHE_MAX="lots"))
check(p.returncode == 2 and p.stderr.endswith(
    'facegraph run: FACEGRAPH_CACHE_MAX: expected a size such as 2G, 500M or 0, got "lots"\n'), "bad budget", p)
none = os.path.join(o.work, "no-cache")
p, rows = run_report("out7", "--cache-dir", none, e={"FACEGRAPH_CACHE_MAX": "0"})
check(rows == RAN_ALL and not os.path.exists(none), f"FACEGRAPH_CACHE_MAX=0: no disk cache: {rows}", p)
blocked = os.path.join(o.work, "a-file")
open(blocked, "w").close()
p, rows = run_report("out7", "--cache-dir", os.path.join(blocked, "nodes"))
check(rows == RAN_ALL and p.stderr.count("not kept in the node cache: cannot create") == 1
      and "Not a directory" in p.stderr, f"an unusable cache dir: one warning, the run goes on: {rows}", p)
one = max(os.path.getsize(f) for f in entries(other))
small = os.path.join(o.work, "small-cache")
for v in (1.5, 2.5, 3.5):
    run_report("out7", "--cache-dir", small, "--set", f"src.value={v}", e={"FACEGRAPH_CACHE_MAX": str(2 * one)})
    total = sum(os.path.getsize(f) for f in entries(small))
    check(0 < total <= 2 * one, f"budget {2 * one}: the directory holds {total} bytes")
check(len(entries(small)) == 2, f"two of the last run's three entries kept: {entries(small)}")

# 8. A rebuilt plugin (a new file, or the same file touched) invalidates
#    what its nodes computed.
tp = os.path.join(o.work, "test-plugins")
shutil.copytree(o.test_plugins, tp)
settle(*glob.glob(os.path.join(tp, "*.so")))
penv = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{tp}"}
p, rows = run_report("out8", e=penv)
check(rows == RAN_ALL, f"the same plugin from another file: its nodes rerun: {rows}", p)
p, rows = run_report("out8", e=penv)
check(rows == FROM_DISK, f"that plugin again: {rows}", p)
for so in glob.glob(os.path.join(tp, "*.so")):
    os.utime(so, None)
p, rows = run_report("out8", e=penv)
check(rows == RAN_ALL, f"the plugin file touched (rebuilt): {rows}", p)
p, rows = run_report("out8", e=penv)
check(rows == RAN_ALL, f"a plugin file this fresh: its outputs are not kept on disk: {rows}", p)

# 9. A failing node stores nothing; its upstream is still reused.
gf = write_graph(o, "fail.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"}, "bad": {"type": "test.fail", "inputs": {"in": "src.out"}}}})
for i in range(2):
    p, rows = run_report("out9", graph=gf, expect=1)
    check(rows.get("bad") == "FAILED" and rows.get("src") == ("ran" if i == 0 else DISK)
          and "node 'bad' (test.fail/1): deliberate failure" in p.stderr, f"failing node, run {i + 1}: {rows}", p)

# 10. Runners racing on one cache: all succeed with the same outputs, and
#     what they left is whole.
race = os.path.join(o.work, "race-cache")
procs = [subprocess.Popen([o.runner, "run", g, "--out", f"race{i}", "--quiet", "--cache-dir", race],
                          cwd=o.work, env=dict(os.environ, **env), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
         for i in range(4)]
codes = [pr.wait(timeout=50) for pr in procs]
for pr in procs:
    pr.stdout.close()
    pr.stderr.close()
check(codes == [0] * 4, f"racing runners: exit codes {codes}")
check(all(outputs(f"race{i}") == first for i in range(4)), "racing runners: the same outputs")
p, rows = run_report("race-after", "--cache-dir", race)
check(rows == FROM_DISK and outputs("race-after") == first, f"after the race: {rows}", p)
check(not [f for d, _, fs in os.walk(race) for f in fs if ".tmp" in f], "no temporary files left")

# 11. Real stages: a head mesh (every array of the largest buffer type)
#     through the disk and back, byte for byte.
gh = write_graph(o, "head.json", {"facegraph": 1, "nodes": {
    "head": {"type": "fg.head.default", "params": {"detail": 1}},
    "dump": {"type": "fg.probe", "inputs": {"in": "head.mesh"}, "params": {"path": "mesh"}},
    "dump_markers": {"type": "fg.probe", "inputs": {"in": "head.markers"}, "params": {"path": "markers"}}}})
p, rows = run_report("head1", graph=gh)
check(rows == {"head": "ran", "dump": "ran", "dump_markers": "ran"}, f"head, first run: {rows}", p)
p, rows = run_report("head2", graph=gh)
check(rows == {"head": DISK, "dump": "ran", "dump_markers": "ran"}, f"head, second run: {rows}", p)
h1, h2 = outputs("head1"), outputs("head2")
check(len(h1) > 5 and h1 == h2, f"head mesh and markers from disk: the same {len(h1)} files")
done()
