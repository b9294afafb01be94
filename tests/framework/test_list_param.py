#!/usr/bin/env python3
"""A LIST param (an array of numbers): the graph's numbers reach the plugin
exactly, --set takes a JSON array, and a bad element is refused with the
file position and JSON path of that element."""
import os, struct
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}


def track(out):
    b = open(os.path.join(o.work, out, "l.npy"), "rb").read()
    hlen = struct.unpack("<H", b[8:10])[0]
    data = b[10 + hlen:]
    return list(struct.unpack("<%df" % (len(data) // 4), data))


def graph(name, values=None):
    params = {} if values is None else {"values": values}
    return write_graph(o, name, {"facegraph": 1, "nodes": {
        "l": {"type": "test.list", "params": params},
        "p": {"type": "fg.probe", "inputs": {"in": "l.out"}, "params": {"path": "l"}}}})


p = run(o, "run", graph("default.json"), "--out", "out1", "--quiet", env=env)
check(p.returncode == 0 and track("out1") == [0.5, -1.0, 2.0], "the default [0.5, -1, 2] arrives", p)

p = run(o, "run", graph("given.json", [0.25, 10, -10, 3]), "--out", "out2", "--quiet", env=env)
check(p.returncode == 0 and track("out2") == [0.25, 10.0, -10.0, 3.0], "the graph's list arrives", p)

p = run(o, "run", graph("set.json"), "--out", "out3", "--quiet", "--set", "l.values=[1,2,3,4]", env=env)
check(p.returncode == 0 and track("out3") == [1.0, 2.0, 3.0, 4.0], "--set l.values=[1,2,3,4]", p)

p = run(o, "run", graph("empty.json", []), "--out", "out4", "--quiet", env=env)
check(p.returncode == 0 and track("out4") == [], "an empty list", p)

bad = graph("bad.json", [1, 20, 3])
p = run(o, "validate", bad, env=env)
# Line 9, column 11 of the file json.dump wrote: the 20 itself.
check(p.returncode == 2 and
      "bad.json:9:11: nodes.l.params.values[1]: expected number in [-10, 10], got 20" in p.stderr,
      "an element out of range: refused at its file position and JSON path", p)

p = run(o, "validate", graph("str.json", [1, "a"]), env=env)
check(p.returncode == 2 and 'nodes.l.params.values[1]: expected number in [-10, 10], got "a"' in p.stderr,
      "a string element: refused at its JSON path", p)

p = run(o, "validate", graph("notlist.json", "1,2"), env=env)
check(p.returncode == 2 and 'nodes.l.params.values: expected a list of numbers in [-10, 10], got "1,2"' in p.stderr,
      "not an array: refused", p)

p = run(o, "validate", graph("set2.json"), "--set", "l.values=[0,11]", env=env)
check(p.returncode == 2 and "values[1]: expected number in [-10, 10], got 11" in p.stderr,
      "--set with a bad element: refused naming the element", p)

p = run(o, "inspect", "test.list", env=env)
check(p.returncode == 0 and "values           list    default [0.5, -1, 2], each in [-10, 10]" in p.stdout,
      "inspect shows a list param", p)
done()
