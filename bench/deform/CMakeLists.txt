# Face stages on the default head: building the vertex motion (mixer +
# deformer) and evaluating it frame by frame as the renderer does
# (fg_raster_eval_motion) against one OpenBLAS sgemm of the same size.
add_executable(bench_deform bench_deform.c)
target_include_directories(bench_deform PRIVATE ${PROJECT_SOURCE_DIR}/tests/deform)
pkg_check_modules(FG_BENCH_OPENBLAS REQUIRED IMPORTED_TARGET openblas) # the sgemm baseline
target_link_libraries(bench_deform PRIVATE fg_deform_core fg_raster fg_face PkgConfig::FG_BENCH_OPENBLAS m)

# Only that it runs, at a tiny size (no time thresholds on a shared machine).
add_test(NAME bench.deform.smoke COMMAND bench_deform 20 1)
set_tests_properties(bench.deform.smoke PROPERTIES LABELS no_sanitize)
