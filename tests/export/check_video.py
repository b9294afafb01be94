#!/usr/bin/env python3
"""check_video.py VIDEO_GEN DIR: make the clip, then check it with ffprobe
(stream types, codec, size, frame count, frame rate, durations) and compare
a decoded frame with the renderer's own pixels."""
import json, subprocess, sys

gen, d = sys.argv[1], sys.argv[2]
subprocess.run([gen, "ok", d], check=True)
clip = f"{d}/clip.mp4"
info = json.loads(subprocess.run(
    ["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-show_format", "-of", "json",
     clip], check=True, capture_output=True, text=True).stdout)
v = [s for s in info["streams"] if s["codec_type"] == "video"]
a = [s for s in info["streams"] if s["codec_type"] == "audio"]
assert len(v) == 1 and len(a) == 1, info["streams"]
v, a = v[0], a[0]
print(f"video {v['codec_name']} {v['pix_fmt']} {v['width']}x{v['height']} "
      f"{v['nb_read_frames']} frames at {v['r_frame_rate']}, {v['duration']} s; "
      f"audio {a['codec_name']} {a['sample_rate']} Hz {a['duration']} s")
assert v["codec_name"] == "h264" and v["pix_fmt"] == "yuv420p"
assert (v["width"], v["height"]) == (160, 120)
assert int(v["nb_read_frames"]) == 120, "frame count must equal the motion's"
assert v["r_frame_rate"] == "100/1"
assert abs(float(v["duration"]) - 1.2) < 0.011
assert a["codec_name"] == "aac" and int(a["channels"]) == 1
assert abs(float(a["duration"]) - 1.2) < 0.05, "audio duration must match the clip (1.2 s)"

raw = subprocess.run(["ffmpeg", "-v", "error", "-i", clip, "-vf", "select=eq(n\\,60)",
                      "-vframes", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                     check=True, capture_output=True).stdout
ref = open(f"{d}/frame60.rgb", "rb").read()
assert len(raw) == len(ref) == 160 * 120 * 3, (len(raw), len(ref))
mad = sum(abs(x - y) for x, y in zip(raw, ref)) / len(ref)
print(f"frame 60: mean |decoded - rendered| = {mad:.2f} / 255")
assert mad < 4.0, "the decoded frame is not the rendered frame"
