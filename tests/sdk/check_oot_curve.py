#!/usr/bin/env python3
"""tests/sdk/oot_curve_graph.json's probes: the out-of-tree loudness node's
`shape` curve, evaluated by the host (h->curve_eval), gives the numbers
fg.intensity.curve gives for the same curve, bit for bit: shaped = raw x
curve in float32, frame by frame.

usage: check_oot_curve.py OUT_DIR"""
import os, struct, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_outputs import load_npy  # noqa: E402


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


out = sys.argv[1]
(fr, _), raw = load_npy(os.path.join(out, "raw.npy"))
(fs, _), shaped = load_npy(os.path.join(out, "shaped.npy"))
(fc, _), curve = load_npy(os.path.join(out, "curve.npy"))
problems = []
if not fr == fs == fc:
    problems.append("frame counts differ: raw %d, shaped %d, curve %d" % (fr, fs, fc))
elif any(f32(r * c) != s for r, c, s in zip(raw, curve, shaped)):
    bad = next(i for i, (r, c, s) in enumerate(zip(raw, curve, shaped)) if f32(r * c) != s)
    problems.append("frame %d: %r x %r != %r" % (bad, raw[bad], curve[bad], shaped[bad]))
if max(curve) - min(curve) < 0.1:
    problems.append("the random walk hardly moves (%g..%g): the test would not see a wrong curve" % (min(curve), max(curve)))
if problems:
    print("\n".join(problems))
    sys.exit(1)
print("oot_curve: %d frames, the host's curve equals fg.intensity.curve's (%.3f..%.3f)" % (fc, min(curve), max(curve)))
