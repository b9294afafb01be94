#!/usr/bin/env python3
"""The plugin index: a start opens only the plugin files it needs.

fg_counted.so notes each load in $FG_TEST_LOAD_LOG; fg_counted_bad.so (the
same, built for ABI 2) too, before it is refused.  Counting those lines
shows which runs dlopened which file."""
import json, os, shutil, time
from fwtest import *

SETTLE = 2  # FG_FILE_SETTLE_SECONDS: a file changed more recently is not indexed


def settle(*paths):
    """Wait until the files are older than the settle time."""
    newest = max(max(os.stat(p).st_mtime, os.stat(p).st_ctime) for p in paths)
    time.sleep(max(0.0, newest + SETTLE + 0.2 - time.time()))


o = args()
built = os.environ["FG_COUNTED_DIR"]
plugdir = os.path.join(o.work, "plugins")      # copies we may touch and replace
os.makedirs(plugdir)
for f in ("fg_counted.so", "fg_counted_bad.so"):
    shutil.copy2(os.path.join(built, f), plugdir)
counted = os.path.join(plugdir, "fg_counted.so")
countedbad = os.path.join(plugdir, "fg_counted_bad.so")
log = os.path.join(o.work, "loads.log")
cache = os.path.join(o.work, "cache")
index = os.path.join(cache, "plugin-index-2.json")
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}:{plugdir}", "FACEGRAPH_CACHE_DIR": cache,
       "FG_TEST_LOAD_LOG": log}


def loads(name="fg_counted"):
    if not os.path.exists(log):
        return 0
    with open(log) as f:
        return sum(1 for line in f if line.strip() == name)


def index_json():
    with open(index) as f:
        return json.load(f)


def entry(path):
    real = os.path.realpath(path)
    return next((e for e in index_json()["files"] if e["file"] == real), None)


plain = write_graph(o, "plain.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"},
    "dump": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "src"}}}})
uses = write_graph(o, "uses.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"},
    "c": {"type": "test.counted", "inputs": {"in": "src.out"}}}})

# A file changed within the settle time is opened but not indexed (the
# clock's tick may hide a second write): every start opens it again.
p = run(o, "validate", plain, env=env)
check(p.returncode == 0 and entry(counted) is None, "a just-written file is not indexed", p)
os.remove(log)

# First start once settled: every file is opened once and indexed.
settle(counted, countedbad)
p = run(o, "validate", plain, env=env)
check(p.returncode == 0, "validate with no index", p)
check(os.path.exists(index), "the index is written on the first start")
check(loads() == 1 and loads("fg_counted_bad") == 1, f"first start opens each new file once: {loads()}, "
      f"{loads('fg_counted_bad')}")
e = entry(counted)
st = os.stat(counted)
check(e is not None and e["types"] == ["test.counted/1"] and e["commands"] == ["counted"]
      and e["size"] == str(st.st_size) and e["mtime_ns"] == str(st.st_mtime_ns % 10**9)
      and e["ino"] == str(st.st_ino),
      f"the index names the file's identity, types and commands: {e}")
bad = entry(os.path.join(plugdir, "fg_counted_bad.so"))
check(bad is not None and bad.get("refused") == "built for ABI 2 (this host speaks ABI 1)",
      f"the index keeps the refusal: {bad}")
before = os.stat(index).st_mtime_ns

# Warm starts: nothing the graph does not use is opened, the index is not
# rewritten, and the refused file is not opened again.
for i in range(2):
    p = run(o, "validate", plain, env=env)
    check(p.returncode == 0, "validate with the index", p)
check(loads() == 1 and loads("fg_counted_bad") == 1, "warm starts open neither counted file")
check(os.stat(index).st_mtime_ns == before, "an unchanged index is not rewritten")
p = run(o, "run", plain, "--out", "out", env=env)
check(p.returncode == 0 and "fg_counted_bad.so refused: built for ABI 2" in p.stderr,
      "a warm start still warns about the refused file", p)
check(loads("fg_counted_bad") == 1, "... without opening it")

# A graph that uses the type opens its file, on first use only.
p = run(o, "validate", uses, env=env)
check(p.returncode == 0 and loads() == 2, f"using test.counted opens its file (loads {loads()})", p)
p = run(o, "counted", env=env)
check(p.returncode == 0 and p.stdout == "counted: hello\n" and loads() == 3, "a plugin command opens its file", p)
p = run(o, "inspect", "test.counted", env=env)
check(p.returncode == 0 and "test.counted/1" in p.stdout and loads() == 4, "inspect opens the file of that type", p)

# Listings open everything; refusals come from the index, same words.
p = run(o, "plugins", "--json", env=env)
info = json.loads(p.stdout) if p.returncode == 0 else {"plugins": [], "refused": []}
check(any(pl["id"] == "test.counted" for pl in info["plugins"]) and loads() == 5, "plugins loads every file", p)
refused = {os.path.basename(r["file"]): r["reason"] for r in info["refused"]}
check(refused.get("fg_counted_bad.so") == "built for ABI 2 (this host speaks ABI 1)" and
      loads("fg_counted_bad") == 1, f"plugins reports the indexed refusal without opening the file: {refused}")
p = run(o, "--help", env=env)
check(p.returncode == 0 and "counted" in p.stdout and "Say hello" in p.stdout, "help lists plugin commands", p)

