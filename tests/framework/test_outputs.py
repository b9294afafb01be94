#!/usr/bin/env python3
"""Outputs: under --out only, atomic, nothing written when the graph is bad."""
import os
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}


def files_under(d):
    return sorted(os.path.relpath(os.path.join(r, f), d) for r, _, fs in os.walk(d) for f in fs)


def writer_graph(name, path, fail=False, extra=None):
    nodes = {"src": {"type": "test.source", "params": {"frames": 5}},
             "write": {"type": "test.writer", "inputs": {"in": "src.out"}, "params": {"path": path, "fail": fail}}}
    nodes.update(extra or {})
    return write_graph(o, name, {"facegraph": 1, "nodes": nodes})


# A good write lands in place, default --out is ./out.
g = writer_graph("good.json", "deep/dir/result.txt")
p = run(o, "run", g, "--quiet", env=env)
check(p.returncode == 0, "writer runs", p)
out = os.path.join(o.work, "out")
check(files_under(out) == ["deep/dir/result.txt"], f"only the result, no temp files: {files_under(out) if os.path.isdir(out) else None}")
check(open(os.path.join(out, "deep/dir/result.txt")).read() == "frames 5\n", "result content")

# A failing write leaves neither a file nor its temporary; an earlier good
# file at the same path stays as it was.
g = writer_graph("fail.json", "deep/dir/result.txt", fail=True)
p = run(o, "run", g, "--quiet", env=env)
check(p.returncode == 1 and "node 'write' (test.writer/1): failed after writing half of" in p.stderr, "failed write exits 1", p)
check(files_under(out) == ["deep/dir/result.txt"], f"no half-written or temp file after a failure: {files_under(out)}")
check(open(os.path.join(out, "deep/dir/result.txt")).read() == "frames 5\n", "the old file is untouched")

# Invalid graph: nothing is written at all, not even the out dir.
g = writer_graph("invalid.json", "x.txt", extra={"bad": {"type": "test.scale", "params": {"factor": 1000}}})
p = run(o, "run", g, "--out", "fresh", "--quiet", env=env)
check(p.returncode == 2 and not os.path.exists(os.path.join(o.work, "fresh")), "invalid graph writes nothing", p)

# Escapes are refused unless allowed; with --allow-outside-out they work.
g = writer_graph("escape.json", "../escaped.txt")
p = run(o, "run", g, "--out", "o2", "--quiet", env=env)
check(p.returncode == 2 and "leaves the output folder" in p.stderr, "escape refused", p)
check(not os.path.exists(os.path.join(o.work, "escaped.txt")), "escape not written")
p = run(o, "run", g, "--out", "o2", "--quiet", "--allow-outside-out", env=env)
check(p.returncode == 0 and os.path.exists(os.path.join(o.work, "escaped.txt")), "--allow-outside-out permits it", p)
absolute = os.path.join(o.work, "abs.txt")
g = writer_graph("abs.json", absolute)
p = run(o, "run", g, "--out", "o3", "--quiet", env=env)
check(p.returncode == 2 and "is absolute" in p.stderr and not os.path.exists(absolute), "absolute refused", p)
p = run(o, "run", g, "--out", "o3", "--quiet", "--allow-outside-out", env=env)
check(p.returncode == 0 and os.path.exists(absolute), "absolute allowed on request", p)
# A path that climbs out and back in is fine: it stays under --out.
g = writer_graph("inout.json", "a/../b/c.txt")
p = run(o, "run", g, "--out", "o4", "--quiet", env=env)
check(p.returncode == 0 and files_under(os.path.join(o.work, "o4")) == ["b/c.txt"], "a/../b stays inside", p)

# --set reaches params, and outputs are byte-identical run to run.
g = write_graph(o, "probe.json", {"facegraph": 1, "seed": 3, "nodes": {
    "src": {"type": "test.source", "params": {"noise": True}},
    "dump": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "p"}}}})
p1 = run(o, "run", g, "--out", "d1", "--quiet", "--set", "src.frames=7", env=env)
p2 = run(o, "run", g, "--out=d2", "--quiet", "--set=src.frames=7", env=env)
check(p1.returncode == 0 and p2.returncode == 0, "probe runs", p1)
a = open(os.path.join(o.work, "d1/p.npy"), "rb").read()
b = open(os.path.join(o.work, "d2/p.npy"), "rb").read()
check(a == b, "same inputs and seed: byte-identical outputs")
check(b"'shape': (7, 2)" in a, "--set src.frames=7 took effect")
p3 = run(o, "run", g, "--out", "d3", "--quiet", "--set", "src.frames=7", "--set", "dump.path=p", env=env)
c = open(os.path.join(o.work, "d3/p.npy"), "rb").read()
check(c == a, "--set of a string param (output path)")
done()
