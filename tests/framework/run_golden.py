#!/usr/bin/env python3
"""Run one golden case: the runner's exit code and its exact stderr.

A case file (tests/framework/golden/NAME.txt) holds header lines, a line
'---', then the expected stderr verbatim.  Headers:
  graph: PATH        graph file, relative to the source dir (as messages show it)
  cmd: run|validate  default run
  args: ...          extra arguments (shell-split)
  exit: N            expected exit code
In the expected text {SRC} is the source dir and {OUT} the output dir.
A case that exits 2 must also leave the output dir absent: nothing written.
"""
import argparse, os, shlex, shutil, subprocess, sys

ap = argparse.ArgumentParser()
for a in ("--runner", "--source", "--work", "--case"):
    ap.add_argument(a, required=True)
o = ap.parse_args()

text = open(o.case, encoding="utf-8").read()
head, sep, expected = text.partition("---\n")
if not sep:
    sys.exit(f"{o.case}: no '---' line")
hdr = {}
for line in head.splitlines():
    if line.strip():
        k, _, v = line.partition(":")
        hdr[k.strip()] = v.strip()
name = os.path.splitext(os.path.basename(o.case))[0]
out = os.path.join(os.path.abspath(o.work), name, "out")
shutil.rmtree(os.path.dirname(out), ignore_errors=True)
os.makedirs(os.path.dirname(out))
cmd = [o.runner, hdr.get("cmd", "run"), hdr["graph"], "--out", out, "--quiet"] + shlex.split(hdr.get("args", ""))
p = subprocess.run(cmd, cwd=o.source, capture_output=True, text=True, timeout=50)
expected = expected.replace("{SRC}", os.path.abspath(o.source)).replace("{OUT}", out)
ok = True
if p.returncode != int(hdr["exit"]):
    print(f"exit code {p.returncode}, expected {hdr['exit']}")
    ok = False
if p.stderr != expected:
    print("stderr differs.\n--- expected\n" + expected + "--- got\n" + p.stderr + "---")
    ok = False
if int(hdr["exit"]) == 2 and os.path.exists(out):
    print(f"invalid input, yet {out} was created: {os.listdir(out)}")
    ok = False
print("command:", " ".join(shlex.quote(c) for c in cmd))
sys.exit(0 if ok else 1)
