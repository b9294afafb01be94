# tests/editor/ui
