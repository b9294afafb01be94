# bench/runtime: runner start + load + validate of the seven-stage graph
# (process time vs `facegraph --version`), and the runtime's cost per node vs
# a direct-call chain of the same stages in the same run.
# Run: build/bin/bench_runtime [--runs N]
add_executable(bench_runtime bench_runtime.c)
target_link_libraries(bench_runtime PRIVATE fg_framework)
target_compile_definitions(bench_runtime PRIVATE
  FG_BENCH_GRAPH="${CMAKE_CURRENT_SOURCE_DIR}/seven_stages.json")
add_dependencies(bench_runtime facegraph)

if(FG_BUILD_TESTS)
  # Only that it works (tiny sizes, one run); no time thresholds.  It uses
  # the default cache dir, like the end-to-end tests, so the default
  # expression database is built once for all of them.
  add_test(NAME bench.runtime.smoke COMMAND bench_runtime --runs 1 --tiny)
  set_tests_properties(bench.runtime.smoke PROPERTIES LABELS no_sanitize TIMEOUT 120)
endif()
