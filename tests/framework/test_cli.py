#!/usr/bin/env python3
"""The command line: help, version, usage errors, inspect, plugins, report."""
import json, os
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}

p = run(o, "--help", env=env)
check(p.returncode == 0 and "usage: facegraph <command>" in p.stdout and "check-plugin FILE.so" in p.stdout, "--help", p)
p = run(o, "--version")
check(p.returncode == 0 and p.stdout.startswith("facegraph ") and "plugin ABI 1.7" in p.stdout, "--version", p)
p = run(o)
check(p.returncode == 2 and "usage:" in p.stderr, "no command: usage, exit 2", p)
p = run(o, "frobnicate")
check(p.returncode == 2 and p.stderr == 'facegraph: unknown command "frobnicate" (see facegraph --help)\n', "unknown command", p)
p = run(o, "run")
check(p.returncode == 2 and "missing GRAPH" in p.stderr, "run without a graph", p)
p = run(o, "run", "g.json", "--bogus")
check(p.returncode == 2 and "unknown option --bogus" in p.stderr, "unknown option", p)
p = run(o, "run", "g.json", "--set")
check(p.returncode == 2 and "--set needs a value" in p.stderr, "--set without value", p)
p = run(o, "run", "a.json", "b.json")
check(p.returncode == 2 and "one graph at a time" in p.stderr, "two graphs", p)

p = run(o, "inspect", "test.mix", env=env)
check(p.returncode == 0 and "test.mix/1 — Mix" in p.stdout and "regions" in p.stdout and "in [1, 8]" in p.stdout
      and "ports depend on the params" in p.stdout, "inspect text", p)
p = run(o, "inspect", "test.source/1", "--json", env=env)
t = json.loads(p.stdout)
check(t["type"] == "test.source/1" and [x["id"] for x in t["params"]] ==
      ["frames", "channels", "value", "label", "noise", "mode", "file"], "inspect --json params")
mode = [x for x in t["params"] if x["id"] == "mode"][0]
check(mode["enum"] == ["flat", "ramp"] and mode["default"] == "ramp", "enum labels and default in inspect --json")
check(t["outputs"] == [{"id": "out", "type": "fg.track/1", "doc": "The track."}], f"outputs {t['outputs']}")
p = run(o, "inspect", "no.such", env=env)
check(p.returncode == 2 and 'unknown node type "no.such"' in p.stderr, "inspect unknown type", p)

p = run(o, "plugins", "--json", env=env)
info = json.loads(p.stdout)
check(o.test_plugins in info["search_path"] and info["refused"] == [], "plugins --json search path", p)
tn = [n["type"] for pl in info["plugins"] if pl["id"] == "fg.test" for n in pl["nodes"]]
check("test.mix/1" in tn and "test.cancel/1" in tn, f"types listed: {tn}")

g = write_graph(o, "g.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"}, "s": {"type": "test.scale", "inputs": {"in": "src.out"}}}})
p = run(o, "validate", g, env=env)
check(p.returncode == 0 and p.stderr.endswith(": ok (2 nodes)\n"), "validate ok", p)
p = run(o, "run", g, "--report", env=env)
lines = p.stdout.splitlines()
check(p.returncode == 0 and lines[0].split()[:3] == ["node", "type", "status"], "report header", p)
check([l.split()[:3] for l in lines[1:3]] == [["src", "test.source/1", "ran"], ["s", "test.scale/1", "ran"]],
      f"report rows {lines}")
check("2 nodes, 2 ran, 0 cached" in p.stderr, "summary line", p)
# Plugin commands: listed in --help, dispatched with their args.
p = run(o, "--help", env=env)
check("testcmd" in p.stdout and "Echo words (framework test) (fg.test)" in p.stdout, "--help lists plugin commands", p)
p = run(o, "testcmd", "hello", "there", env=env)
check(p.returncode == 0 and p.stdout == "hello there\n" and "testcmd: echoed 2 word(s), cache at " in p.stderr,
      "plugin command runs with its args and a host", p)
p = run(o, "testcmd", env=env)
check(p.returncode == 2 and p.stderr == "facegraph testcmd: usage: facegraph testcmd WORD...\n",
      "plugin command's error and exit code", p)

