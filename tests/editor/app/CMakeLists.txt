# tests/editor/app
