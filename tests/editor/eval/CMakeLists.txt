# tests/editor/eval
