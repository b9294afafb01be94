# Default head and capture layout tests.
add_executable(fg_test_head test_head.c)
target_link_libraries(fg_test_head PRIVATE fg_common m)
add_test(NAME head.mesh COMMAND fg_test_head ${FG_SHARED_DIR}/assets/mediapipe-canonical-face/canonical_face_model.obj)

# Developer tools: regenerate the layout table from the head; render checks.
add_executable(fg_head_gen_layout gen_capture_layout.c)
target_link_libraries(fg_head_gen_layout PRIVATE fg_common m)
if(TARGET fg_raster)
  pkg_check_modules(FG_HEAD_STB REQUIRED IMPORTED_TARGET stb)
  add_executable(fg_head_render head_render.c)
  target_link_libraries(fg_head_render PRIVATE fg_common fg_raster PkgConfig::FG_HEAD_STB m)
endif()

# End to end: the node through the runner and fg.probe.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME head.graph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_graph.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_SOURCE_DIR}/head_probe.json ${CMAKE_CURRENT_BINARY_DIR}/graph_out)

# docs/markers.md documents the capture layout; its table is generated.
add_executable(fg_head_markers_doc markers_doc.c)
target_link_libraries(fg_head_markers_doc PRIVATE fg_common)
add_test(NAME head.markers_doc
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_markers_doc.py
                 ${CMAKE_SOURCE_DIR}/docs/markers.md --run $<TARGET_FILE:fg_head_markers_doc>)

# A character's COLOR_0 through fg.head.gltf/1 and fg.export.gltf/1.
add_test(NAME head.gltf_colors
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_gltf_colors.py ${FG_RUNNER}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gltf_colors ${FG_SHARED_DIR})
