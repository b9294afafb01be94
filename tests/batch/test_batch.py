#!/usr/bin/env python3
"""End-to-end tests of `facegraph batch`: test_batch.py CASE RUNNER WORKDIR.

Every case runs the real runner on short lines (a word or two) so the set
stays well under two minutes, and compares the output files byte for byte.
"""
import glob
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("FG_SOURCE_DIR", os.path.dirname(os.path.dirname(HERE)))
TEXT_T = os.path.join(HERE, "text_template.json")
REC_T = os.path.join(HERE, "recorded_template.json")
WORDS = ["Hello.", "Good day.", "Yes.", "No way.", "Fine.", "Thanks.", "Okay.", "Right now."]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def batch(runner, *args, env=None, check_rc=None):
    e = dict(os.environ)
    e.update(env or {})
    for k in ("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "JOB_COMPLETION_INDEX"):
        if env is None or k not in env:
            e.pop(k, None)
    # No node cache: every run computes its rows, so equal bytes mean the
    # runs agree, not that they read the same cache entries.
    p = subprocess.run([runner, "batch", *args, "--no-cache"], capture_output=True, text=True, env=e, timeout=110)
    if check_rc is not None and p.returncode != check_rc:
        fail("batch %s: exit %d, expected %d\nstderr:\n%s" % (" ".join(args), p.returncode, check_rc, p.stderr))
    return p


def communicate(p, hung):
    """The output of a batch started with Popen; fails with `hung` if it
    does not end within 90 s."""
    try:
        return p.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        fail(hung)


def summary(p):
    return json.loads(p.stdout)


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write("id,text\n")
        for i, t in rows:
            f.write('%s,"%s"\n' % (i, t))


def tree(root):
    """Every output file below root (records aside) -> its bytes."""
    out = {}
    for dirpath, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if d != ".records"]
        for n in files:
            p = os.path.join(dirpath, n)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root)] = f.read()
    return out


def same_tree(a, b, what):
    ta, tb = tree(a), tree(b)
    check(ta.keys() == tb.keys(), "%s: different files: %s vs %s" % (what, sorted(ta), sorted(tb)))
    for k in ta:
        check(ta[k] == tb[k], "%s: %s differs" % (what, k))
    return len(ta)


def temps(root):
    return [p for p in glob.glob(os.path.join(root, "**", ".*tmp-*"), recursive=True)]


def fresh(work, name):
    d = os.path.join(work, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


# ---- cases ---------------------------------------------------------------


def case_shards_jobs(runner, work):
    d = fresh(work, "shards")
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("l%02d" % i, WORDS[i]) for i in range(6)])
    one = os.path.join(d, "jobs1")
    s = summary(batch(runner, m, "--graph", TEXT_T, "--out", one, "--jobs", "1", check_rc=0))
    check(s["done"] == 6 and s["failed"] == 0, "unsharded run: %s" % s)
    four = os.path.join(d, "jobs4")
    batch(runner, m, "--graph", TEXT_T, "--out", four, "--jobs", "4", check_rc=0)
    n = same_tree(one, four, "--jobs 1 vs --jobs 4")
    check(n >= 6 * 3, "expected WAV, glTF and cues per row, got %d files" % n)
    # espeak-ng's lines answered by line servers (the default) or by a
    # child forked for each: the same bytes.
    forked = os.path.join(d, "forked")
    batch(runner, m, "--graph", TEXT_T, "--out", forked, "--jobs", "1", env={"FG_ESPEAK_LINE_SERVER": "0"}, check_rc=0)
    same_tree(one, forked, "line servers vs a child forked per line")
    sh = os.path.join(d, "sharded")
    done = 0
    for k in range(3):
        done += summary(batch(runner, m, "--graph", TEXT_T, "--out", sh, "--shard", "%d/3" % k, check_rc=0))["done"]
    check(done == 6, "shards 0..2 of 3 did %d rows, not 6" % done)
    same_tree(one, sh, "shards 0..2 vs unsharded")
    # Different ids give different seeds; the same id the same seed.
    seeds = {json.load(open(p))["seed"] for p in glob.glob(os.path.join(one, ".records", "*.json"))}
    check(len(seeds) == 6, "seeds are not per row: %s" % seeds)
    print("ok: --jobs 1 == --jobs 4 == a child per line == shards 0..2 (%d files)" % n)


def case_kubernetes(runner, work):
    d = fresh(work, "k8s")
    m = os.path.join(d, "lines.jsonl")
    with open(m, "w") as f:
        for i in range(4):
            f.write(json.dumps({"id": "k%d" % i, "text": WORDS[i]}) + "\n")
    ref = os.path.join(d, "ref")
    batch(runner, m, "--graph", TEXT_T, "--out", ref, "--jobs", "2", check_rc=0)
    out = os.path.join(d, "indexed")
    for idx in range(2):  # what the Job controller sets in each pod
        s = summary(batch(runner, m, "--graph", TEXT_T, "--out", out, "--shards", "2", "--jobs", "1",
                          env={"JOB_COMPLETION_INDEX": str(idx)}, check_rc=0))
        check(s["shard"] == {"index": idx, "count": 2} and s["done"] == 2, "pod %d: %s" % (idx, s))
    same_tree(ref, out, "JOB_COMPLETION_INDEX shards vs unsharded")
    p = batch(runner, m, "--graph", TEXT_T, "--out", out, env={"JOB_COMPLETION_INDEX": "0"}, check_rc=2)
    check("--shards" in p.stderr, "JOB_COMPLETION_INDEX without --shards: %s" % p.stderr)
    # The same from Slurm's variables, with an array that starts at 1.
    out2 = os.path.join(d, "slurm_env")
    for task in (1, 2):
        batch(runner, m, "--graph", TEXT_T, "--out", out2, env={"SLURM_ARRAY_TASK_ID": str(task),
              "SLURM_ARRAY_TASK_COUNT": "2", "SLURM_ARRAY_TASK_MIN": "1"}, check_rc=0)
    same_tree(ref, out2, "SLURM_ARRAY_TASK_ID shards vs unsharded")
    print("ok: JOB_COMPLETION_INDEX and SLURM_ARRAY_TASK_ID shards equal the unsharded run")


