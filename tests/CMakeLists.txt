# Each folder under tests/ adds its own tests.  FG_RUNNER is the runner,
# FG_SOURCE_DIR the repo, FG_SHARED_DIR the read-only ../shared (found by the top level).
set(FG_RUNNER $<TARGET_FILE:facegraph>)
# Listed by name, so that a missing folder stops the configure step.
foreach(dir batch blendshape check_plugin curve deform editor export expression framework fuzz head install layout life raster
            render schema sdk speech)
  add_subdirectory(${dir})
endforeach()

# The sources against .clang-format (scripts/format.sh --check).  Present but
# disabled until the tree has been formatted once; then configure with
# -DFG_FORMAT_CHECK=ON (or make that the default).
option(FG_FORMAT_CHECK "Enable format.check: the sources match .clang-format" OFF)
add_test(NAME format.check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(format.check PROPERTIES LABELS format TIMEOUT 120)
if(NOT FG_FORMAT_CHECK)
  set_tests_properties(format.check PROPERTIES DISABLED TRUE)
endif()
