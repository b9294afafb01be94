#!/usr/bin/env python3
"""Outputs under hostile conditions: a full disk, planted symbolic links,
kills, outputs that clash with inputs or with each other."""
import os, shutil, signal, subprocess, time
from fwtest import *

o = args()
scratch = os.path.join(o.work, "scratch")  # ffmpeg's WAV and log: nameless files here
os.makedirs(scratch)
# libespeak-ng's audio layer starts a PulseAudio client, which makes its
# runtime folder in TMPDIR when the user's is gone: give it its own.
env = {"FACEGRAPH_PLUGIN_PATH": f"{o.plugins}:{o.test_plugins}", "TMPDIR": scratch,
       "PULSE_RUNTIME_PATH": os.path.join(o.work, "pulse-runtime")}
have_ffmpeg = shutil.which("ffmpeg") is not None
full_env = dict(os.environ, **env)


def files_under(d):
    return sorted(os.path.relpath(os.path.join(r, f), d) for r, _, fs in os.walk(d) for f in fs)


def temps_under(d):
    return [f for f in files_under(d) if ".tmp-" in os.path.basename(f)]


def writer(name, path, **params):
    nodes = {"src": {"type": "test.source", "params": {"frames": 5}},
             "write": {"type": "test.writer", "inputs": {"in": "src.out"}, "params": dict(path=path, **params)}}
    return write_graph(o, name, {"facegraph": 1, "nodes": nodes})


