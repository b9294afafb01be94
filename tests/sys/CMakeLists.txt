# lib/sys's own tests: the atomic writer and its temporary names, the clocks.
add_executable(test_files test_files.c)
target_link_libraries(test_files PRIVATE fg_sys)
target_include_directories(test_files PRIVATE ${PROJECT_SOURCE_DIR}/tests/expression) # fg_etest.h
add_test(NAME sys.files COMMAND test_files)
set_tests_properties(sys.files PROPERTIES TIMEOUT 60)

add_executable(test_clock test_clock.c)
target_link_libraries(test_clock PRIVATE fg_sys)
target_include_directories(test_clock PRIVATE ${PROJECT_SOURCE_DIR}/tests/expression) # fg_etest.h
add_test(NAME sys.clock COMMAND test_clock)