def case_kill_resume(runner, work):
    d = fresh(work, "kill")
    m = os.path.join(d, "lines.csv")
    # Lines of a few seconds: the kill must land while rows are in flight.
    rows = [("r%02d" % i, " ".join(WORDS[(i + j) % len(WORDS)] for j in range(5))) for i in range(10)]
    write_csv(m, rows)
    out = os.path.join(d, "out")
    rec_dir = os.path.join(out, ".records")
    e = dict(os.environ)
    p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out, "--jobs", "2", "--no-cache"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=e)
    t0 = time.time()
    while time.time() - t0 < 60 and len(glob.glob(os.path.join(rec_dir, "*.json"))) < 3:
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    before = {os.path.basename(f): open(f).read() for f in glob.glob(os.path.join(rec_dir, "*.json"))}
    check(3 <= len(before) < 10, "killed after %d rows: not mid-way" % len(before))
    time.sleep(0.3)  # the workers die with the parent
    s = summary(batch(runner, m, "--graph", TEXT_T, "--out", out, "--jobs", "2", check_rc=0))
    check(s["skipped"] == len(before) and s["done"] == 10 - len(before),
          "re-run: %d skipped, %d done; %d rows had finished before the kill" % (s["skipped"], s["done"], len(before)))
    for name, text in before.items():
        check(open(os.path.join(rec_dir, name)).read() == text, "%s was done twice" % name)
    check(not temps(out), "partial files left: %s" % temps(out))
    ref = os.path.join(d, "ref")
    batch(runner, m, "--graph", TEXT_T, "--out", ref, "--jobs", "2", check_rc=0)
    same_tree(ref, out, "killed and resumed vs one run")
    # SIGTERM: the workers stop, the rows in flight leave nothing, exit 143.
    out_t = os.path.join(d, "term")
    p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out_t, "--jobs", "2", "--no-cache"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=e, text=True)
    t0 = time.time()
    while time.time() - t0 < 60 and len(glob.glob(os.path.join(out_t, ".records", "*.json"))) < 2:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    stdout, _ = p.communicate(timeout=30)
    check(p.returncode == 143, "SIGTERM: exit %d, expected 143" % p.returncode)
    s = json.loads(stdout)
    check(s["interrupted"] and s["failed"] == 0, "SIGTERM summary: %s" % s)
    check(not temps(out_t), "partial files left after SIGTERM: %s" % temps(out_t))
    s = summary(batch(runner, m, "--graph", TEXT_T, "--out", out_t, "--jobs", "2", check_rc=0))
    check(s["done"] + s["skipped"] == 10, "after SIGTERM, the re-run: %s" % s)
    # A damaged output makes its row run again, and only that row.
    wav = os.path.join(out, "r00", "line.wav")
    with open(wav, "r+b") as f:
        f.truncate(100)
    s = summary(batch(runner, m, "--graph", TEXT_T, "--out", out, check_rc=0))
    check(s["done"] == 1 and s["skipped"] == 9, "after damaging one output: %s" % s)
    print("ok: SIGKILL after %d rows, re-run did the other %d, none twice, no partial file" % (len(before), 10 - len(before)))


def wait_for(what, cond, timeout=60):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if cond():
            return
        time.sleep(0.02)
    fail("timed out waiting for " + what)


