#!/usr/bin/env python3
"""Plugins that crash, abort, hang or exit() are named, and cost only their
own types.

A new plugin file is read in a child process first: one whose constructor
crashes, hangs or exits is refused with that reason (and remembered in the
index), while every command keeps working.  A crash or exit() in a
callback names the plugin file, the node and the callback."""
import json, os, shutil, signal, subprocess, time
from fwtest import *

o = args()
crash = os.environ["FG_CRASH_DIR"]
log = os.path.join(o.work, "loads.log")
# Under ASan its own handlers must leave the crash signals to the runner's.
ASAN = "detect_leaks=1:handle_segv=0:handle_sigbus=0:handle_sigfpe=0:handle_sigill=0:handle_abort=0"


def plugin_dir(name, *files):
    """A dir holding copies of the given crash plugins."""
    d = os.path.join(o.work, name)
    os.makedirs(d)
    for f in files:
        shutil.copy2(os.path.join(crash, f), d)
    return d


class Hung:
    returncode, stdout, stderr = "hung", "", ""


def run_bounded(o, *argv, env=None):
    """run(), with a hang reported as a failure instead of an exception."""
    try:
        return run(o, *argv, env=env)
    except subprocess.TimeoutExpired:
        return Hung()


def as_json(p):
    try:
        return json.loads(p.stdout)
    except ValueError:
        return {}


def settle(d):
    """Wait until the files in d are older than the settle time (2 s): a
    file changed more recently is not indexed."""
    newest = max(max(os.stat(os.path.join(d, f)).st_mtime, os.stat(os.path.join(d, f)).st_ctime)
                 for f in os.listdir(d))
    time.sleep(max(0.0, newest + 2.2 - time.time()))


def loads(name):
    if not os.path.exists(log):
        return 0
    with open(log) as f:
        return sum(1 for line in f if line.strip() == name)


plain = write_graph(o, "plain.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"},
    "dump": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "src"}}}})

# ---- constructors that go wrong: refused with the reason, the rest works
ctor = plugin_dir("ctor", "fg_ctor_segv.so", "fg_ctor_exit.so", "fg_ctor_hang.so")
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}:{ctor}", "FG_TEST_LOAD_LOG": log,
       "FACEGRAPH_PLUGIN_PROBE_TIMEOUT": "1", "FACEGRAPH_CACHE_DIR": os.path.join(o.work, "cache-ctor"),
       "ASAN_OPTIONS": ASAN}
settle(ctor)
want = {"fg_ctor_segv.so": "crashed with SIGSEGV while loading",
        "fg_ctor_exit.so": "called exit(0) while loading",
        "fg_ctor_hang.so": "did not finish loading within 1 s (killed)"}
t0 = time.time()
p = run_bounded(o, "plugins", "--json", env=env)
took = time.time() - t0
check(p.returncode == 0, "plugins --json survives constructors that crash, exit and hang", p)
info = as_json(p)
refused = {os.path.basename(r["file"]): r["reason"] for r in info.get("refused", [])}
for f, reason in want.items():
    check(refused.get(f) == reason, f"{f} refused with {reason!r}, got {refused.get(f)!r}")
check({"fg.probe", "fg.test"} <= {pl["id"] for pl in info.get("plugins", [])}, "the other plugins still load", p)
check(took < 8, f"a hanging constructor costs its timeout only ({took:.1f} s)")
p = run_bounded(o, "plugins", env=env)
check(p.returncode == 0 and "fg_ctor_segv.so: crashed with SIGSEGV while loading" in p.stdout,
      "the text listing names the crash", p)

# Remembered in the index: not loaded again until the file changes.
n = {f: loads(f[:-3]) for f in want}
check(all(v == 1 for v in n.values()), f"each bad file was loaded once, in the probe: {n}")
for cmd in (["validate", plain], ["run", plain, "--out", "out"]):
    p = run_bounded(o, *cmd, env=env)
    check(p.returncode == 0 and "fg_ctor_segv.so refused: crashed with SIGSEGV while loading" in p.stderr,
          f"{cmd[0]} works and warns about the crashing file", p)
check(all(loads(f[:-3]) == 1 for f in want), "warm starts do not load the bad files again")
g = write_graph(o, "uses_bad.json", {"facegraph": 1, "nodes": {"x": {"type": "test.ctor_segv"}}})
p = run_bounded(o, "validate", g, env=env)
check(p.returncode == 2 and 'unknown node type "test.ctor_segv"' in p.stderr, "its type is gone, with a message", p)
seg = os.path.join(ctor, "fg_ctor_segv.so")
st = os.stat(seg)
os.utime(seg, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
settle(ctor)
p = run_bounded(o, "plugins", env=env)
check(p.returncode == 0 and loads("fg_ctor_segv") == 2, "a changed file is probed again", p)

# Without a cache dir (no index): the same refusals, every start.
blocker = os.path.join(o.work, "not-a-dir")
open(blocker, "w").close()
p = run_bounded(o, "plugins", "--json", env=dict(env, FACEGRAPH_CACHE_DIR=os.path.join(blocker, "cache")))
check(p.returncode == 0 and "crashed with SIGSEGV while loading" in p.stdout, "no index: refused alike", p)

# check-plugin names the crashing constructor instead of dying with it.
for f, reason in want.items():
    p = run_bounded(o, "check-plugin", os.path.join(ctor, f), env=env)
    check(p.returncode == 1 and f"cannot load: {reason}" in p.stdout and "1 failed" in p.stdout,
          f"check-plugin {f} reports {reason!r}", p)

# ---- callbacks that go wrong: the file, the node and the callback named
crashy = plugin_dir("crashy", "fg_crashy.so")
so = os.path.join(crashy, "fg_crashy.so")
envc = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}:{crashy}",
        "FACEGRAPH_CACHE_DIR": os.path.join(o.work, "cache-crashy"),
        "ASAN_OPTIONS": ASAN}


