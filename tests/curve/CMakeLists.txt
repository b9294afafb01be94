# lib/curve's own tests: parsing, the generators and evaluation, exact numbers.
add_executable(test_curve test_curve.c)
target_link_libraries(test_curve PRIVATE fg_curve m)
target_include_directories(test_curve PRIVATE ${PROJECT_SOURCE_DIR}/tests/expression) # fg_etest.h
add_test(NAME curve.curve COMMAND test_curve)