# --help on every command: its own usage on stdout, exit 0, nothing run.
for cmd in ("run", "validate", "plugins", "inspect", "cache"):
    p = run(o, cmd, "--help", env=env)
    check(p.returncode == 0 and p.stdout.startswith(f"usage: facegraph {cmd} ") and p.stderr == "",
          f"{cmd} --help", p)
p = run(o, "run", "g.json", "-h", env=env)
check(p.returncode == 0 and p.stdout.startswith("usage: facegraph run GRAPH") and "--cache-dir DIR" in p.stdout,
      "run GRAPH -h: the help, the graph not run", p)
for sub, first in (("simulate", "usage: facegraph db simulate --out FILE"), ("import", "usage: facegraph db import --db FILE"),
                   ("build", "usage: facegraph db build FILE\n"), ("info", "usage: facegraph db info FILE\n"),
                   ("check", "usage: facegraph db check FILE\n")):
    p = run(o, "db", sub, "--help", env=env)
    check(p.returncode == 0 and p.stdout.startswith(first) and p.stderr == "", f"db {sub} --help", p)
# The bare usage lists the plugin commands too.
p = run(o, env=env)
check(p.returncode == 2 and "\n  db " in p.stderr and "(fg.expression)" in p.stderr and "testcmd" in p.stderr
      and "\n  cache info" in p.stderr, "bare usage lists every command", p)
# Enum values: case ignored, then a unique prefix; an ambiguous or far one is refused.
for value in ("RAMP", "Flat", "fl", "r"):
    p = run(o, "validate", g, "--set", f"src.mode={value}", env=env)
    check(p.returncode == 0, f"enum value {value!r} accepted", p)
p = run(o, "validate", g, "--set", "src.mode=rmp", env=env)
check(p.returncode == 2 and p.stderr == '--set src.mode=rmp: nodes.src.params.mode: expected one of "flat", "ramp", '
      'got "rmp" (did you mean "ramp"?)\n', "enum near miss", p)
p = run(o, "validate", g, "--set", "src.mode=", env=env)
check(p.returncode == 2 and 'got ""\n' in p.stderr, "an empty enum value is no prefix", p)
p = run(o, "inspect", "test.sourse", env=env)
check(p.returncode == 2 and p.stderr == 'facegraph inspect: unknown node type "test.sourse" (did you mean "test.source"?)\n',
      "inspect: did you mean", p)

# cache info / clear: facegraph's own files only, links neither followed nor removed.
import shutil
cd = os.path.join(o.work, "cli-cache")
shutil.rmtree(cd, ignore_errors=True)
os.makedirs(os.path.join(cd, "nodes"))
os.makedirs(os.path.join(cd, "deform-weights"))
os.makedirs(os.path.join(cd, "deform-shapes"))
outside = os.path.join(o.work, "cli-cache-outside")
os.makedirs(outside, exist_ok=True)
def put(rel, size):
    with open(os.path.join(cd, rel) if not rel.startswith("/") else rel, "wb") as f:
        f.write(b"x" * size)
put("nodes/0123456789abcdef.fgn", 3000)
put("nodes/.0123456789abcdef.fgn.tmp-77-0123456789abcdef", 10)
put("nodes/notes.txt", 5)
put("default-6.db", 2048)
put("plugin-index-2.json", 3)
put("espeak-voices-0011.txt", 2)
put("deform-weights/00112233445566ff.bin", 6)
put("deform-shapes/00112233445566ff.bin", 9)
put("notes.txt", 4)
put(os.path.join(outside, "0000000000000000.fgn"), 7)
os.symlink(os.path.join(outside, "0000000000000000.fgn"), os.path.join(cd, "nodes", "1111111111111111.fgn"))
os.symlink(outside, os.path.join(cd, "nodes", "linked"))
p = run(o, "cache", "info", "--cache-dir", cd)
check(p.returncode == 0 and p.stdout == f"cache dir: {cd}\n"
      "node cache             2.9 KiB  2 files\n"
      "plugin index               3 B  1 file\n"
      "default databases      2.0 KiB  1 file\n"
      "voice lists                2 B  1 file\n"
      "deformer weights           6 B  1 file\n"
      "deformed shapes            9 B  1 file\n"
      "total                  5.0 KiB  7 files\n", "cache info", p)
