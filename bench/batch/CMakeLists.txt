# bench/batch: `facegraph batch` over 200 lines of 3-5 s (half text, half
# recorded) to glTF + WAV + cues: --jobs 2 vs --jobs 1 throughput, the
# batch's own overhead vs the summed per-row time, a re-run with every row
# done.  Run: build/bin/bench_batch [--rows 200] [--runs 3] [--work DIR] [--warm-head]
add_executable(bench_batch bench_batch.c)
# libgcrypt: SHA-256 alone, the floor of hashing a row's outputs.
pkg_check_modules(BENCH_LIBGCRYPT REQUIRED IMPORTED_TARGET libgcrypt)
target_link_libraries(bench_batch PRIVATE cjson m PkgConfig::BENCH_LIBGCRYPT)
target_include_directories(bench_batch PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(bench_batch PRIVATE FG_BENCH_TEMPLATE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(bench_batch facegraph)
# Works at all (a few short rows); no threshold.
add_test(NAME bench.batch.smoke COMMAND bench_batch --rows 4 --runs 1 --work ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(bench.batch.smoke PROPERTIES LABELS no_sanitize TIMEOUT 90
  ENVIRONMENT "FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
