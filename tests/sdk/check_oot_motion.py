#!/usr/bin/env python3
"""Check the probe outputs of tests/sdk/oot_motion_graph.json exactly.

usage: check_oot_motion.py OUT_DIR
stack (count 3, gain 0.5, motion0 = lips, motion2 = ease(lips, tau 0.1 s))
must hold the lips' shapes twice, weights 0.5 × lips for the first J and
0.5 × the low-passed lips for the next J, and name its shapes in0.* / in2.*;
oot.motion.csv must have written those weights to csv/stacked.csv.
Reads .npy with the standard library only (check_outputs.load_npy).
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_outputs import load_npy  # noqa: E402


def main():
    out = sys.argv[1]
    (f, j), lw = load_npy(os.path.join(out, "lips.weights.npy"))
    (j2, d), ls = load_npy(os.path.join(out, "lips.shapes.npy"))
    (sf, sj), sw = load_npy(os.path.join(out, "stacked.weights.npy"))
    (sj2, sd), ss = load_npy(os.path.join(out, "stacked.shapes.npy"))
    meta = json.load(open(os.path.join(out, "stacked.json")))
    lips = json.load(open(os.path.join(out, "lips.json")))
    problems = []
    if f < 10 or j < 1 or j2 != j:
        problems.append(f"lips motion has {f} frames, {j} / {j2} shapes")
    if (sf, sj, sj2, sd) != (f, 2 * j, 2 * j, d):
        problems.append(f"stacked is {sf}×{sj} weights, {sj2}×{sd} shapes; expected {f}×{2*j}, {2*j}×{d}")
    if problems:
        print("\n".join(problems))
        return 1
    if ss != ls + ls:
        problems.append("stacked shapes are not the lips' shapes twice")
    a = 1.0 - math.exp(-1.0 / (0.1 * lips["fps"]))
    worst = 0.0
    for k in range(j):
        y = lw[k]
        for fr in range(f):
            w = lw[fr * j + k]
            y += a * (w - y)
            worst = max(worst, abs(sw[fr * sj + k] - 0.5 * w), abs(sw[fr * sj + j + k] - 0.5 * y))
    if worst > 1e-6:
        problems.append(f"stacked weights differ from 0.5 × (lips, eased lips) by {worst:g}")
    names = [f"in0.{n}" for n in lips["shape_names"]] + [f"in2.{n}" for n in lips["shape_names"]]
    if meta["shape_names"] != names:
        problems.append(f"shape names {meta['shape_names']}, expected {names}")
    # oot.motion.csv wrote the same weights, one row per frame (%.9g).
    rows = open(os.path.join(out, "csv", "stacked.csv")).read().splitlines()
    if len(rows) != f:
        problems.append(f"stacked.csv has {len(rows)} rows, expected {f}")
    else:
        for fr, row in enumerate(rows):
            vals = [float(x) for x in row.split(",")]
            if len(vals) != sj or any(abs(v - sw[fr * sj + k]) > 1e-6 * max(1.0, abs(v)) for k, v in enumerate(vals)):
                problems.append(f"stacked.csv row {fr} differs from stacked.weights.npy")
                break
    if meta["space"] != lips["space"] or meta["fps"] != lips["fps"]:
        problems.append("space or fps changed")
    # The eased motion must really differ (tau 0.1 s at 100 fps smooths).
    if max(abs(sw[fr * sj + j + k] - sw[fr * sj + k]) for fr in range(f) for k in range(j)) < 1e-3:
        problems.append("the eased half equals the raw half: ease did nothing")
    for p in problems:
        print(f"check_oot_motion: {p}")
    if not problems:
        print(f"check_oot_motion: OK ({f} frames, {j} shapes per input, max error {worst:.2g})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