def boom(how, during, **params):
    return write_graph(o, f"boom_{how}_{during}.json", {"facegraph": 1, "nodes": {
        "boom": {"type": "test.crash", "params": dict(how=how, during=during, **params)}}})


sigs = {"segv": (signal.SIGSEGV, "SIGSEGV"), "abort": (signal.SIGABRT, "SIGABRT"), "fpe": (signal.SIGFPE, "SIGFPE")}
for how, (sig, name) in sigs.items():
    p = run_bounded(o, "run", boom(how, "process"), "--out", "out", env=envc)
    check(p.returncode == -sig, f"{how} in process() still dies by {name} (status 128+{int(sig)})", p)
    check(f"facegraph: plugin {so} crashed with {name} during node boom process()" in p.stderr,
          f"{how} in process() names the file, the node and the callback", p)
p = run_bounded(o, "run", boom("overflow", "process"), "--out", "out", env=envc)
check(p.returncode == -signal.SIGSEGV and
      f"facegraph: plugin {so} crashed with SIGSEGV during node boom process()" in p.stderr,
      "a stack overflow is named too (the handler has a stack of its own)", p)
for during in ("create", "destroy", "validate", "ports"):
    p = run_bounded(o, "run", boom("segv", during), "--out", "out", env=envc)
    check(p.returncode == -signal.SIGSEGV and
          f"facegraph: plugin {so} crashed with SIGSEGV during node boom {during}()" in p.stderr,
          f"a crash in {during}() is named", p)
p = run_bounded(o, "validate", boom("segv", "validate"), env=envc)
check(p.returncode == -signal.SIGSEGV and "during node boom validate()" in p.stderr, "validate names it too", p)
p = run_bounded(o, "crashcmd", "segv", env=envc)
check(p.returncode == -signal.SIGSEGV and f"plugin {so} crashed with SIGSEGV during command crashcmd main()" in p.stderr,
      "a crash in a plugin command is named", p)

# exit() in a callback is a failure (70), not a success, and names the node;
# the output it had begun is not left behind.
p = run_bounded(o, "run", boom("exit", "process", path="boom.txt"), "--out", "out", env=envc)
check(p.returncode == 70 and f"facegraph: plugin {so} called exit(0) during node boom process()" in p.stderr,
      "exit(0) in process() fails with 70 and is named", p)
outdir = os.path.join(o.work, "out")
left = [f for f in os.listdir(outdir) if "boom" in f] if os.path.isdir(outdir) else []
check(left == [], f"nothing of the node's output is left behind: {left}")
p = run_bounded(o, "crashcmd", "exit", env=envc)
check(p.returncode == 70 and "called exit(0) during command crashcmd main()" in p.stderr, "exit(0) in a command", p)
p = run_bounded(o, "run", boom("none", "process"), "--out", "out", env=envc)
check(p.returncode == 0, "the same node without a fault runs", p)

# ---- no fixed-size buffers for outside data in the registry
longid = "test.long_" + "x" * 290
g = write_graph(o, "long.json", {"facegraph": 1, "nodes": {"n": {"type": longid}}})
p = run_bounded(o, "validate", g, env=envc)
check(p.returncode == 0, "a 300-character type id a plugin declares is found", p)
g = write_graph(o, "long2.json", {"facegraph": 1, "nodes": {"n": {"type": longid + "/2"}}})
p = run_bounded(o, "validate", g, env=envc)
check(p.returncode == 2 and "(loaded: test.long_xxx" in p.stderr, "... and named when another version is asked for", p)

# ---- FACEGRAPH_PLUGIN_PATH with many entries keeps the built-in dirs
many = [os.path.join(o.work, f"nowhere{i}") for i in range(99)] + [o.test_plugins]
p = run_bounded(o, "plugins", "--json", env={"FACEGRAPH_PLUGIN_PATH": ":".join(many)})
info = as_json(p)
ids = {pl["id"] for pl in info.get("plugins", [])}
sp = info.get("search_path", [])
check(len(sp) == 102 and sp[:100] == many, f"100 entries and the two built-in dirs are searched: {len(sp)}", p)
check({"fg.probe", "fg.test"} <= ids, f"the built-in dirs and the 100th entry still load: {sorted(ids)}", p)
# ---- a FIFO named like a plugin is refused, not waited on by dlopen
fifo_dir = os.path.join(o.work, "fifo")
os.makedirs(fifo_dir)
os.mkfifo(os.path.join(fifo_dir, "fg_pipe.so"))
envf = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{fifo_dir}", "FACEGRAPH_CACHE_DIR": os.path.join(o.work, "cache-fifo")}
try:
    p = subprocess.run([o.runner, "plugins", "--json"], capture_output=True, text=True, timeout=15,
                       env=dict(os.environ, **envf), cwd=o.work)
except subprocess.TimeoutExpired:
    p = Hung()
info = as_json(p)
refused = {os.path.basename(r["file"]): r["reason"] for r in info.get("refused", [])}
check(p.returncode == 0 and refused.get("fg_pipe.so") == "cannot load: not a regular file",
      f"a FIFO in a plugin dir is refused as not a regular file: {refused.get('fg_pipe.so')!r}", p)
check("fg.probe" in {pl["id"] for pl in info.get("plugins", [])}, "... and the other plugins load", p)
done()
