# fg_raster: the software renderer (static, PIC), linked by the render
# plugin, the export plugin (video frames), the tests and the benchmark.
pkg_check_modules(FG_STB REQUIRED IMPORTED_TARGET stb)
add_library(fg_raster STATIC fg_raster.c)
target_include_directories(fg_raster PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_raster PUBLIC facegraph::sdk PRIVATE PkgConfig::FG_STB m)
set_target_properties(fg_raster PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
