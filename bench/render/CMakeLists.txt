# Rendering speed: medians of 1280×720 frames with a moving mouth.
add_executable(bench_render bench_render.c ${PROJECT_SOURCE_DIR}/tests/render/fg_test_mesh.c)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/tests/render)
target_link_libraries(bench_render PRIVATE fg_raster m)
if(TARGET fg_common AND EXISTS ${PROJECT_SOURCE_DIR}/plugins/common/fg_head.c)
  target_link_libraries(bench_render PRIVATE fg_common)
  target_compile_definitions(bench_render PRIVATE FG_BENCH_HAVE_HEAD=1)
endif()
