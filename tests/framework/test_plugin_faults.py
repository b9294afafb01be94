#!/usr/bin/env python3
"""Faulty plugins are refused with a reason while the rest still load."""
import json, os
from fwtest import *

o = args()
bad = o.bad_plugins
# Real plugins first, then the test ones, then the faulty ones: the
# duplicate of fg.probe must come after the real probe to be the refused one.
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}:{bad}"}
p = run(o, "plugins", "--json", env=env)
check(p.returncode == 0, "plugins --json exits 0", p)
info = json.loads(p.stdout)
loaded = {pl["id"] for pl in info["plugins"]}
check({"fg.probe", "fg.test"} <= loaded, f"good plugins still load: {sorted(loaded)}")
refused = {os.path.basename(r["file"]): r["reason"] for r in info["refused"]}
expect = {
    "fg_bad_abi.so": "built for ABI 2 (this host speaks ABI 1)",
    "fg_abi_v2_only.so": "built for ABI 2 (no facegraph_plugin_v1; this host speaks ABI 1)",
    "fg_no_entry.so": "not a facegraph plugin: no facegraph_plugin_v1 symbol",
    "fg_dup_type.so": "duplicate node type fg.probe/1: already provided by "
                      + os.path.join(o.plugins, "fg_probe.so"),
}
for f, reason in expect.items():
    check(refused.get(f) == reason, f"{f} refused with {reason!r}, got {refused.get(f)!r}")
nl = refused.get("fg_not_loadable.so", "")
check(nl.startswith("cannot load: ") and "fg_symbol_that_does_not_exist" in nl,
      f"unloadable library refused with dlerror, got {nl!r}")
check(len(refused) == 5, f"exactly the five faulty plugins are refused: {sorted(refused)}")
probe = [pl for pl in info["plugins"] if pl["id"] == "fg.probe"][0]
check(probe["file"] == os.path.join(o.plugins, "fg_probe.so"), "the first fg.probe loaded wins")

# The text listing says the same, and a run still works with refusals
# around (they are warned about, not fatal).
p = run(o, "plugins", env=env)
check("refused (5):" in p.stdout and "fg_bad_abi.so: built for ABI 2" in p.stdout, "text listing shows refusals", p)
g = write_graph(o, "ok.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source"},
    "dump": {"type": "fg.probe", "inputs": {"in": "src.out"}, "params": {"path": "src"}}}})
p = run(o, "run", g, "--out", "out", env=env)
check(p.returncode == 0 and os.path.exists(os.path.join(o.work, "out", "src.npy")), "graph runs beside refused plugins", p)
check("facegraph: warning: plugin " in p.stderr and "fg_no_entry.so refused: not a facegraph plugin" in p.stderr,
      "run warns about refused plugins", p)
p = run(o, "run", g, "--out", "out", "--quiet", env=env)
check(p.returncode == 0 and p.stderr == "", "--quiet silences warnings and the summary", p)

# A graph file cannot name a plugin file: a path as type is just unknown.
g2 = write_graph(o, "path_type.json", {"facegraph": 1, "nodes": {
    "x": {"type": os.path.join(bad, "fg_dup_type.so")}}})
p = run(o, "validate", g2, env=env)
check(p.returncode == 2 and "malformed node type" in p.stderr, "a file path as node type is refused", p)

# FACEGRAPH_PLUGIN_PATH is the only way in: without it the test types are unknown.
env2 = {"FACEGRAPH_PLUGIN_PATH": ""}
p = run(o, "validate", g, env=env2)
check(p.returncode == 2 and 'unknown node type "test.source"' in p.stderr, "no test plugins without the path", p)
p = run(o, "plugins", "--json", env=env2)
check(any(pl["id"] == "fg.probe" for pl in json.loads(p.stdout)["plugins"]),
      "the runner finds its own plugins with no env var (exe-relative dir)", p)
done()
