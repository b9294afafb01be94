# lib/numerics' own tests: the PCA against a reference computed here, the
# similarity fit, interval cover queries.
add_executable(test_linalg test_linalg.c)
target_link_libraries(test_linalg PRIVATE fg_test_support fg_linalg m)
foreach(t pca similarity intervals)
  add_test(NAME numerics.${t} COMMAND test_linalg ${t})
endforeach()

# OpenBLAS and LAPACKE are opened by the first routine that needs them:
# loading a plugin that links lib/numerics maps neither.
add_executable(test_blas_on_demand test_blas_on_demand.c)
target_link_libraries(test_blas_on_demand PRIVATE fg_test_support fg_linalg ${CMAKE_DL_LIBS})
add_test(NAME numerics.blas_on_demand COMMAND test_blas_on_demand $<TARGET_FILE:fg_expression>)
