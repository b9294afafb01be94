# Each folder under tests/ adds its own tests.  FG_RUNNER is the runner,
# FG_SOURCE_DIR the repo, FG_SHARED_DIR the read-only ../shared (found by the top level).
set(FG_RUNNER $<TARGET_FILE:facegraph>)
file(GLOB fg_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT fg_test_dirs)
foreach(dir ${fg_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
