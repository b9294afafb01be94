"""Shared helpers for the framework's script tests (stdlib only)."""
import argparse, json, os, shutil, subprocess, sys

failures = []


def args():
    ap = argparse.ArgumentParser()
    for a in ("--runner", "--source", "--work", "--plugins", "--test-plugins", "--bad-plugins"):
        ap.add_argument(a, required=True)
    o = ap.parse_args()
    shutil.rmtree(o.work, ignore_errors=True)
    os.makedirs(o.work)
    # A cache dir of its own, empty at the start: node outputs another test
    # or an earlier run left on disk would turn "ran" into "cached".
    os.environ["FACEGRAPH_CACHE_DIR"] = os.path.join(o.work, "cache")
    return o


def run(o, *argv, env=None, cwd=None):
    e = dict(os.environ)
    if env:
        e.update(env)
    p = subprocess.run([o.runner] + list(argv), capture_output=True, text=True, env=e, cwd=cwd or o.work,
                       timeout=50)
    return p


def check(cond, what, p=None):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
        if p is not None:
            print("  exit", p.returncode, "\n  stdout:", p.stdout[-2000:], "\n  stderr:", p.stderr[-2000:])


def write_graph(o, name, graph):
    path = os.path.join(o.work, name)
    with open(path, "w") as f:
        json.dump(graph, f, indent=2)
    return path


def done():
    if failures:
        print(f"{len(failures)} failure(s)")
        sys.exit(1)
    print("ok")
