#!/usr/bin/env python3
"""Hostile graph files made on the fly (too big to commit, or many of them):
each one exits 2 with one bounded line that names the file and a location,
no crash, and writes nothing."""
import json, os, re, subprocess
from fwtest import *

o = args()
env = dict(os.environ, FACEGRAPH_PLUGIN_PATH=f"{o.plugins}:{o.test_plugins}")
out = os.path.join(o.work, "out")


def validate(name, data, cmd="run"):
    path = os.path.join(o.work, name)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode("utf-8"))
    p = subprocess.run([o.runner, cmd, name, "--out", out, "--quiet"], cwd=o.work, env=env,
                       capture_output=True, timeout=50)
    return p, p.stderr.decode("utf-8")  # every message must be valid UTF-8


def one_line(name, data, expect, cmd="run"):
    """Exit 2, exactly one line, starting with `expect` (a regex)."""
    p, err = validate(name, data, cmd)
    lines = err.splitlines()
    check(p.returncode == 2, f"{name}: exit 2, got {p.returncode}: {err[:300]!r}")
    check(len(lines) == 1, f"{name}: one line, got {len(lines)}: {err[:300]!r}")
    check(bool(re.match(expect, err)), f"{name}: message {err[:300]!r} matches {expect!r}")
    check(len(err) < 1000, f"{name}: message bounded, got {len(err)} bytes")
    check(not os.path.exists(out), f"{name}: nothing written")


# Size: a 50 MB file is refused before it is indexed.
big = b'{"facegraph": 1, "nodes": {}, "ui": {"pad": "' + b"x" * (50 << 20) + b'"}}'
one_line("big50.json", big, r"big50\.json: graph file is larger than 1 MiB$")
# Just under the limit it is read, indexed and validated.
keys = ",".join(["[0,0.5]"] * 120000)
g = '{"facegraph": 1, "nodes": {"src": {"type": "test.source"}}, "ui": {"keys": [' + keys + "]}}"
check(len(g) < 1 << 20, "the near-limit graph is under 1 MiB")
p, err = validate("near_limit.json", g, "validate")
check(p.returncode == 0, f"a graph just under 1 MiB validates: {err[:300]!r}")

# Nesting far past the limit, in arrays and objects.
one_line("deep_arrays.json", '{"facegraph": 1, "nodes": {}, "ui": {"a": ' + "[" * 200000 + "]" * 200000 + "}}",
         r"deep_arrays\.json:1:\d+: malformed JSON: nesting deeper than 1000 levels$")
one_line("deep_objects.json", '{"facegraph": 1, "nodes": {}, "ui": ' + '{"a":' * 50000 + "1" + "}" * 50000 + "}",
         r"deep_objects\.json:1:\d+: malformed JSON: nesting deeper than 1000 levels$")

# Huge values quoted in messages stay short; the line is still one line.
# (A type id has no length limit: plugins may declare long ones.)
one_line("long_type.json", json.dumps({"facegraph": 1, "nodes": {"a": {"type": "t" * 200000}}}),
         r"long_type\.json:1:\d+: nodes\.a\.type: unknown node type \"t+\.\.\.$")
one_line("long_id.json", json.dumps({"facegraph": 1, "nodes": {"9" * 100000: {"type": "test.source"}}}),
         r"long_id\.json:1:27: nodes\.9+\.\.\.: malformed node id")
one_line("long_label.json", json.dumps({"facegraph": 1, "nodes": {"a": {"type": "test.source",
                                        "params": {"l" * 300000: 1}}}}),
         r"long_label\.json:1:\d+: nodes\.a\.params\.l+\.\.\.: unknown param")
one_line("newline_in_value.json", json.dumps({"facegraph": 1, "nodes": {"a": {"type": "test.source",
                                              "params": {"frames": "four\nfive\r\nsix"}}}}),
         r"newline_in_value\.json:1:\d+: nodes\.a\.params\.frames: expected integer in \[0, 1000000\], got \"four\\nfive")

# A long cycle is one line, bounded.
nodes = {f"n{i}": {"type": "test.scale", "inputs": {"in": f"n{(i + 1) % 5000}.out"}} for i in range(5000)}
one_line("long_cycle.json", json.dumps({"facegraph": 1, "nodes": nodes}), r"long_cycle\.json:1:\d+: nodes\.n0\.inputs\.in: cycle: n0 -> ")

# Every prefix and bad UTF-8 byte is covered in-process by test_json_pos.c;
# here a few through the runner, to see them end to end.
good = json.dumps({"facegraph": 1, "name": "caf\u00e9 \u2014 \U0001F600", "nodes": {
    "src": {"type": "test.source", "params": {"frames": 4, "value": -1.5e-3, "noise": True}},
    "s": {"type": "test.scale", "inputs": {"in": "src.out"}}}}, ensure_ascii=False).encode("utf-8")
p, err = validate("good.json", good, "validate")
check(p.returncode == 0, f"the full graph validates: {err!r}")
for n in (1, 14, 40, len(good) // 2, len(good) - 1):
    one_line(f"prefix{n}.json", good[:n], rf"prefix{n}\.json:\d+:\d+: malformed JSON: ")
for i, b in enumerate([b"\xff", b"\xed\xa0\x80", b"\xc3"]):
    one_line(f"bytes{i}.json", b'{"facegraph": 1, "nodes": {"s' + b + b'": {"type": "test.source"}}}',
             rf"bytes{i}\.json:1:30: malformed JSON: invalid UTF-8 in string")
done()