# A touched file is opened again and re-indexed, once.
n = loads()
os.utime(counted, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_123))
settle(counted)
p = run(o, "validate", plain, env=env)
check(p.returncode == 0 and loads() == n + 1, "a touched plugin is opened again", p)
e = entry(counted)
check(e is not None and e["mtime_ns"] == str(os.stat(counted).st_mtime_ns % 10**9), f"... and re-indexed: {e}")
p = run(o, "validate", plain, env=env)
check(loads() == n + 1, "... once")

# A file replaced by one that must be refused: refused at start, from then on
# from the index; its type is gone.
shutil.copy(os.path.join(built, "fg_counted_bad.so"), counted)
settle(counted)
p = run(o, "validate", uses, env=env)
check(p.returncode == 2 and 'nodes.c.type: unknown node type "test.counted"' in p.stderr
      and "fg_counted.so refused: built for ABI 2" in p.stderr, "a replaced, now bad file is refused", p)
shutil.copy2(os.path.join(built, "fg_counted.so"), counted)
p = run(o, "validate", uses, env=env)
check(p.returncode == 0, "the good file again is accepted again", p)

# Changed in place with its size and mtime put back: the ctime still tells.
good = open(os.path.join(built, "fg_counted.so"), "rb").read()
badbin = open(os.path.join(built, "fg_counted_bad.so"), "rb").read()
if len(good) == len(badbin):
    st = os.stat(counted)
    with open(counted, "r+b") as f:
        f.write(badbin)
    os.utime(counted, ns=(st.st_atime_ns, st.st_mtime_ns))
    settle(counted)
    p = run(o, "validate", uses, env=env)
    check(p.returncode == 2 and "fg_counted.so refused: built for ABI 2" in p.stderr,
          "a file changed in place (mtime put back) is opened again and refused", p)
    check((entry(counted) or {}).get("refused", "").startswith("built for ABI 2"), "... and the index corrected")
    shutil.copy2(os.path.join(built, "fg_counted.so"), counted)
settle(counted)

# An entry damaged so that it still parses (its type renamed): its checksum
# no longer matches, so the file is read again (in the probe child) and
# indexed again, then opened here for the graph that uses it.
p = run(o, "validate", uses, env=env)
ix = index_json()
for e in ix["files"]:
    if e["file"] == os.path.realpath(counted):
        e["types"] = ["test.countee/1"]
with open(index, "w") as f:
    json.dump(ix, f)
n = loads()
p = run(o, "validate", uses, env=env)
check(p.returncode == 0 and loads() == n + 2 and entry(counted)["types"] == ["test.counted/1"],
      "a damaged entry is not believed", p)

# A corrupt or truncated index is ignored and rebuilt.
text = open(index).read()
for bad_text in (text[: len(text) // 2], "garbage", "", '{"facegraph_plugin_index": 2, "host": 5, "files": 3}',
                 json.dumps({"facegraph_plugin_index": 2, "host": index_json()["host"],
                             "files": [{"file": 5}, "x", {"file": os.path.realpath(counted), "size": "big"}, None]})):
    with open(index, "w") as f:
        f.write(bad_text)
    n = loads()
    p = run(o, "validate", plain, env=env)
    check(p.returncode == 0, f"validate with a corrupt index {bad_text[:30]!r}", p)
    check(loads() == n + 1, "... opens the files again")
    check(entry(counted) is not None, "... and rebuilds the index")
n = loads()
run(o, "validate", plain, env=env)
check(loads() == n, "the rebuilt index is used")

# Another host's rules (a different ABI or struct sizes): ignored as a whole.
ix = index_json()
ix["host"] = "facegraph 0.0.1; abi 9.9"
with open(index, "w") as f:
    json.dump(ix, f)
p = run(o, "validate", plain, env=env)
check(p.returncode == 0 and loads() == n + 1 and index_json()["host"] != ix["host"], "another host's index is ignored", p)

# No writable cache dir: everything is read at every start, still works (a
# file is read in the probe child, then opened here if it passed).
blocker = os.path.join(o.work, "not-a-dir")
open(blocker, "w").close()
env_ro = dict(env, FACEGRAPH_CACHE_DIR=os.path.join(blocker, "cache"))
n, nb = loads(), loads("fg_counted_bad")
for i in range(2):
    p = run(o, "validate", plain, env=env_ro)
    check(p.returncode == 0, "validate without a cache dir", p)
check(loads() == n + 4 and loads("fg_counted_bad") == nb + 2, "without a cache dir every start opens every file")
p = run(o, "run", uses, "--out", "out", env=env_ro)
check(p.returncode == 0 and "fg_counted_bad.so refused: built for ABI 2" in p.stderr, "and refuses as before", p)

# Refusals are the same with a cold and a warm index, in the same order:
# the faulty plugins beside the real ones (the duplicate fg.probe too).
envb = dict(env, FACEGRAPH_PLUGIN_PATH=f"{o.plugins}:{o.test_plugins}:{o.bad_plugins}",
            FACEGRAPH_CACHE_DIR=os.path.join(o.work, "cache-bad"))
runs = [run(o, "run", plain, "--out", "out", env=envb) for i in range(2)]
warned = [[line for line in p.stderr.splitlines() if "refused:" in line] for p in runs]
check(all(p.returncode == 0 for p in runs) and warned[0] == warned[1] and len(warned[0]) == 5,
      "cold and warm starts refuse the same five files alike", runs[1])
lists = [run(o, "plugins", env=envb).stdout for i in range(2)]
check(lists[0] == lists[1] and "refused (5):" in lists[0] and
      "duplicate node type fg.probe/1: already provided by " + os.path.join(o.plugins, "fg_probe.so") in lists[0],
      "plugins lists the same refusals cold and warm")
done()
