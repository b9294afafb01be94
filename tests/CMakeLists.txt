# Each folder under tests/ adds its own tests.  FG_RUNNER is the runner,
# FG_SOURCE_DIR the repo, FG_SHARED_DIR the read-only ../shared (found by the top level).
set(FG_RUNNER $<TARGET_FILE:facegraph>)
# The harness every C test links (fg_test_support).
add_subdirectory(support)
# Listed by name, so that a missing folder stops the configure step.
foreach(dir batch blendshape check_plugin curve deform editor export expression face framework fuzz gltf head install layout life numerics raster
            render schema sdk speech sys)
  add_subdirectory(${dir})
endforeach()

# The sources against .clang-format (scripts/format.sh --check; run
# scripts/format.sh to reformat).
add_test(NAME format.check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(format.check PROPERTIES LABELS format TIMEOUT 120)
