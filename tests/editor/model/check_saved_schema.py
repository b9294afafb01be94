#!/usr/bin/env python3
"""The files the editor's model saved (editor.model.doc_files) validate
against graphs/facegraph.schema.json, ui section included."""
import json
import sys

import jsonschema

schema_path, *files = sys.argv[1:]
with open(schema_path, encoding="utf-8") as f:
    schema = json.load(f)
validator = jsonschema.Draft202012Validator(schema)
bad = 0
for path in files:
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    if "ui" not in doc:
        print(f"{path}: no ui section saved")
        bad += 1
    for err in validator.iter_errors(doc):
        where = ".".join(str(p) for p in err.absolute_path) or "(top)"
        print(f"{path}: {where}: {err.message}")
        bad += 1
sys.exit(1 if bad else 0)
