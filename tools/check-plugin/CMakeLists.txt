# `facegraph check-plugin FILE.so`, the plugin conformance checker: a
# library the runner links (runner/src/cli.c dispatches to fg_check_plugin_main).
add_library(fg_check_plugin STATIC
  check_plugin.c ck_report.c ck_descriptors.c ck_linkage.c ck_params.c ck_inputs.c ck_host.c ck_outputs.c
  ck_run.c)
target_include_directories(fg_check_plugin PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_check_plugin PRIVATE fg_framework)
