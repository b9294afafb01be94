# fg_face: the face model: the generated default head (fg_head,
# fg_head_shape), the 103 capture marker sites (fg_capture_layout), face
# coordinates from the feature points (fg_facecoords), binding any mesh to
# the markers (fg_bind) and the ARKit shapes (fg_arkit, fg_arkit_shapes).
# Static, PIC: linked by the head, glTF head, blendshape and deform plugins,
# by fg_speech_lib (the viseme model moves the capture markers) and by tests.
find_package(cJSON CONFIG REQUIRED)
add_library(fg_face STATIC fg_arkit.c fg_arkit_shapes.c fg_bind.c fg_capture_layout.c fg_facecoords.c fg_head.c
                           fg_head_shape.c)
target_include_directories(fg_face PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_face PUBLIC facegraph::sdk PRIVATE fg_linalg cjson m)
set_target_properties(fg_face PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
