#!/usr/bin/env python3
"""Check the probe outputs of tests/sdk/example_graph.json exactly.

usage: check_outputs.py OUT_DIR
test.source gives track ch0 = f, ch1 = f mod 4 (40 frames) and a motion with
weights a = f/10, b = 1 - f/20, mean = 1.  example.smooth (window 3) must be
the centred moving average, shrunk at the ends; example.gain (2.5, keeping
constant shapes) must scale a and b and leave the mean and the shapes alone.
Reads .npy with the standard library only.
"""
import ast
import glob
import os
import struct
import sys


def load_npy(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:6] != b"\x93NUMPY":
        raise ValueError(f"{path}: not a .npy file")
    major = data[6]
    hlen_size = 2 if major == 1 else 4
    hlen = int.from_bytes(data[8:8 + hlen_size], "little")
    header = ast.literal_eval(data[8 + hlen_size:8 + hlen_size + hlen].decode("latin1"))
    if header["descr"] != "<f4" or header["fortran_order"]:
        raise ValueError(f"{path}: expected little-endian float32 in C order, got {header}")
    shape = tuple(header["shape"])
    count = 1
    for s in shape:
        count *= s
    body = data[8 + hlen_size + hlen:]
    values = struct.unpack(f"<{count}f", body[:4 * count])
    return shape, list(values)


def find(out, stem, array=None):
    names = [f"{stem}.{array}.npy"] if array else [f"{stem}.npy", f"{stem}.data.npy"]
    for n in names:
        if os.path.exists(os.path.join(out, n)):
            return load_npy(os.path.join(out, n))
    raise FileNotFoundError(f"none of {names} in {out} (have: {sorted(os.listdir(out))})")


def close(a, b, tol=1e-6):
    return abs(a - b) <= tol * max(1.0, abs(b))


def main():
    out = sys.argv[1]
    errors = []
    F = 40
    shape, track = find(out, "src_track")
    if shape != (F, 2):
        errors.append(f"src_track shape {shape}, expected ({F}, 2)")
    shape, smooth = find(out, "smooth")
    if shape != (F, 2):
        errors.append(f"smooth shape {shape}, expected ({F}, 2)")
    for f in range(F):
        lo, hi = max(0, f - 1), min(F - 1, f + 1)
        for c in range(2):
            want = sum(track[g * 2 + c] for g in range(lo, hi + 1)) / (hi - lo + 1)
            if not close(smooth[f * 2 + c], want):
                errors.append(f"smooth[{f},{c}] = {smooth[f * 2 + c]}, expected {want}")
    # The exact ends: (0 + 1) / 2 and ((F-2) + (F-1)) / 2.
    if smooth[0] != 0.5 or smooth[(F - 1) * 2] != F - 1.5:
        errors.append(f"smooth ends {smooth[0]}, {smooth[(F - 1) * 2]}")

    wshape, w_in = find(out, "src_motion", "weights")
    gshape, w_out = find(out, "gain", "weights")
    if wshape != (F, 3) or gshape != (F, 3):
        errors.append(f"weights shapes {wshape} -> {gshape}, expected ({F}, 3)")
    for f in range(F):
        for j, g in ((0, 2.5), (1, 2.5), (2, 1.0)):
            want = w_in[f * 3 + j] * g
            if not close(w_out[f * 3 + j], want):
                errors.append(f"gain weights[{f},{j}] = {w_out[f * 3 + j]}, expected {want}")
    if not close(w_out[3 * 10], 2.5):  # a = 10/10 = 1 at frame 10
        errors.append(f"gain weights[10,0] = {w_out[30]}, expected 2.5")
    _, s_in = find(out, "src_motion", "shapes")
    _, s_out = find(out, "gain", "shapes")
    if s_in != s_out:
        errors.append("example.gain changed the shapes")

    for e in errors[:20]:
        print("check_outputs:", e)
    print(f"check_outputs: {len(errors)} errors in {out} ({len(glob.glob(os.path.join(out, '*.npy')))} .npy files)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
