# bench/node_cache: a graph run as separate runner processes with an empty
# node cache (baseline) and with the cache the previous run left.
# Run: build/bin/bench_node_cache [--runs N] [--graph FILE]
add_executable(bench_node_cache bench_node_cache.c)
target_compile_definitions(bench_node_cache PRIVATE
  FG_BENCH_GRAPH="${PROJECT_SOURCE_DIR}/graphs/paper/fig6a.json")
add_dependencies(bench_node_cache facegraph)

if(FG_BUILD_TESTS)
  # Only that it works (one run of a tiny graph); no time thresholds.
  add_test(NAME bench.node_cache.smoke
    COMMAND bench_node_cache --runs 1 --graph ${CMAKE_CURRENT_SOURCE_DIR}/tiny.json)
  set_tests_properties(bench.node_cache.smoke PROPERTIES LABELS no_sanitize TIMEOUT 120)
endif()
