# tests/editor/edits: the curve and layout edits, pure JSON and through the
# document (undo byte for byte, the plan still builds), headless.
set(FE_EDITS_TEST_ENV
  "FACEGRAPH_PLUGIN_PATH=${FG_PLUGIN_BUILD_DIR}"
  "FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache"
  "XDG_STATE_HOME=${CMAKE_CURRENT_BINARY_DIR}/state"
  "ASAN_OPTIONS=detect_leaks=1")
foreach(t curve_edit layout_edit layout_doc)
  add_executable(test_editor_edits_${t} test_${t}.c)
  target_link_libraries(test_editor_edits_${t} PRIVATE fe_model fg_test_support)
  target_include_directories(test_editor_edits_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_editor_edits_${t} PRIVATE _POSIX_C_SOURCE=200809L
    FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}" FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FE_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/${t}-work")
  add_test(NAME editor.edits.${t} COMMAND test_editor_edits_${t})
  set_tests_properties(editor.edits.${t} PROPERTIES ENVIRONMENT "${FE_EDITS_TEST_ENV}" TIMEOUT 120)
endforeach()