def start(*argv):
    return subprocess.Popen([o.runner] + list(argv), cwd=o.work, env=full_env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def wait_for_temp(d, timeout=20):
    end = time.time() + timeout
    while time.time() < end:
        if os.path.isdir(d) and temps_under(d):
            return True
        time.sleep(0.02)
    return False


def video_nodes(text, width, height, preset):
    return {"speech": {"type": "fg.tts.espeak/1", "params": {"text": text}},
            "lips": {"type": "fg.viseme.spline/1", "inputs": {"phonemes": "speech.phonemes"}},
            "head": {"type": "fg.head.default/1"},
            "deform": {"type": "fg.face.deformer/1", "inputs": {"mesh": "head.mesh", "speech": "lips.motion"}},
            "video": {"type": "fg.export.video/1",
                      "inputs": {"mesh": "head.mesh", "motion": "deform.motion", "audio": "speech.audio"},
                      "params": {"out": "clip.mp4", "width": width, "height": height, "preset": preset}}}


def children(pid):
    try:
        return [int(c) for c in open(f"/proc/{pid}/task/{pid}/children").read().split()]
    except OSError:
        return []


# ---- a full disk fails the node and keeps the previous good file ------
full = os.path.join(o.work, "full")
os.makedirs(full)
mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", full], capture_output=True).returncode == 0
if not mounted:
    print("skipped: the full-disk cases need root to mount a small tmpfs")
else:
    try:
        head = {"type": "fg.head.default/1"}
        speech = {"type": "fg.tts.espeak/1", "params": {"text": "Hello."}}
        g = write_graph(o, "png.json", {"facegraph": 1, "nodes": {"head": head, "still": {
            "type": "fg.render.frames/1", "inputs": {"mesh": "head.mesh"},
            "params": {"out": "still", "frame": 0, "width": 32, "height": 32}}}})
        gw = write_graph(o, "wav.json", {"facegraph": 1, "nodes": {"speech": speech, "wav": {
            "type": "fg.export.wav/1", "inputs": {"audio": "speech.audio"}, "params": {"out": "speech.wav"}}}})
        gc = write_graph(o, "cues.json", {"facegraph": 1, "nodes": {"speech": speech, "cues": {
            "type": "fg.export.cues/1", "inputs": {"phonemes": "speech.phonemes"}, "params": {"out": "cues"}}}})
        gg = write_graph(o, "gltf.json", {"facegraph": 1, "nodes": {"head": head, "gltf": {
            "type": "fg.export.gltf/1", "inputs": {"mesh": "head.mesh"}, "params": {"out": "head.gltf"}}}})
        gv = write_graph(o, "video.json", {"facegraph": 1, "nodes": video_nodes("Hello.", 64, 48, "ultrafast")})
        graphs = (g, gw, gc, gv) if have_ffmpeg else (g, gw, gc)
        # glTF only for the full case: the head is bigger than the disk.
        for graph in graphs:
            p = run(o, "run", graph, "--out", full, "--quiet", "--no-cache", env=env)
            check(p.returncode == 0, f"{os.path.basename(graph)}: first run fits", p)
        good = {f: open(os.path.join(full, f), "rb").read() for f in files_under(full)}
        # Fill what is left, then write again: every writer must notice.
        fd = os.open(os.path.join(full, "filler"), os.O_WRONLY | os.O_CREAT)
        try:
            while os.write(fd, b"\0" * 512) > 0:
                pass
        except OSError:
            pass
        os.close(fd)
        cases = [(g, "--set=still.width=400", "still.png"), (gw, "--set=speech.text=Hello there, my good friend.", "speech.wav"),
                 (gc, "--set=speech.text=Hello there, my good friend.", "cues.tsv")]
        if have_ffmpeg:
            cases.append((gv, "--set=video.width=320", "clip.mp4"))
        cases.append((gg, "--set=gltf.units=model", "head.gltf"))
        for graph, change, name in cases:
            p = run(o, "run", graph, "--out", full, "--quiet", "--no-cache", change, env=env)
            check(p.returncode == 1 and "No space left on device" in p.stderr and name in p.stderr,
                  f"{name}: a full disk fails the node with a clear message", p)
        check(all(open(os.path.join(full, f), "rb").read() == b for f, b in good.items()),
              "the previous good files are kept")
        check(temps_under(full) == [], f"no temporary files left on the full disk: {temps_under(full)}")
    finally:
        subprocess.run(["umount", full])

# ---- links under --out are never followed -----------------------------
outside = os.path.join(o.work, "outside")
os.makedirs(outside)
out = os.path.join(o.work, "o-links")
os.makedirs(out)
os.symlink(outside, os.path.join(out, "sub"))
g = writer("link.json", "sub/x.txt")
p = run(o, "run", g, "--out", out, "--quiet", env=env)
check(p.returncode == 1 and "symbolic link" in p.stderr, "a folder link under --out fails the node", p)
check(os.listdir(outside) == [], f"nothing written through the folder link: {os.listdir(outside)}")
# A link deeper down, below a real folder, too.
os.makedirs(os.path.join(out, "real"))
os.symlink(outside, os.path.join(out, "real", "deeper"))
g = writer("deeplink.json", "real/deeper/y.txt")
p = run(o, "run", g, "--out", out, "--quiet", env=env)
check(p.returncode == 1 and "symbolic link" in p.stderr and os.listdir(outside) == [],
      "a link deeper in the output's folder is refused", p)

# Links planted at every temporary name the old scheme could pick
# (".NAME.tmp-PID-N" for the pids the next runs may get) are not written through.
victim = os.path.join(outside, "victim")
last = int(open("/proc/sys/kernel/ns_last_pid").read())
for pid in range(last + 1, last + 3000):
    os.symlink(victim, os.path.join(out, f".planted.txt.tmp-{pid}-1"))
g = writer("planted.json", "planted.txt")
p = run(o, "run", g, "--out", out, "--quiet", env=env)
check(p.returncode == 0 and open(os.path.join(out, "planted.txt")).read() == "frames 5\n", "the output lands", p)
check(not os.path.lexists(victim), "no write through a planted temporary-name link")

# ---- kills: SIGTERM cleans up; kill -9 leftovers go at the next start -
out = os.path.join(o.work, "o-kill")
g = writer("hold.json", "held/result.txt", hold_ms=20000)
for sig, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130)):
    pr = start("run", g, "--out", out, "--quiet")
    check(wait_for_temp(out), f"{sig.name}: the run has its temporary file open")
    pr.send_signal(sig)
    try:
        pr.wait(timeout=20)
    except subprocess.TimeoutExpired:
        pr.kill()
    check(pr.returncode == code, f"{sig.name}: exit {code}, got {pr.returncode}")
    check(temps_under(out) == [], f"{sig.name}: no temporary file left: {temps_under(out)}")

