"""Compare (or, with --write, replace) the generated table of docs/markers.md
with the table the capture layout prints.

usage: check_markers_doc.py [--write] DOC TABLE_FILE
       check_markers_doc.py DOC --run BINARY
"""
import re
import subprocess
import sys

PAT = re.compile(r"<!-- BEGIN GENERATED MARKERS -->.*?<!-- END GENERATED MARKERS -->\n", re.S)


def main(argv):
    write = argv[:1] == ["--write"]
    if write:
        argv = argv[1:]
    doc = argv[0]
    if argv[1] == "--run":
        table = subprocess.run([argv[2]], check=True, capture_output=True, text=True).stdout
    else:
        table = open(argv[1]).read()
    text = open(doc).read()
    found = PAT.search(text)
    if not found:
        print("%s: no generated marker table (BEGIN/END GENERATED MARKERS)" % doc)
        return 1
    if write:
        open(doc + ".tmp", "w").write(text[:found.start()] + table + text[found.end():])
        import os
        os.replace(doc + ".tmp", doc)
        return 0
    if found.group(0) != table:
        old, new = found.group(0).splitlines(), table.splitlines()
        for i, (a, b) in enumerate(zip(old, new)):
            if a != b:
                print("%s: table row %d differs from the capture layout:\n  doc:  %s\n  code: %s" % (doc, i, a, b))
                break
        else:
            print("%s: the table has %d lines, the capture layout %d" % (doc, len(old), len(new)))
        print("regenerate it with tests/face/regen_markers_doc.sh BUILD_DIR")
        return 1
    print("%s matches the capture layout (%d sites)" % (doc, len(table.splitlines()) - 4))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
