# Framework tests: golden error messages, plugin faults, cache, probe files.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

# Test plugins: good ones in one folder, faulty ones in another, both outside
# the runner's own plugin dir so normal runs never see them.
set(FG_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(FG_BAD_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
function(fg_test_plugin name dir)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE facegraph::sdk)
  set_target_properties(${name} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${dir})
endfunction()
fg_test_plugin(fg_test_nodes ${FG_TEST_PLUGIN_DIR} plugins/test_nodes.c)
fg_test_plugin(fg_bad_abi ${FG_BAD_PLUGIN_DIR} plugins/bad_abi.c)
fg_test_plugin(fg_abi_v2_only ${FG_BAD_PLUGIN_DIR} plugins/abi_v2_only.c)
fg_test_plugin(fg_no_entry ${FG_BAD_PLUGIN_DIR} plugins/no_entry.c)
fg_test_plugin(fg_dup_type ${FG_BAD_PLUGIN_DIR} plugins/dup_type.c)
fg_test_plugin(fg_not_loadable ${FG_BAD_PLUGIN_DIR} plugins/not_loadable.c)
add_custom_target(fg_framework_test_plugins ALL DEPENDS
  fg_test_nodes fg_bad_abi fg_abi_v2_only fg_no_entry fg_dup_type fg_not_loadable fg_probe facegraph)

set(FG_TEST_ENV
  "FACEGRAPH_PLUGIN_PATH=${FG_PLUGIN_BUILD_DIR}:${FG_TEST_PLUGIN_DIR}"
  "FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache"
  "ASAN_OPTIONS=detect_leaks=1")

# Golden tests: one per file in tests/framework/golden/ (graph, args,
# expected exit code and exact stderr); the graphs wrong on purpose they
# run are in tests/framework/errors/, the others in cases/ (and graphs/).
file(GLOB fg_golden ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.txt)
list(SORT fg_golden)
foreach(g ${fg_golden})
  get_filename_component(name ${g} NAME_WE)
  add_test(NAME framework.golden.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_golden.py
      --runner $<TARGET_FILE:facegraph> --source ${PROJECT_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/golden-work --case ${g})
  set_tests_properties(framework.golden.${name} PROPERTIES ENVIRONMENT "${FG_TEST_ENV}" TIMEOUT 60)
endforeach()

# Script tests: plugin faults, atomic outputs, probe .npy files, CLI.
foreach(t plugin_faults outputs outputs_safety probe cli malformed inspect disk_cache disk_cache_deps list_param)
  add_test(NAME framework.${t}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py
      --runner $<TARGET_FILE:facegraph> --source ${PROJECT_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${t}-work
      --plugins ${FG_PLUGIN_BUILD_DIR} --test-plugins ${FG_TEST_PLUGIN_DIR}
      --bad-plugins ${FG_BAD_PLUGIN_DIR})
  set_tests_properties(framework.${t} PROPERTIES ENVIRONMENT "${FG_TEST_ENV}" TIMEOUT 60)
endforeach()
# Its glTF part reads the MediaPipe face from the shared folder.
set_tests_properties(framework.disk_cache_deps PROPERTIES ENVIRONMENT
  "${FG_TEST_ENV};FG_MEDIAPIPE_DIR=${FG_SHARED_DIR}/assets/mediapipe-canonical-face")

# The plugin index: a plugin that counts its loads, built good and bad, in a
# dir of its own (the test copies them to touch and replace them).
set(FG_COUNTED_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/counted_plugins)
fg_test_plugin(fg_counted ${FG_COUNTED_PLUGIN_DIR} plugins/load_counter.c)
fg_test_plugin(fg_counted_bad ${FG_COUNTED_PLUGIN_DIR} plugins/load_counter.c)
target_compile_definitions(fg_counted_bad PRIVATE FG_COUNTED_BAD_ABI=1)
add_dependencies(fg_framework_test_plugins fg_counted fg_counted_bad)
add_test(NAME framework.plugin_index
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_index.py
    --runner $<TARGET_FILE:facegraph> --source ${PROJECT_SOURCE_DIR}
    --work ${CMAKE_CURRENT_BINARY_DIR}/plugin_index-work
    --plugins ${FG_PLUGIN_BUILD_DIR} --test-plugins ${FG_TEST_PLUGIN_DIR}
    --bad-plugins ${FG_BAD_PLUGIN_DIR})
set_tests_properties(framework.plugin_index PROPERTIES TIMEOUT 60
  ENVIRONMENT "${FG_TEST_ENV};FG_COUNTED_DIR=${FG_COUNTED_PLUGIN_DIR}")

# C tests against the library: JSON positions, runtime cache, host services.
foreach(t json_pos runtime_cache runtime_start host shared_file node_cache registry_index fs suggest desc_check)
  add_executable(test_fw_${t} test_${t}.c)
  target_link_libraries(test_fw_${t} PRIVATE fg_framework fg_probe_core fg_test_support)
  target_compile_definitions(test_fw_${t} PRIVATE
    FG_TEST_PLUGIN_DIR="${FG_TEST_PLUGIN_DIR}" FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}")
  add_dependencies(test_fw_${t} fg_framework_test_plugins)
  add_test(NAME framework.${t} COMMAND test_fw_${t})
  set_tests_properties(framework.${t} PROPERTIES ENVIRONMENT "${FG_TEST_ENV}" TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# Real runs of the renderer, the exporters and ffmpeg: slower under the sanitizers.
set_tests_properties(framework.outputs_safety PROPERTIES TIMEOUT 150)

# Plugins that crash, abort, hang or exit() in their constructor or a
# callback, in a dir of their own (the test copies the ones each case needs).
set(FG_CRASH_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/crash_plugins)
foreach(fault segv exit hang)
  string(TOUPPER ${fault} FAULT)
  fg_test_plugin(fg_ctor_${fault} ${FG_CRASH_PLUGIN_DIR} plugins/ctor_fault.c)
  target_compile_definitions(fg_ctor_${fault} PRIVATE CTOR_FAULT_${FAULT}=1)
  add_dependencies(fg_framework_test_plugins fg_ctor_${fault})
endforeach()
fg_test_plugin(fg_crashy ${FG_CRASH_PLUGIN_DIR} plugins/crashy_nodes.c)
add_dependencies(fg_framework_test_plugins fg_crashy)
add_test(NAME framework.plugin_crashes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin_crashes.py
    --runner $<TARGET_FILE:facegraph> --source ${PROJECT_SOURCE_DIR}
    --work ${CMAKE_CURRENT_BINARY_DIR}/plugin_crashes-work
    --plugins ${FG_PLUGIN_BUILD_DIR} --test-plugins ${FG_TEST_PLUGIN_DIR}
    --bad-plugins ${FG_BAD_PLUGIN_DIR})
set_tests_properties(framework.plugin_crashes PROPERTIES TIMEOUT 120
  ENVIRONMENT "${FG_TEST_ENV};FG_CRASH_DIR=${FG_CRASH_PLUGIN_DIR}")
