# lib/sys's own tests: the atomic writer and its temporary names, the clocks,
# the memory rewind, the number formatting, XXH3's two builds.
add_executable(test_files test_files.c)
target_link_libraries(test_files PRIVATE fg_test_support fg_sys)
add_test(NAME sys.files COMMAND test_files)
set_tests_properties(sys.files PROPERTIES TIMEOUT 60)

add_executable(test_clock test_clock.c)
target_link_libraries(test_clock PRIVATE fg_test_support fg_sys)
add_test(NAME sys.clock COMMAND test_clock)

add_executable(test_rewind test_rewind.c)
target_link_libraries(test_rewind PRIVATE fg_test_support fg_sys)
add_test(NAME sys.rewind COMMAND test_rewind)
set_tests_properties(sys.rewind PROPERTIES TIMEOUT 60)

add_executable(test_decimal test_decimal.c)
target_link_libraries(test_decimal PRIVATE fg_test_support fg_sys m)
add_test(NAME sys.decimal COMMAND test_decimal)
set_tests_properties(sys.decimal PROPERTIES TIMEOUT 120)

add_executable(test_xxh3 test_xxh3.c)
target_link_libraries(test_xxh3 PRIVATE fg_test_support fg_sys)
add_test(NAME sys.xxh3 COMMAND test_xxh3)
