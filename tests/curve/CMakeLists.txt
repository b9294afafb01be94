# lib/curve's own tests: parsing, the generators and evaluation, exact numbers.
add_executable(test_curve test_curve.c)
target_link_libraries(test_curve PRIVATE fg_test_support fg_curve m)
add_test(NAME curve.curve COMMAND test_curve)
