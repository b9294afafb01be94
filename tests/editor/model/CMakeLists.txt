# tests/editor/model
