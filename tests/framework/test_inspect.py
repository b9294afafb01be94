#!/usr/bin/env python3
"""`facegraph inspect TYPE` of a type whose ports depend on its params shows
the ports a node with the default params has, and says so."""
import json
from fwtest import *

o = args()
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}"}

# test.mix: regions = 2 by default -> inputs r0 (required) and r1 (optional).
p = run(o, "inspect", "test.mix", env=env)
check(p.returncode == 0, "inspect test.mix exits 0", p)
out = p.stdout
check("(ports depend on the params; shown: those of the default params)" in out, "says the ports depend on params", p)
check("inputs:\n  r0               fg.track/1     \n  r1               fg.track/1     optional \n" in out,
      "shows the default params' inputs", p)
check("inputs: none" not in out, "does not say there are no inputs", p)
p = run(o, "inspect", "test.mix", "--json", env=env)
d = json.loads(p.stdout) if p.returncode == 0 else {}
check(d.get("dynamic_ports") is True and [(x["id"], x["optional"]) for x in d.get("inputs", [])] ==
      [("r0", False), ("r1", True)] and [x["id"] for x in d.get("outputs", [])] == ["out"],
      f"--json lists the default params' ports: {d.get('inputs')}", p)

# The real mixer: the default layout (left_right) has two region inputs.
p = run(o, "inspect", "fg.face.mixer", "--json", env=env)
d = json.loads(p.stdout) if p.returncode == 0 else {}
check([x["id"] for x in d.get("inputs", [])] == ["mesh", "right", "left"], f"fg.face.mixer: {d.get('inputs')}", p)
p = run(o, "inspect", "fg.face.mixer", env=env)
check(p.returncode == 0 and "\n  right            fg.motion/1    optional " in p.stdout, "fg.face.mixer text", p)

# The plugins listing shows them too.
p = run(o, "plugins", env=env)
check("      inputs: r0:fg.track/1 r1:fg.track/1 (with the default params; depend on params)\n" in p.stdout,
      "plugins lists the default params' ports", p)

# A type with static ports has no such note.
p = run(o, "inspect", "fg.probe", env=env)
check(p.returncode == 0 and "depend on the params" not in p.stdout and "inputs:\n  in " in p.stdout,
      "static ports are shown as declared", p)
done()