def case_kill_hashing(runner, work):
    """A worker hashes a row's outputs and writes its record after the row
    has run.  Killed with a row evaluated but not yet hashed, the batch
    leaves no record for it, and the re-run runs it again, skipping the
    rows recorded before."""
    d = fresh(work, "kill_hashing")
    m = os.path.join(d, "lines.csv")
    rows = [("h%02d" % i, WORDS[i]) for i in range(6)]
    write_csv(m, rows)
    out = os.path.join(d, "out")
    rec_dir = os.path.join(out, ".records")
    e = dict(os.environ)
    e["FACEGRAPH_BATCH_TEST_HOLD"] = "h02:30000"  # h02 waits 30 s between evaluation and hashing
    p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out, "--jobs", "1", "--no-cache"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=e, start_new_session=True)
    # The glTF is a row's last output: h02 is then evaluated and held.
    wait_for("h02's outputs", lambda: os.path.exists(os.path.join(out, "h02", "line.glb")))
    time.sleep(0.3)
    check(not os.path.exists(os.path.join(out, "h03")), "h03 started before h02 was finished")
    os.killpg(p.pid, signal.SIGKILL)  # the batch and its worker at once, as a node's loss would
    p.wait()
    recorded = sorted(os.path.basename(f) for f in glob.glob(os.path.join(rec_dir, "*.json")))
    check(recorded == ["h00.json", "h01.json"], "records at the kill: %s" % recorded)
    files = sorted(n for n in os.listdir(os.path.join(out, "h02")) if not n.startswith("."))
    check(files == sorted(os.listdir(os.path.join(out, "h00"))), "h02's outputs were not all in place: %s" % files)
    before = {n: open(os.path.join(rec_dir, n)).read() for n in recorded}
    s = summary(batch(runner, m, "--graph", TEXT_T, "--out", out, "--jobs", "1", check_rc=0))
    check(s["skipped"] == 2 and s["done"] == 4, "re-run after a kill while hashing: %s" % s)
    for name, text in before.items():
        check(open(os.path.join(rec_dir, name)).read() == text, "%s was done twice" % name)
    check(not temps(out), "partial files left: %s" % temps(out))
    ref = os.path.join(d, "ref")
    batch(runner, m, "--graph", TEXT_T, "--out", ref, "--jobs", "2", check_rc=0)
    same_tree(ref, out, "killed while hashing and resumed vs one run")
    # A row's two replies in one read: the parent, stopped while the last
    # row runs, finds both in the pipe and must take both (else it waits
    # forever for the second).
    out2 = os.path.join(d, "stopped")
    p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out2, "--jobs", "1", "--no-cache"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    recs = os.path.join(out2, ".records")
    wait_for("the fifth record", lambda: os.path.exists(os.path.join(recs, "h04.json")))
    p.send_signal(signal.SIGSTOP)
    wait_for("the last record", lambda: os.path.exists(os.path.join(recs, "h05.json")))
    time.sleep(0.5)  # its reply follows the record
    p.send_signal(signal.SIGCONT)
    stdout, stderr = communicate(p, "the batch hung after its parent was stopped with replies waiting")
    check(p.returncode == 0 and json.loads(stdout)["done"] == 6, "stopped parent: exit %d\n%s" % (p.returncode, stderr))
    print("ok: killed with a row evaluated but not hashed: no record; the re-run did it and the later rows only")


def worker_pids(batch_pid):
    """The batch's worker processes (its children started with --worker)."""
    pids = []
    for e in os.listdir("/proc"):
        if not e.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % e) as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open("/proc/%s/cmdline" % e, "rb") as f:
                args = f.read().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue
        if ppid == batch_pid and b"--worker" in args:
            pids.append(int(e))
    return pids


def case_crash_finishing(runner, work):
    """A worker lost while it hashes a row (evaluated, no record yet): that
    row runs again on a new worker and is recorded once; a row that crashes
    its worker fails alone."""
    d = fresh(work, "crash_finishing")
    wav, cues = make_recording(runner, d)
    rows = [
        {"id": "ok1", "audio": wav, "alignment": cues},
        {"id": "crash", "audio": wav, "alignment": cues, "guard.how": "segv"},
        {"id": "ok2", "audio": wav, "alignment": cues},
    ]
    m = os.path.join(d, "lines.jsonl")
    with open(m, "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    out = os.path.join(d, "out")
    e = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "JOB_COMPLETION_INDEX"))}
    e["FACEGRAPH_BATCH_TEST_HOLD"] = "ok1:2000"  # ok1 waits 2 s between evaluation and hashing
    p = subprocess.Popen([runner, "batch", m, "--graph", REC_T, "--out", out, "--jobs", "1", "--no-cache"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
    wait_for("ok1's outputs", lambda: os.path.exists(os.path.join(out, "ok1", "line.glb")))
    time.sleep(0.3)
    workers = worker_pids(p.pid)
    check(len(workers) == 1, "workers of the batch: %s" % workers)
    killed_at = time.time()
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = communicate(p, "the batch hung after its worker was killed")
    check(p.returncode == 1, "exit %d\n%s" % (p.returncode, stderr))
    s = json.loads(stdout)
    check(s["done"] == 2 and s["failed_by_reason"] == {"invalid": 0, "runtime": 0, "crashed": 1}, "summary: %s" % s)
    check([f["id"] for f in s["failures"]] == ["crash"], "failures: %s" % s["failures"])
    check("lines.jsonl:2: row 2 (id crash): the worker running the row crashed with SIGSEGV" in stderr, stderr)
    ok1 = json.load(open(os.path.join(out, ".records", "ok1.json")))
    crash = json.load(open(os.path.join(out, ".records", "crash.json")))
    check(ok1["status"] == "done" and ok1["started"] > killed_at and ok1["worker"] != workers[0],
          "ok1 was not run again after its worker was lost: %s" % ok1)
    check(crash["status"] == "failed", "crash: %s" % crash)
    for ok in ("ok1", "ok2"):
        check(os.path.getsize(os.path.join(out, ok, "line.glb")) > 1000, "%s has no glTF" % ok)
    check(not temps(out), "partial files left: %s" % temps(out))
    print("ok: a worker lost while hashing a row: the row ran again; a crashing row failed alone")


def case_row_ahead(runner, work):
    """A worker has its next row before it asks: with the parent stopped
    while a row is hashed, the worker still runs the row after it; the
    rows are then all done once, in order."""
    d = fresh(work, "row_ahead")
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("a%02d" % i, WORDS[i]) for i in range(4)])
    out = os.path.join(d, "out")
    recs = os.path.join(out, ".records")
    e = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "JOB_COMPLETION_INDEX"))}
    e["FACEGRAPH_BATCH_TEST_HOLD"] = "a00:3000"  # a00 waits 3 s between evaluation and hashing
    p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out, "--jobs", "1", "--no-cache"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
    try:
        wait_for("a00's outputs", lambda: os.path.exists(os.path.join(out, "a00", "line.glb")))
        time.sleep(0.6)  # the parent has taken a00's first reply and sent a01 ahead
        p.send_signal(signal.SIGSTOP)
        t0 = time.time()
        while time.time() - t0 < 20 and not os.path.exists(os.path.join(recs, "a01.json")):
            time.sleep(0.02)
        ahead = os.path.exists(os.path.join(recs, "a01.json"))
        started_next = os.path.exists(os.path.join(out, "a02"))
    finally:
        p.send_signal(signal.SIGCONT)
    stdout, stderr = communicate(p, "the batch hung after its parent was stopped")
    check(ahead, "a01 did not run while the parent was stopped: the worker waited for it")
    check(not started_next, "a02 ran while the parent was stopped: more than one row ahead")
    check(p.returncode == 0, "exit %d\n%s" % (p.returncode, stderr))
    s = json.loads(stdout)
    check(s["done"] == 4, "summary: %s" % s)
    r = [json.load(open(os.path.join(recs, "a%02d.json" % i))) for i in range(4)]
    check(all(a["finished"] <= b["started"] for a, b in zip(r, r[1:])), "rows overlapped on one worker: %s" % r)
    print("ok: the worker ran the row it had ahead while the parent was stopped")


