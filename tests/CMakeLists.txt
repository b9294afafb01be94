# Each folder under tests/ adds its own tests.  FG_RUNNER is the runner,
# FG_SOURCE_DIR the repo, FG_SHARED_DIR the read-only ../shared (found by the top level).
set(FG_RUNNER $<TARGET_FILE:facegraph>)
# Listed by name, so that a missing folder stops the configure step.
foreach(dir batch blendshape check_plugin curve deform export expression framework fuzz head install layout life raster render schema sdk speech)
  add_subdirectory(${dir})
endforeach()
