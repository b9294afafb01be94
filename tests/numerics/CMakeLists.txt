# lib/numerics' own tests: the PCA against a reference computed here, the
# similarity fit, interval cover queries.
add_executable(test_linalg test_linalg.c)
target_link_libraries(test_linalg PRIVATE fg_test_support fg_linalg m)
foreach(t pca similarity intervals)
  add_test(NAME numerics.${t} COMMAND test_linalg ${t})
endforeach()
