# Listed by name, so that a missing folder stops the configure step.
foreach(dir batch blendshape deform editor_draw editor_eval export expression node_cache pipeline render runtime speech)
  add_subdirectory(${dir})
endforeach()
