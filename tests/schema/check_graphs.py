#!/usr/bin/env python3
"""Validate graph files against graphs/facegraph.schema.json.

usage: check_graphs.py SCHEMA GRAPHS_DIR SAMPLES_DIR [DOCS_DIR]

 - the schema itself must be a valid draft 2020-12 schema;
 - every graph file (a JSON object with a "facegraph" or "nodes" key) in
   GRAPHS_DIR/**/*.json but the schema (graphs/ holds runnable graphs only:
   the ones wrong on purpose are in tests/framework/errors/), and
   SAMPLES_DIR/good/*.json must validate and have
   no duplicate keys; other JSON there (data such as a head's binding) is
   listed as skipped;
 - every SAMPLES_DIR/bad/*.json must be rejected, with the error at the JSON
   path listed in SAMPLES_DIR/bad/expect.txt ("file  path  keyword");
 - every ```json block of DOCS_DIR/**/*.md that holds a graph (an object
   with a "facegraph" key) must validate too: the docs show real graphs
   (fragments such as one node are skipped).
Prints one line per file; exits 1 on any failure.
"""
import json
import pathlib
import re
import sys

import jsonschema


class DuplicateKey(ValueError):
    pass


def no_duplicates(pairs):
    seen = {}
    for k, v in pairs:
        if k in seen:
            raise DuplicateKey(f"duplicate key {k!r}")
        seen[k] = v
    return seen


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f, object_pairs_hook=no_duplicates)


def where(err):
    return ".".join(str(p) for p in err.absolute_path) or "(root)"


def main():
    schema_path, graphs_dir, samples_dir = map(pathlib.Path, sys.argv[1:4])
    schema = load(schema_path)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    failures = 0
    checked = 0

    good = [p for p in sorted(graphs_dir.rglob("*.json"))
            if p.resolve() != schema_path.resolve()]
    good += sorted((samples_dir / "good").glob("*.json"))
    docs = []
    if len(sys.argv) > 4:
        for md in sorted(pathlib.Path(sys.argv[4]).rglob("*.md")):
            text = md.read_text(encoding="utf-8")
            for m in re.finditer(r"^```json\n(.*?)^```", text, re.S | re.M):
                line = text.count("\n", 0, m.start()) + 2
                docs.append((f"{md}:{line}", m.group(1)))
    for p in good + docs:
        if isinstance(p, tuple):  # a ```json block of the docs
            p, body = p
            try:
                doc = json.loads(body, object_pairs_hook=no_duplicates)
            except ValueError as e:
                if '"facegraph"' in body:  # meant as a whole graph
                    print(f"FAIL {p}: a graph in a ```json block that is not valid JSON: {e}")
                    failures += 1
                continue  # otherwise a fragment ("head": {...})
            if not (isinstance(doc, dict) and "facegraph" in doc):
                continue  # a fragment, not a graph
        else:
            try:
                doc = load(p)
            except (ValueError, OSError) as e:
                print(f"FAIL {p}: not valid JSON: {e}")
                failures += 1
                continue
            if p.parent != samples_dir / "good" and not (
                    isinstance(doc, dict) and ("facegraph" in doc or "nodes" in doc)):
                # Data beside the graphs (e.g. a glTF head's marker binding).
                print(f"skip {p}: not a graph file (no \"facegraph\" or \"nodes\" key)")
                continue
        errors = sorted(validator.iter_errors(doc), key=lambda e: [str(x) for x in e.absolute_path])
        if errors:
            failures += 1
            for e in errors:
                print(f"FAIL {p}: {where(e)}: {e.message}")
        else:
            print(f"ok   {p}")
        checked += 1

    expect = {}
    for line in (samples_dir / "bad" / "expect.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, path, keyword = line.split()
            expect[name] = (path, keyword)
    bad = sorted((samples_dir / "bad").glob("*.json"))
    if sorted(p.name for p in bad) != sorted(expect):
        print(f"FAIL {samples_dir / 'bad'}: expect.txt does not list exactly the bad samples")
        failures += 1
    for p in bad:
        want = expect.get(p.name)
        try:
            doc = load(p)
        except DuplicateKey as e:
            # JSON allows repeated keys; a graph must not (two nodes "a").
            ok = want == ("(parse)", "duplicate")
            print(f"{'ok  ' if ok else 'FAIL'} {p}: rejected when parsing: {e}")
            failures += 0 if ok else 1
            continue
        best = jsonschema.exceptions.best_match(validator.iter_errors(doc))
        if best is None:
            print(f"FAIL {p}: accepted, but it is a bad graph")
            failures += 1
        elif want and (where(best), best.validator) != want:
            print(f"FAIL {p}: rejected at {where(best)} ({best.validator}), "
                  f"expected {want[0]} ({want[1]}): {best.message}")
            failures += 1
        else:
            print(f"ok   {p}: rejected at {where(best)}: {best.message}")

    print(f"{checked} graphs validated, {len(bad)} bad samples rejected, {failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
