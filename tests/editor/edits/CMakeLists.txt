# tests/editor/edits
