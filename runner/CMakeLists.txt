# The runner: the `facegraph` executable (main, the command line, `facegraph cache`)
# on the framework library, check-plugin and batch.
add_executable(facegraph src/main.c src/cli.c src/cache_cmd.c)
target_include_directories(facegraph PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(facegraph PRIVATE fg_framework fg_check_plugin fg_batch)
install(TARGETS facegraph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