pr = start("run", g, "--out", out, "--quiet")
check(wait_for_temp(out), "kill -9: the run has its temporary file open")
pr.kill()
pr.wait()
left = temps_under(out)
check(len(left) == 1, f"kill -9 leaves its temporary file: {left}")
# A live run's temporary file is not touched by another run's sweep.
live = start("run", writer("hold2.json", "held/live.txt", hold_ms=20000), "--out", out, "--quiet")
end = time.time() + 20
while time.time() < end and len(temps_under(out)) < 2:
    time.sleep(0.02)
live_tmp = [f for f in temps_under(out) if f not in left]
p = run(o, "run", writer("quick.json", "held/quick.txt"), "--out", out, "--quiet", env=env)
check(p.returncode == 0, "a later run succeeds", p)
check(temps_under(out) == live_tmp and live_tmp, f"the dead run's file is swept, the live one's kept: {temps_under(out)}")
live.send_signal(signal.SIGTERM)
live.wait(timeout=20)
check(temps_under(out) == [], f"nothing left at the end: {temps_under(out)}")

# SIGTERM during a video: no MP4 temporary, no WAV or log, no ffmpeg left.
if have_ffmpeg:
    out = os.path.join(o.work, "o-video")
    g = write_graph(o, "longvideo.json", {"facegraph": 1, "nodes": video_nodes(
        "Well, I really did not expect to see you here today, after all these years away.", 1280, 720, "slow")})
    pr = start("run", g, "--out", out, "--quiet", "--no-cache")
    ffmpeg = []
    end = time.time() + 40
    while time.time() < end and not ffmpeg and pr.poll() is None:
        ffmpeg = children(pr.pid)
        time.sleep(0.05)
    check(ffmpeg != [], "the video run starts ffmpeg")
    time.sleep(0.5)
    pr.send_signal(signal.SIGTERM)
    try:
        pr.wait(timeout=20)
    except subprocess.TimeoutExpired:
        pr.kill()
    check(pr.returncode == 143, f"video: SIGTERM exits 143, got {pr.returncode}")
    end = time.time() + 10
    while time.time() < end and any(os.path.exists(f"/proc/{c}") for c in ffmpeg):
        time.sleep(0.05)
    check(not any(os.path.exists(f"/proc/{c}") for c in ffmpeg), "ffmpeg dies with the runner")
    check(files_under(out) == [] and os.listdir(scratch) == [],
          f"video: nothing left: {files_under(out)} {os.listdir(scratch)}")

# ---- outputs that clash with inputs or with each other ----------------
g = write_graph(o, "clash.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source", "params": {"frames": 5}},
    "a": {"type": "test.writer", "inputs": {"in": "src.out"}, "params": {"path": "same.txt"}},
    "b": {"type": "test.writer", "inputs": {"in": "src.out"}, "params": {"path": "same.txt"}}}})
p = run(o, "validate", g, "--out", "o-clash", env=env)
check(p.returncode == 2 and "nodes.b.params.path: output " in p.stderr and "same.txt is also written by node 'a' (params.path)" in p.stderr,
      "two nodes writing one file are refused", p)
g = writer("self.json", "../self.json")
p = run(o, "run", g, "--out", "o-clash", "--allow-outside-out", env=env)
check(p.returncode == 2 and "would overwrite the graph file itself" in p.stderr, "an output over the graph file is refused", p)
check('"test.writer"' in open(g).read(), "the graph file is intact")
# Through a link to the output folder: compared by physical identity.
os.symlink(o.work, os.path.join(o.work, "o-alias"))
g = writer("alias.json", "alias.json")
p = run(o, "run", g, "--out", "o-alias", env=env)
check(p.returncode == 2 and "would overwrite the graph file itself" in p.stderr, "the graph file reached through a linked --out", p)
data = os.path.join(o.work, "input.txt")
open(data, "w").write("data\n")
g = write_graph(o, "readclash.json", {"facegraph": 1, "nodes": {
    "src": {"type": "test.source", "params": {"frames": 5, "file": "input.txt"}},
    "w": {"type": "test.writer", "inputs": {"in": "src.out"}, "params": {"path": "../input.txt"}}}})
p = run(o, "run", g, "--out", "o-clash", "--allow-outside-out", env=env)
check(p.returncode == 2 and "would overwrite a file that node 'src' reads (params.file)" in p.stderr,
      "an output over a file a PATH param reads is refused", p)
check(open(data).read() == "data\n", "the input file is intact")
done()
