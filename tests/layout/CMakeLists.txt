# lib/layout's own tests: every preset's weights against hand-written ones,
# bad layouts with their JSON paths, and the layouts through the mixer on
# the default head (which needs the deform core and lib/face).
add_executable(test_layout test_layout.c)
target_link_libraries(test_layout PRIVATE fg_layout fg_deform_core fg_face fg_gltf)
target_include_directories(test_layout PRIVATE ${PROJECT_SOURCE_DIR}/tests/deform) # test_util.h
add_test(NAME layout.layout COMMAND test_layout)
