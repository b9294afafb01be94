# lib/layout's own tests: every preset's weights against hand-written ones
# (layout_presets.h, shared with the mixer's tests in tests/deform), bad
# layouts with their JSON paths.
add_executable(test_layout test_layout.c)
target_link_libraries(test_layout PRIVATE fg_test_support fg_layout m)
add_test(NAME layout.layout COMMAND test_layout)
