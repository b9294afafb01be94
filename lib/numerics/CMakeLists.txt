# fg_linalg: the numerics the libraries and plugins share: the one PCA and
# the similarity fit (LAPACK, BLAS), and which interval covers each point.
# Static, PIC.  OpenBLAS and LAPACKE are not linked: fg_lapack.c opens
# them the first time a routine needs them (their headers only are used
# here), so a plugin that never factorises never pays their start-up.
pkg_check_modules(FG_LAPACKE REQUIRED lapacke)
pkg_check_modules(FG_OPENBLAS REQUIRED openblas)
add_library(fg_linalg STATIC fg_linalg.c fg_lapack.c fg_intervals.c)
target_include_directories(fg_linalg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(fg_linalg PRIVATE ${FG_LAPACKE_INCLUDE_DIRS} ${FG_OPENBLAS_INCLUDE_DIRS})
# The sonames of Debian's libopenblas0 and liblapacke packages.
target_compile_definitions(fg_linalg PRIVATE FG_OPENBLAS_SONAME="libopenblas.so.0"
                                             FG_LAPACKE_SONAME="liblapacke.so.3")
target_link_libraries(fg_linalg PUBLIC facegraph::sdk PRIVATE ${CMAKE_DL_LIBS} m)
set_target_properties(fg_linalg PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
