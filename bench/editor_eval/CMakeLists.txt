# bench/editor_eval: after one intensity key of the demo graph (10 s line,
# three regions), (a) the time until the playhead frame is drawn and (b)
# until the whole clip is re-evaluated, against a fresh `facegraph run` of
# the same graph measured in the same run.
# Run: build/bin/bench_editor_eval [--runs N] [--base-runs N]
add_executable(bench_editor_eval bench_editor_eval.c)
target_link_libraries(bench_editor_eval PRIVATE fe_eval fg_raster m)
target_compile_definitions(bench_editor_eval PRIVATE FG_BENCH_DEMO="${PROJECT_SOURCE_DIR}/graphs/demo.json")
add_dependencies(bench_editor_eval facegraph)

if(FG_BUILD_TESTS)
  # Only that it works (one run of each); no time thresholds.
  add_test(NAME bench.editor_eval.smoke COMMAND bench_editor_eval --runs 1 --base-runs 1)
  set_tests_properties(bench.editor_eval.smoke PROPERTIES LABELS no_sanitize TIMEOUT 300)
endif()
