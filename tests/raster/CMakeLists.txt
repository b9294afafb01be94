# lib/raster's own tests: the rasterizer's numbers, the motion evaluator,
# errors, and goldens on the MediaPipe face.  fg_test_mesh (test meshes,
# image goldens) is also linked by the render tests and bench_render.
pkg_check_modules(FG_TEST_STB REQUIRED IMPORTED_TARGET stb)
add_library(fg_test_mesh STATIC fg_test_mesh.c fg_test_image.c)
target_link_libraries(fg_test_mesh PUBLIC facegraph::sdk fg_raster PkgConfig::FG_TEST_STB m)
target_include_directories(fg_test_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(test_raster test_raster.c)
target_link_libraries(test_raster PRIVATE fg_test_support fg_raster fg_test_mesh m)
add_test(NAME raster.raster COMMAND test_raster ${FG_SHARED_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/golden)
