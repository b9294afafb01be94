# Editor tests: the headless model and edits, evaluation scheduling, the
# widget layer, and scripted runs of the window with real SDL events.
foreach(dir model edits eval ui app)
  add_subdirectory(${dir})
endforeach()
