# fg_raster: the software renderer, its camera arguments and head poses
# (static, PIC).  Linked by the render and playback plugins, the export
# plugin (video frames, glTF pose keys), tests and benchmarks; a library of
# its own so that no plugin includes another plugin's files.
pkg_check_modules(FG_STB REQUIRED IMPORTED_TARGET stb)
add_library(fg_raster STATIC fg_raster.c fg_raster_png.c fg_render_args.c fg_pose.c)
target_include_directories(fg_raster PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_raster PUBLIC facegraph::sdk PRIVATE fg_sys PkgConfig::FG_STB m)
set_target_properties(fg_raster PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
# The pixel loops gain about 5% at -O3 over RelWithDebInfo's -O2 (bench_render).
target_compile_options(fg_raster PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
