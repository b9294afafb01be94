# Expression tests: unit tests on the core library (exact numbers), and
# end-to-end runs through the runner on small simulated databases.
set(fg_expr_unit sampler pipeline dbsafety loops)
foreach(t ${fg_expr_unit})
  add_executable(test_expr_${t} test_${t}.c)
  target_link_libraries(test_expr_${t} PRIVATE fg_test_support fg_expression_db_core)
  add_test(NAME expression.${t} COMMAND test_expr_${t} ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(expression.${t} PROPERTIES TIMEOUT 180 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endforeach()

# End to end through the runner (db commands, sampler, intensity, bad input)
# and the importer (C3D and CSV fixtures written by the test itself).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
foreach(t runner import dbprocs)
  add_test(NAME expression.${t}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py --runner ${FG_RUNNER}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/${t}_work --plugins $<TARGET_FILE_DIR:fg_expression>)
  set_tests_properties(expression.${t} PROPERTIES TIMEOUT 180)
endforeach()
# Real processes racing, killed and signalled: slow under the sanitizers.
set_tests_properties(expression.dbprocs PROPERTIES TIMEOUT 300)

# The database fuzzer's seed (tests/fuzz/seeds/db/tiny.db is its output):
# built, not run; `make_db_seed FILE` remakes it.
add_executable(make_db_seed make_db_seed.c)
target_link_libraries(make_db_seed PRIVATE fg_expression_db_core)

# Readable emotions: each emotion's characteristic actions, measured on the
# deformed default head (whole face and the upper/lower regions), reach
# posed-capture amplitudes at intensity 1; intensity 2 doubles them.
add_test(NAME expression.amplitudes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_amplitudes.py ${FG_RUNNER}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/amplitudes_work)
# The first run makes the default database (about 30 s here).
set_tests_properties(expression.amplitudes PROPERTIES TIMEOUT 300)

# The host's and the expression core's progress callbacks in one file.
add_executable(test_expr_progress_names test_progress_names.c)
target_link_libraries(test_expr_progress_names PRIVATE fg_test_support fg_framework)
target_include_directories(test_expr_progress_names PRIVATE ${PROJECT_SOURCE_DIR}/plugins/expression)
add_test(NAME expression.progress_names COMMAND test_expr_progress_names)

# The samplers' shared database connection follows a file replaced within
# one process.
add_executable(test_expr_shared_db test_shared_db.c)
target_link_libraries(test_expr_shared_db PRIVATE fg_test_support fg_framework)
target_compile_definitions(test_expr_shared_db PRIVATE FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}")
add_test(NAME expression.shared_db COMMAND test_expr_shared_db ${FG_RUNNER} ${CMAKE_CURRENT_BINARY_DIR}/shared_db_work)
set_tests_properties(expression.shared_db PROPERTIES TIMEOUT 120
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/shared_db_work/cache")