def proc_children(pid):
    """The pids whose parent is pid."""
    kids = []
    for d in os.listdir("/proc"):
        try:
            with open("/proc/%s/stat" % d) as f:
                if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                    kids.append(int(d))
        except (ValueError, OSError, IndexError):
            pass
    return kids


def allowed_cpus(pid):
    with open("/proc/%d/status" % pid) as f:
        line = next(l for l in f if l.startswith("Cpus_allowed_list:"))
    cpus = set()
    for part in line.split(":", 1)[1].strip().split(","):
        lo, _, hi = part.partition("-")
        cpus.update(range(int(lo), int(hi or lo) + 1))
    return cpus


def case_bind(runner, work):
    """Two workers on two CPUs or more: each worker, and the espeak-ng
    processes it starts, runs on its own share of the batch's CPUs (the
    summary lists them).  --no-bind, one worker, or fewer CPUs than
    workers leave the placement to the system."""
    d = fresh(work, "bind")
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("b%02d" % i, WORDS[i]) for i in range(4)])
    cpus = set(os.sched_getaffinity(0))
    e = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "JOB_COMPLETION_INDEX"))}
    if len(cpus) >= 2:
        out = os.path.join(d, "out")
        e["FACEGRAPH_BATCH_TEST_HOLD"] = "b03:4000"  # one worker holds b03; the other waits for rows
        p = subprocess.Popen([runner, "batch", m, "--graph", TEXT_T, "--out", out, "--jobs", "2", "--no-cache"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
        try:
            wait_for("the other rows' records",
                     lambda: all(os.path.exists(os.path.join(out, ".records", "b%02d.json" % i)) for i in (0, 1, 2)))
            workers = proc_children(p.pid)
            sets = [allowed_cpus(w) for w in workers]
            helpers = [(allowed_cpus(h), s) for w, s in zip(workers, sets) for h in proc_children(w)]
        finally:
            stdout, stderr = communicate(p, "the batch hung")
        check(p.returncode == 0, "exit %d\n%s" % (p.returncode, stderr))
        check(len(sets) == 2, "expected 2 workers, found %d" % len(sets))
        check(all(sets) and not sets[0] & sets[1] and sets[0] | sets[1] == cpus,
              "workers' CPUs %s do not share out %s" % (sets, sorted(cpus)))
        check(helpers and all(h == s for h, s in helpers), "espeak-ng's processes left their worker's CPUs: %s" % helpers)
        listed = json.loads(stdout)["worker_cpus"]
        check(len(listed) == 2, "summary's worker_cpus: %s" % listed)
        e.pop("FACEGRAPH_BATCH_TEST_HOLD")
    for args, why in ((["--jobs", "2", "--no-bind"], "--no-bind"), (["--jobs", "1"], "one worker")):
        s = summary(batch(runner, m, "--graph", TEXT_T, "--out", os.path.join(d, why), *args, check_rc=0))
        check(s["worker_cpus"] == [], "%s: workers bound to %s" % (why, s["worker_cpus"]))
    one = min(cpus)
    p = subprocess.run([runner, "batch", m, "--graph", TEXT_T, "--out", os.path.join(d, "one_cpu"), "--jobs", "2",
                        "--no-cache"], capture_output=True, text=True, env=e, timeout=110,
                       preexec_fn=lambda: os.sched_setaffinity(0, {one}))
    check(p.returncode == 0 and summary(p)["worker_cpus"] == [],
          "two workers on one CPU: exit %d, %s" % (p.returncode, p.stdout[-300:]))
    print("ok: two workers on %d CPUs bound apart; --no-bind, --jobs 1 and one CPU left alone" % len(cpus))


def make_recording(runner, d):
    """A recorded line (WAV + Rhubarb cues) made by a text batch."""
    m = os.path.join(d, "seed.csv")
    write_csv(m, [("rec", "Hello there.")])
    out = os.path.join(d, "seed_out")
    batch(runner, m, "--graph", TEXT_T, "--out", out, check_rc=0)
    return os.path.join(out, "rec", "line.wav"), os.path.join(out, "rec", "line_cues.tsv")


def case_malformed(runner, work):
    d = fresh(work, "bad")
    wav, cues = make_recording(runner, d)
    shutil.copy(wav, os.path.join(d, "good.wav"))
    shutil.copy(cues, os.path.join(d, "good.tsv"))
    data = open(wav, "rb").read()
    with open(os.path.join(d, "cut.wav"), "wb") as f:
        f.write(data[: len(data) // 2])
    # A FIFO named as the audio: opening it to read would wait for a writer.
    os.mkfifo(os.path.join(d, "pipe.wav"))
    # Older than the audio reader's 2 s, as a real recording is: the
    # workers' runs then take the audio their validation decoded.
    time.sleep(2.1)
    rows = [
        {"id": "ok1", "audio": "good.wav", "alignment": "good.tsv"},
        {"id": "unknown_col", "audio": "good.wav", "alignment": "good.tsv", "lipz.fps": 50},
        {"id": "bad_value", "audio": "good.wav", "alignment": "good.tsv", "lips.fps": "fast"},
        {"id": "missing", "audio": "nowhere.wav", "alignment": "good.tsv"},
        {"id": "truncated", "audio": "cut.wav", "alignment": "good.tsv"},
        {"id": "ok1", "audio": "good.wav", "alignment": "good.tsv"},
        {"id": "../escape", "audio": "good.wav", "alignment": "good.tsv"},
        {"id": "crash", "audio": "good.wav", "alignment": "good.tsv", "guard.how": "segv"},
        {"id": "ok2", "audio": "good.wav", "alignment": "good.tsv", "lips.fps": 50},
        {"id": "fifo", "audio": "pipe.wav", "alignment": "good.tsv"},
    ]
    m = os.path.join(d, "lines.jsonl")
    with open(m, "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    out = os.path.join(d, "out")
    p = batch(runner, m, "--graph", REC_T, "--out", out, "--jobs", "2", "--report", check_rc=1)
    s = summary(p)
    check(s["done"] == 2 and s["failed"] == 8, "expected 2 done, 8 failed: %s" % s)
    check(s["failed_by_reason"] == {"invalid": 7, "runtime": 0, "crashed": 1}, "reasons: %s" % s["failed_by_reason"])
    check(len(s["failures"]) == 8 and all(f.get("error") for f in s["failures"]), "failures: %s" % s["failures"])
    expect = [
        ("lines.jsonl:2:", "column lipz.fps", "did you mean \"lips\""),
        ("lines.jsonl:3:", "column lips.fps", "got \"fast\""),
        ("lines.jsonl:4:", "column audio", "nowhere.wav"),
        ("lines.jsonl:5:", "column audio", "truncated"),
        ("lines.jsonl:6:", "duplicate id \"ok1\"", "row 1"),
        ("lines.jsonl:7:", "row 7", "the id"),
        ("lines.jsonl:8:", "row 8 (id crash)", "SIGSEGV"),
        ("lines.jsonl:10:", "column audio", "not a regular file"),
    ]
    for parts in expect:
        check(any(all(x in line for x in parts) for line in p.stderr.splitlines()),
              "no line with %s in:\n%s" % (parts, p.stderr))
    for ok in ("ok1", "ok2"):
        check(os.path.getsize(os.path.join(out, ok, "line.glb")) > 1000, "%s has no glTF" % ok)
    check(not os.path.exists(os.path.join(d, "escape")), "an unsafe id wrote outside --out")
    check(not temps(out), "partial files left: %s" % temps(out))
    # A row failing at run time (nothing to speak) fails alone, named.
    # Voices given as languages resolve as `espeak-ng -v` resolves them.
    m2 = os.path.join(d, "text.csv")
    with open(m2, "w") as f:
        f.write("id,text,speech.voice\nfine,Hello.,\nsilent,...,\nzh,Ni hao.,zh\ncmn,Ni hao.,zh-cmn\nbr,Bom dia.,pt-BR\n")
    p = batch(runner, m2, "--graph", TEXT_T, "--out", os.path.join(d, "out2"), check_rc=1)
    check(summary(p)["failed_by_reason"]["runtime"] == 1 and summary(p)["done"] == 4, p.stdout + p.stderr)
    check("nothing to speak" in summary(p)["failures"][0]["error"], "the summary lacks the run-time error")
    check("text.csv:3:" in p.stderr and "column text" in p.stderr and "nothing to speak" in p.stderr, p.stderr)
    # A CSV header naming an unknown column stops the batch before any row.
    m3 = os.path.join(d, "header.csv")
    with open(m3, "w") as f:
        f.write("id,text,speach.voice\na,Hello.,en-us\n")
    p = batch(runner, m3, "--graph", TEXT_T, "--out", os.path.join(d, "out3"), check_rc=2)
    check("header.csv:1:" in p.stderr and "speach.voice" in p.stderr and "did you mean \"speech\"" in p.stderr, p.stderr)
    check(not os.path.exists(os.path.join(d, "out3", "a")), "a row ran despite a bad header")
    print("ok: bad rows fail alone with row and column; the good rows complete")


def case_plugin_validate(runner, work):
    """A row's plan is validated by the worker that runs it: a plugin that
    crashes or exits in validate() takes only that worker down, and a row
    the plugins refuse is reported with its row and column, nothing run."""
    d = fresh(work, "validate")
    wav, cues = make_recording(runner, d)
    rows = [
        {"id": "ok1", "audio": wav, "alignment": cues},
        {"id": "exits", "audio": wav, "alignment": cues, "guard.how": "exit", "guard.during": "validate"},
        {"id": "segv", "audio": wav, "alignment": cues, "guard.how": "segv", "guard.during": "validate"},
        {"id": "ok2", "audio": wav, "alignment": cues, "lips.fps": 50},
    ]
    m = os.path.join(d, "lines.jsonl")
    with open(m, "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    out = os.path.join(d, "out")
    p = batch(runner, m, "--graph", REC_T, "--out", out, "--jobs", "1", check_rc=1)
    s = summary(p)
    check(s["done"] == 2 and s["failed_by_reason"] == {"invalid": 0, "runtime": 0, "crashed": 2}, "summary: %s" % s)
    check("lines.jsonl:2: row 2 (id exits)" in p.stderr and "lines.jsonl:3: row 3 (id segv)" in p.stderr, p.stderr)
    for ok in ("ok1", "ok2"):
        check(os.path.getsize(os.path.join(out, ok, "line.glb")) > 1000, "%s has no glTF" % ok)
    # Refused by the espeak-ng plugin's own check: invalid, at its column.
    m2 = os.path.join(d, "voice.csv")
    with open(m2, "w") as f:
        f.write("id,text,speech.voice\nfine,Hello.,\nbadvoice,Hello.,xx\n")
    out2 = os.path.join(d, "out2")
    p = batch(runner, m2, "--graph", TEXT_T, "--out", out2, check_rc=1)
    s = summary(p)
    check(s["done"] == 1 and s["failed_by_reason"] == {"invalid": 1, "runtime": 0, "crashed": 0}, "summary: %s" % s)
    check("voice.csv:3:" in p.stderr and "row 2 (id badvoice), column speech.voice" in p.stderr
          and 'unknown voice "xx"' in p.stderr, p.stderr)
    check(not os.path.exists(os.path.join(out2, "badvoice")), "the refused row ran")
    rec = json.load(open(os.path.join(out2, ".records", "badvoice.json")))
    check(rec["status"] == "failed" and rec["reason"] == "invalid", "record: %s" % rec)
    check(not temps(out) and not temps(out2), "partial files left")
    print("ok: a plugin failing validate() fails its row alone; a refused row is invalid at its column")


def case_folder(runner, work):
    d = fresh(work, "folder")
    wav, cues = make_recording(runner, d)
    lines = os.path.join(d, "lines")
    os.makedirs(lines)
    for name in ("b01", "b02"):
        shutil.copy(wav, os.path.join(lines, name + ".wav"))
        shutil.copy(cues, os.path.join(lines, name + ".tsv"))
    shutil.copy(wav, os.path.join(lines, "lonely.wav"))
    p = batch(runner, lines, "--graph", REC_T, "--out", os.path.join(d, "out"), check_rc=1)
    s = summary(p)
    check(s["done"] == 2 and s["failed"] == 1, "folder: %s" % s)
    check("lonely" in p.stderr and "TextGrid" in p.stderr, p.stderr)
    # A recording exported again under the same name runs its row again.
    time.sleep(0.01)
    shutil.copy(wav, os.path.join(lines, "b01.wav"))
    s = summary(batch(runner, lines, "--graph", REC_T, "--out", os.path.join(d, "out"), check_rc=1))
    check(s["done"] == 1 and s["skipped"] == 1, "after re-exporting b01.wav: %s" % s)
    print("ok: a folder of WAVs with alignments stands in for a manifest")


def case_no_outputs(runner, work):
    """A template that writes no file: every row is done with no outputs,
    and a re-run skips them."""
    d = fresh(work, "no_outputs")
    g = json.load(open(TEXT_T))
    g["nodes"] = {k: v for k, v in g["nodes"].items() if not v["type"].startswith("fg.export.")}
    t = os.path.join(d, "silent.json")
    json.dump(g, open(t, "w"))
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("n%d" % i, WORDS[i]) for i in range(3)])
    out = os.path.join(d, "out")
    s = summary(batch(runner, m, "--graph", t, "--out", out, check_rc=0))
    check(s["done"] == 3 and s["failed"] == 0, "summary: %s" % s)
    rec = json.load(open(os.path.join(out, ".records", "n0.json")))
    check(rec["status"] == "done" and rec["outputs"] == [], "record: %s" % rec)
    s = summary(batch(runner, m, "--graph", t, "--out", out, check_rc=0))
    check(s["skipped"] == 3, "re-run: %s" % s)
    print("ok: rows that write no file are done, and skipped on a re-run")


def case_lazy_hash(runner, work):
    """libgcrypt is loaded by a batch, which hashes its rows' outputs, and
    by nothing else the runner does."""
    ld = dict(os.environ, LD_DEBUG="libs")
    p = subprocess.run([runner, "--version"], capture_output=True, text=True, env=ld)
    check(p.returncode == 0 and "libgcrypt" not in p.stderr, "the runner starts with libgcrypt loaded")
    d = fresh(work, "lazy_hash")
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("l00", WORDS[0])])
    out = os.path.join(d, "out")
    p = batch(runner, m, "--graph", TEXT_T, "--out", out, "--jobs", "1", env={"LD_DEBUG": "libs"}, check_rc=0)
    check("libgcrypt" in p.stderr, "the batch hashed without loading libgcrypt?")
    (rec,) = glob.glob(os.path.join(out, ".records", "*.json"))
    text = open(rec).read()
    files = tree(out)
    check(files and all(hashlib.sha256(b).hexdigest() in text for b in files.values()),
          "the record lacks the outputs' SHA-256: %s" % text[:400])
    print("ok: libgcrypt loads for a batch only; %d outputs hashed" % len(files))


def case_docs_yaml(runner, work):
    import yaml
    doc = open(os.path.join(SRC, "docs", "batch.md")).read()
    blocks = doc.split("```yaml")[1:]
    check(blocks, "docs/batch.md has no yaml block")
    job = yaml.safe_load(blocks[0].split("```")[0])
    check(job.get("apiVersion") == "batch/v1" and job.get("kind") == "Job", "not a batch/v1 Job")
    spec = job["spec"]
    check(spec.get("completionMode") == "Indexed", "completionMode is not Indexed")
    check(isinstance(spec.get("completions"), int) and spec.get("parallelism"), "completions/parallelism missing")
    pod = spec["template"]["spec"]
    check(pod.get("restartPolicy") in ("Never", "OnFailure"), "a Job's pods need restartPolicy Never or OnFailure")
    c = pod["containers"][0]
    cmd = " ".join(c.get("command", []) + c.get("args", []))
    check("facegraph batch" in cmd and "--shards %d" % spec["completions"] in cmd,
          "the container must run facegraph batch --shards <completions>: %s" % cmd)
    slurm = doc.split("```bash")
    check(any("#SBATCH --array=" in b and "facegraph batch" in b for b in slurm), "no Slurm array script")
    print("ok: docs/batch.md holds an Indexed Job and a Slurm array script")


# ---- a real single-node Slurm cluster ------------------------------------

SLURM_BINS = ("slurmctld", "slurmd", "munged", "sbatch", "scontrol", "sinfo")


def case_slurm(runner, work):
    missing = [b for b in SLURM_BINS if not shutil.which(b) and not os.path.exists("/usr/sbin/" + b)]
    if missing:
        print("SKIP: Slurm or munge not installed (%s); scripts/install-deps.sh installs them" % ", ".join(missing))
        return
    sys.path.insert(0, HERE)
    import slurm_cluster
    d = fresh(work, "slurm")
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("s%d" % i, WORDS[i]) for i in range(6)])
    ref = os.path.join(d, "ref")
    batch(runner, m, "--graph", TEXT_T, "--out", ref, check_rc=0)
    out = os.path.join(d, "out")
    with slurm_cluster.Cluster(os.path.join(d, "cluster")) as cl:
        script = os.path.join(d, "job.sh")
        with open(script, "w") as f:
            f.write("#!/bin/bash\n#SBATCH --array=0-3\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
                    "exec %s batch %s --graph %s --out %s --jobs 1 --quiet --no-cache\n" % (runner, m, TEXT_T, out))
        p = cl.sbatch(["--array=0-3", "--wait", "--output=%s/slurm-%%A_%%a.json" % d,
                       "--error=%s/slurm-%%A_%%a.err" % d, script])
        errs = "".join(open(f).read() for f in sorted(glob.glob(os.path.join(d, "slurm-*.err"))))
        check(p.returncode == 0, "sbatch --wait: exit %d\n%s\n%s\n%s" % (p.returncode, p.stdout, p.stderr, errs))
    shards = sorted(json.load(open(f))["shard"]["index"] for f in glob.glob(os.path.join(d, "slurm-*.json")))
    check(shards == [0, 1, 2, 3], "array tasks ran shards %s" % shards)
    same_tree(ref, out, "sbatch --array=0-3 vs unsharded")
    print("ok: a 4-task Slurm array equals the unsharded run")


