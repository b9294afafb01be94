# fg_linalg: the numerics the libraries and plugins share: the one PCA and
# the similarity fit (LAPACK, BLAS), and which interval covers each point.
# Static, PIC.  A file that calls none of the LAPACK routines does not pull
# them in, so a plugin linked with --as-needed does not load OpenBLAS.
pkg_check_modules(FG_LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(FG_OPENBLAS REQUIRED IMPORTED_TARGET openblas)
add_library(fg_linalg STATIC fg_linalg.c fg_intervals.c)
target_include_directories(fg_linalg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_linalg PUBLIC facegraph::sdk PRIVATE PkgConfig::FG_LAPACKE PkgConfig::FG_OPENBLAS m)
set_target_properties(fg_linalg PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
