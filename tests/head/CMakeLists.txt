# Default head and capture layout tests.
add_executable(fg_test_head test_head.c)
target_link_libraries(fg_test_head PRIVATE fg_face fg_linalg m)
add_test(NAME head.mesh COMMAND fg_test_head ${FG_SHARED_DIR}/assets/mediapipe-canonical-face/canonical_face_model.obj)

# Developer tools: regenerate the layout table from the head; render checks.
add_executable(fg_head_gen_layout gen_capture_layout.c)
target_link_libraries(fg_head_gen_layout PRIVATE fg_face m)
if(TARGET fg_raster)
  pkg_check_modules(FG_HEAD_STB REQUIRED IMPORTED_TARGET stb)
  add_executable(fg_head_render head_render.c)
  target_link_libraries(fg_head_render PRIVATE fg_face fg_raster PkgConfig::FG_HEAD_STB m)
endif()

# End to end: the node through the runner and fg.probe.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME head.graph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_graph.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_SOURCE_DIR}/head_probe.json ${CMAKE_CURRENT_BINARY_DIR}/graph_out)

# docs/markers.md documents the capture layout; its table is generated.
add_executable(fg_head_markers_doc markers_doc.c)
target_link_libraries(fg_head_markers_doc PRIVATE fg_face)
add_test(NAME head.markers_doc
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_markers_doc.py
                 ${CMAKE_SOURCE_DIR}/docs/markers.md --run $<TARGET_FILE:fg_head_markers_doc>)
