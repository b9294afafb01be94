# `facegraph batch`: sharding, job counts, resuming after SIGKILL, bad rows,
# a real single-node Slurm cluster and the Kubernetes Indexed Job path.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

# The crash guard's test plugin, alone in a folder: a row can make its
# worker crash.
set(FG_BATCH_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
add_library(fg_batch_crashy MODULE ${PROJECT_SOURCE_DIR}/tests/framework/plugins/crashy_nodes.c)
target_link_libraries(fg_batch_crashy PRIVATE facegraph::sdk)
set_target_properties(fg_batch_crashy PROPERTIES PREFIX "" OUTPUT_NAME fg_crashy C_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${FG_BATCH_PLUGIN_DIR})
add_custom_target(fg_batch_test_deps ALL DEPENDS fg_batch_crashy facegraph)

foreach(t shards_jobs kubernetes kill_resume kill_hashing crash_finishing malformed plugin_validate folder slurm docs_yaml
          lazy_hash no_outputs row_ahead shared_rig records_exact bind)
  add_test(NAME batch.${t}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_batch.py ${t}
                   $<TARGET_FILE:facegraph> ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(batch.${t} PROPERTIES TIMEOUT 120 LABELS batch
    ENVIRONMENT "FACEGRAPH_PLUGIN_PATH=${FG_PLUGIN_BUILD_DIR}:${FG_BATCH_PLUGIN_DIR};FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache;FG_SOURCE_DIR=${PROJECT_SOURCE_DIR};ASAN_OPTIONS=detect_leaks=1")
endforeach()
set_tests_properties(batch.slurm PROPERTIES SKIP_REGULAR_EXPRESSION "^SKIP: ")

# The outputs' SHA-256, in a forked child too, and no page fault a block
# after a fork.
add_executable(test_batch_hash test_batch_hash.c)
target_link_libraries(test_batch_hash PRIVATE fg_batch fg_test_support)
add_test(NAME batch.hash COMMAND test_batch_hash)
set_tests_properties(batch.hash PROPERTIES TIMEOUT 60 LABELS batch WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
