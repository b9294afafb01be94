# bench/export: glTF export time of the demo's 10 s clip and of dense shapes; MP4 cost vs ffmpeg alone.
# Run: build/bin/bench_export gltf [RUNS]   and   build/bin/bench_export mp4 [RUNS] [FRAMES]
add_executable(bench_export bench_export.c)
target_link_libraries(bench_export PRIVATE fg_export_core fg_raster)
target_link_libraries(bench_export PRIVATE fg_face)
target_compile_definitions(bench_export PRIVATE FG_BENCH_EXPORT_CLIP_GRAPH="${CMAKE_CURRENT_SOURCE_DIR}/clip.json")
add_dependencies(bench_export facegraph)
# Only that it runs (a tiny size; timings on a shared machine are no test).
add_test(NAME bench.export.smoke COMMAND bench_export smoke)
set_tests_properties(bench.export.smoke PROPERTIES LABELS no_sanitize TIMEOUT 120)
