# Rendering speed: medians of 1280×720 frames with a moving mouth.
add_executable(bench_render bench_render.c ${PROJECT_SOURCE_DIR}/tests/raster/fg_test_mesh.c)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/tests/raster)
target_link_libraries(bench_render PRIVATE fg_raster m)
target_link_libraries(bench_render PRIVATE fg_face)
# Only that the benchmark runs (2 frames, 1 run); no timing is checked.
set(FG_BENCH_SHARED_DIR ${FG_SHARED_DIR})
add_test(NAME bench.render.smoke COMMAND bench_render ${FG_BENCH_SHARED_DIR} 2 1)
set_tests_properties(bench.render.smoke PROPERTIES LABELS no_sanitize)
