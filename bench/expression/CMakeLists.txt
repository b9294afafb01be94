# Expression: paper-scale simulate + build, and the sampler (indexed
# candidate search against an exhaustive scan in the same run).
if(TARGET fg_expression_db_core)
  add_executable(bench_expression bench_expression.c)
  target_link_libraries(bench_expression PRIVATE fg_expression_db_core)
  # Only that it runs, at a tiny size (no time thresholds on a shared machine).
  add_test(NAME bench.expression.smoke COMMAND bench_expression --sentences 2 --runs 1 --work ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(bench.expression.smoke PROPERTIES LABELS no_sanitize TIMEOUT 120)
  # Load time of plugin files (here the expression plugin against the
  # head plugin, which links nothing but libc and libm).
  add_executable(bench_plugin_load bench_plugin_load.c)
  target_link_libraries(bench_plugin_load PRIVATE ${CMAKE_DL_LIBS})
  add_test(NAME bench.expression.load_smoke COMMAND bench_plugin_load --runs 1 $<TARGET_FILE:fg_head>
           $<TARGET_FILE:fg_expression>)
  set_tests_properties(bench.expression.load_smoke PROPERTIES LABELS no_sanitize TIMEOUT 60)
endif()