def rig_template(d):
    """TEXT_T with its glTF written as a shared rig and its clip."""
    g = json.load(open(TEXT_T))
    g["nodes"]["gltf"]["params"] = {"out": "line.gltf", "rig": "shared"}
    path = os.path.join(d, "rig_template.json")
    json.dump(g, open(path, "w"))
    return path


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def case_shared_rig(runner, work):
    d = fresh(work, "rig")
    t = rig_template(d)
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("s%d" % i, WORDS[i]) for i in range(4)])
    one = os.path.join(d, "jobs1")
    s = summary(batch(runner, m, "--graph", t, "--out", one, "--jobs", "1", check_rc=0))
    check(s["done"] == 4, "rig batch: %s" % s)
    rigs = glob.glob(os.path.join(one, "shared", "rig-*.bin"))
    check(len(rigs) == 1, "expected one rig for every row, got %s" % rigs)
    rig = rigs[0]
    for i in range(4):
        doc = json.load(open(os.path.join(one, "s%d" % i, "line.gltf")))
        uri = doc["buffers"][0]["uri"]
        check(uri == "../shared/" + os.path.basename(rig), "s%d reads its rig from %s" % (i, uri))
        check(doc["buffers"][1]["uri"].startswith("data:"), "s%d: the animation is not embedded" % i)
        rec = json.load(open(os.path.join(one, ".records", "s%d.json" % i)))
        check([(f["path"], f["sha256"]) for f in rec.get("shared", [])] == [(os.path.basename(rig), sha256(rig))],
              "s%d's record of the rig: %s" % (i, rec.get("shared")))
        check(all(not f["path"].startswith("..") for f in rec["outputs"]), "s%d: outputs %s" % (i, rec["outputs"]))
    two = os.path.join(d, "jobs2")
    batch(runner, m, "--graph", t, "--out", two, "--jobs", "2", check_rc=0)
    # Each worker made the rig from its own first line: the same file.
    check(len(glob.glob(os.path.join(two, "shared", "*"))) == 1, "--jobs 2: %s" % os.listdir(os.path.join(two, "shared")))
    same_tree(one, two, "rig: --jobs 1 vs --jobs 2")
    sh = os.path.join(d, "sharded")
    for k in range(2):
        batch(runner, m, "--graph", t, "--out", sh, "--shard", "%d/2" % k, check_rc=0)
    same_tree(one, sh, "rig: shards 0..1 vs unsharded")
    s = summary(batch(runner, m, "--graph", t, "--out", one, check_rc=0))
    check(s["skipped"] == 4 and s["done"] == 0, "rig re-run: %s" % s)
    # A damaged rig (same size) is every row's: they all run again and the
    # rig is written whole again.
    good = sha256(rig)
    with open(rig, "r+b") as f:
        f.seek(1000)
        b = f.read(1)
        f.seek(1000)
        f.write(bytes([b[0] ^ 0xff]))
    s = summary(batch(runner, m, "--graph", t, "--out", one, check_rc=0))
    check(s["done"] == 4 and s["skipped"] == 0, "after damaging the rig: %s" % s)
    check(sha256(rig) == good, "the damaged rig was not written again")
    os.unlink(rig)
    s = summary(batch(runner, m, "--graph", t, "--out", one, check_rc=0))
    check(s["done"] == 4 and os.path.exists(rig) and sha256(rig) == good, "after removing the rig: %s" % s)
    same_tree(one, two, "rig: after repairs vs --jobs 2")
    # The shared folder's name is no row's id.
    bad = os.path.join(d, "bad.csv")
    write_csv(bad, [("Shared", "Hello."), ("ok", "Yes.")])
    p = batch(runner, bad, "--graph", t, "--out", os.path.join(d, "bad"), check_rc=1)
    check("row 1" in p.stderr and "share" in p.stderr, "id 'Shared': %s" % p.stderr)
    check(json.loads(p.stdout)["done"] == 1, "the other row: %s" % p.stdout)
    print("ok: one shared rig for 4 rows, recorded with its SHA-256, repaired when damaged or removed")


