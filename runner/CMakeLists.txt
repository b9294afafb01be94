# The runner: the `facegraph` executable (main, the command line, `facegraph cache`)
# on the framework library, check-plugin and batch.
add_executable(facegraph src/main.c src/cli.c src/cache_cmd.c src/espeak_ready.c)
# lib/speech: fg_espeak_child.h, how the synthesis program started ahead is
# handed to the speech plugin.
target_include_directories(facegraph PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/lib/speech)
target_link_libraries(facegraph PRIVATE fg_framework fg_check_plugin fg_batch)
install(TARGETS facegraph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
