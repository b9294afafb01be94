# lib/face's own tests: the generated default head, the capture layout and
# its documentation, binding a mesh (fg_bind) to the markers.
set(FG_MEDIAPIPE_DIR ${FG_SHARED_DIR}/assets/mediapipe-canonical-face)
find_package(Python3 COMPONENTS Interpreter REQUIRED)

add_executable(fg_test_head test_head.c)
target_link_libraries(fg_test_head PRIVATE fg_test_support fg_face fg_linalg m)
add_test(NAME face.head COMMAND fg_test_head ${FG_MEDIAPIPE_DIR}/canonical_face_model.obj)

# Binding the MediaPipe face (test_util.h, the deform tests' helpers, loads it).
add_executable(test_face_bind test_bind.c)
target_include_directories(test_face_bind PRIVATE ${PROJECT_SOURCE_DIR}/tests/deform)
target_link_libraries(test_face_bind PRIVATE fg_test_support fg_face fg_gltf)
add_test(NAME face.bind COMMAND test_face_bind ${FG_MEDIAPIPE_DIR} ${PROJECT_SOURCE_DIR}/graphs/mediapipe)

# docs/markers.md documents the capture layout; its table is generated.
add_executable(fg_head_markers_doc markers_doc.c)
target_link_libraries(fg_head_markers_doc PRIVATE fg_test_support fg_face)
add_test(NAME face.markers_doc
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_markers_doc.py
                 ${CMAKE_SOURCE_DIR}/docs/markers.md --run $<TARGET_FILE:fg_head_markers_doc>)

# Developer tools: regenerate the layout table from the head; render checks.
add_executable(fg_head_gen_layout gen_capture_layout.c)
target_link_libraries(fg_head_gen_layout PRIVATE fg_test_support fg_face m)
pkg_check_modules(FG_HEAD_STB REQUIRED IMPORTED_TARGET stb)
add_executable(fg_head_render head_render.c)
target_link_libraries(fg_head_render PRIVATE fg_test_support fg_face fg_raster PkgConfig::FG_HEAD_STB m)