def case_records_exact(runner, work):
    """Each record lists exactly the row's files with their sizes and
    SHA-256: those the exporters hand the host in memory (hashed as they
    are written), a PNG its node writes through a descriptor, and the
    shared rig."""
    d = fresh(work, "exact")
    g = json.load(open(rig_template(d)))
    g["nodes"]["still"] = {"type": "fg.render.frames/1", "inputs": {"mesh": "head.mesh"},
                           "params": {"out": "still", "frame": 0, "width": 64, "height": 64}}
    t = os.path.join(d, "template.json")
    json.dump(g, open(t, "w"))
    m = os.path.join(d, "lines.csv")
    write_csv(m, [("e%d" % i, WORDS[i]) for i in range(3)])
    out = os.path.join(d, "out")
    s = summary(batch(runner, m, "--graph", t, "--out", out, "--jobs", "2", check_rc=0))
    check(s["done"] == 3, "exact: %s" % s)
    for i in range(3):
        row = os.path.join(out, "e%d" % i)
        files = sorted((os.path.relpath(os.path.join(p, n), row), os.path.getsize(os.path.join(p, n)),
                        sha256(os.path.join(p, n))) for p, _, ns in os.walk(row) for n in ns)
        rec = json.load(open(os.path.join(out, ".records", "e%d.json" % i)))
        listed = sorted((f["path"], f["bytes"], f["sha256"]) for f in rec["outputs"])
        check(listed == files, "e%d: the record says %s, the folder holds %s" % (i, listed, files))
        check(any(p.endswith(".png") for p, _, _ in files) and any(p.endswith(".wav") for p, _, _ in files),
              "e%d: expected a PNG and a WAV among %s" % (i, files))
        (rig,) = glob.glob(os.path.join(out, "shared", "rig-*.bin"))
        check([(f["path"], f["bytes"], f["sha256"]) for f in rec["shared"]] ==
              [(os.path.basename(rig), os.path.getsize(rig), sha256(rig))], "e%d: the rig %s" % (i, rec["shared"]))
    # The rig's hash is written down for later workers, with its stamps.
    (rig,) = glob.glob(os.path.join(out, "shared", "rig-*.bin"))
    st = os.stat(rig)
    sums = open(os.path.join(out, ".records", ".shared-sha256")).read().split("\n")
    want = "%s %d %d %d %s" % (sha256(rig), st.st_size, st.st_mtime_ns, st.st_ino, os.path.basename(rig))
    check(want in sums, "the shared sums %s lack %s" % (sums, want))
    print("ok: 3 records list their rows' files and the rig exactly; the rig's hash is written down")


CASES = {k[5:]: v for k, v in globals().items() if k.startswith("case_")}

if __name__ == "__main__":
    case, runner, work = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    os.makedirs(work, exist_ok=True)
    CASES[case](runner, work)