p = run(o, "cache", "clear", env={"FACEGRAPH_CACHE_DIR": cd})
check(p.returncode == 0 and p.stdout.endswith("removed                2.9 KiB  2 files\n"), "cache clear: the node cache", p)
left = sorted(os.listdir(cd)) + sorted(os.listdir(os.path.join(cd, "nodes")))
check(left == ["default-6.db", "deform-shapes", "deform-weights", "espeak-voices-0011.txt", "nodes", "notes.txt",
               "plugin-index-2.json",
               "1111111111111111.fgn", "linked", "notes.txt"], f"cache clear --nodes left the rest: {left}")
p = run(o, "cache", "clear", "--all", "--cache-dir", cd)
left = sorted(os.listdir(cd)) + sorted(os.listdir(os.path.join(cd, "nodes")))
check(p.returncode == 0 and p.stdout.endswith("removed                2.0 KiB  5 files\n")
      and left == ["deform-shapes", "deform-weights", "nodes", "notes.txt", "1111111111111111.fgn", "linked", "notes.txt"]
      and os.listdir(outside) == ["0000000000000000.fgn"], f"cache clear --all: ours only {left}", p)
p = run(o, "cache", "clear", "--nodes", "--all")
check(p.returncode == 2 and p.stderr == "facegraph cache: --nodes and --all exclude each other\n", "cache: exclusive flags", p)
p = run(o, "cache", "frob")
check(p.returncode == 2 and p.stderr == 'facegraph cache: unknown subcommand "frob" '
      '(usage: facegraph cache info|clear [--nodes|--all])\n', "cache: unknown subcommand", p)

# Near misses on the command line: commands (plugin ones too), options, --set nodes.
for argv, want in ((["valdate", "x"], 'facegraph: unknown command "valdate" (did you mean "validate"?)\n'),
                   (["testcm"], 'facegraph: unknown command "testcm" (did you mean "testcmd"?)\n'),
                   (["run", "x.json", "--reprot"], "facegraph run: unknown option --reprot (did you mean --report?)\n"),
                   (["validate", "x.json", "--reprot"],
                    "facegraph validate: unknown option --reprot (see facegraph validate --help)\n"),
                   (["validate", g, "--set", "srcc.frames=2"],
                    '--set srcc.frames=2: no node "srcc" in the graph (did you mean "src"?)\n')):
    p = run(o, *argv, env=env)
    check(p.returncode == 2 and p.stderr == want, f"near miss: {argv}", p)

p = run(o, "check-plugin")
check(p.returncode != 0, "check-plugin without a file fails", p)
# Progress: a real bar with a percentage on a terminal, log lines printed
# above it (never glued to it), erased when the node ends; --quiet and a
# non-terminal stderr get no bar at all.
import pty, re, subprocess, time
slow = write_graph(o, "slow.json", {"facegraph": 1, "nodes": {"work": {"type": "test.slow",
                                                                        "params": {"steps": 20, "ms": 25}}}})


def on_tty(*argv):
    pid, fd = pty.fork()
    if pid == 0:
        os.chdir(o.work)
        os.environ.update(env)
        os.execv(o.runner, [o.runner] + list(argv))
    data = b""
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), data.decode("utf-8")


rc, tty = on_tty("run", slow, "--out", "out")
bars = re.findall(r"\r\x1b\[Kwork \[(#*) *\] +(\d+)%  \d+\.\d s", tty)
check(rc == 0 and len(bars) >= 2, f"a progress bar on a terminal: {tty!r}")
check(bars and bars[-1][1] == "100" and len(bars[-1][0]) == 30, f"the bar reaches 100 %: {bars[-1:]}")
check(all(int(a[1]) <= int(b[1]) for a, b in zip(bars, bars[1:])), "the percentage only grows")
check("\r\x1b[Kwork: half way\r\n" in tty, f"a log line erases the bar and has its own line: {tty!r}")
check(re.search(r"\r\x1b\[Kfacegraph: .*slow\.json: 1 nodes, 1 ran", tty) is not None,
      f"the bar is erased before the summary: {tty!r}")
rc, tty = on_tty("run", slow, "--out", "out", "--quiet")
check(rc == 0 and tty == "", f"--quiet: no bar, no log, no summary on a terminal: {tty!r}")
p = run(o, "run", slow, "--out", "out", env=env)
check(p.returncode == 0 and "\r" not in p.stderr and "\x1b" not in p.stderr and "%" not in p.stderr
      and "work: half way\n" in p.stderr, f"stderr not a terminal: log lines only, no bar: {p.stderr!r}")
done()
