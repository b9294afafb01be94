#!/usr/bin/env python3
"""Write the committed seeds of the capture fuzzers (tests/fuzz/seeds/c3d/,
tests/fuzz/seeds/csv/): small takes in every variant the readers handle,
made by the C3D and CSV writers of tests/expression/test_import.py (taken
from that file, so the seeds follow its format).  Rerun after changing
those writers: python3 tests/fuzz/seeds/make_capture_seeds.py"""
import ast, os, struct

here = os.path.dirname(os.path.abspath(__file__))
test = os.path.join(here, "..", "..", "expression", "test_import.py")
tree = ast.parse(open(test).read())
ns = {"struct": struct}
fns = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name in ("c3d_bytes", "write_csv")]
exec(compile(ast.Module(body=fns, type_ignores=[]), test, "exec"), ns)

labels = ["lip_l", "lip_r", "jaw"]
frames = [[(10.0 + f, -20.0 + 0.5 * f, 300.0 - f) for _ in labels] for f in range(4)]
gap = [list(fr) for fr in frames]
gap[2][1] = None
c3d = {
    "float_intel.c3d": dict(),
    "int_mips_m.c3d": dict(use_float=False, proc=86, units="m", scale=0.00001),
    "float_dec_cm.c3d": dict(proc=85, units="cm"),
    "int_intel_gap.c3d": dict(use_float=False, frames=gap),
}
os.makedirs(os.path.join(here, "c3d"), exist_ok=True)
for name, kw in c3d.items():
    fr = kw.pop("frames", frames)
    with open(os.path.join(here, "c3d", name), "wb") as f:
        f.write(ns["c3d_bytes"](labels, fr, 120.0, **kw))
os.makedirs(os.path.join(here, "csv"), exist_ok=True)
ns["write_csv"](os.path.join(here, "csv", "take.csv"), labels, frames, 100.0)
ns["write_csv"](os.path.join(here, "csv", "gap.csv"), labels, gap, 100.0)
with open(os.path.join(here, "csv", "no_frame_col.csv"), "w") as f:
    f.write("time,jaw_x,jaw_y,jaw_z\n0,1,2,3\n0.01,1.5,2,3\n0.02,,2,3\n")
