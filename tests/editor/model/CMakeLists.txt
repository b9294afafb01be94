# tests/editor/model: the document, undo/redo, selection, copy/paste,
# recovery and dirty tracking, headless, against the built plugins.
set(FE_MODEL_TEST_ENV
  "FACEGRAPH_PLUGIN_PATH=${FG_PLUGIN_BUILD_DIR}"
  "FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache"
  "XDG_STATE_HOME=${CMAKE_CURRENT_BINARY_DIR}/state"
  "ASAN_OPTIONS=detect_leaks=1")
foreach(t doc_undo doc_files doc_dirty recovery clipboard doc_random)
  add_executable(test_editor_model_${t} test_${t}.c)
  target_link_libraries(test_editor_model_${t} PRIVATE fe_model fg_test_support)
  target_include_directories(test_editor_model_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_editor_model_${t} PRIVATE
    FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}" FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}" FE_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/${t}-work")
  add_test(NAME editor.model.${t} COMMAND test_editor_model_${t})
  set_tests_properties(editor.model.${t} PROPERTIES ENVIRONMENT "${FE_MODEL_TEST_ENV}" TIMEOUT 120)
endforeach()

# What the model saved is a graph the schema accepts (ui section included).
set(FE_SAVED ${CMAKE_CURRENT_BINARY_DIR}/doc_files-work)
add_test(NAME editor.model.saved_schema
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_saved_schema.py
          ${PROJECT_SOURCE_DIR}/graphs/facegraph.schema.json
          ${FE_SAVED}/demo.json ${FE_SAVED}/ui.json ${FE_SAVED}/mystery.json ${FE_SAVED}/dangling.json)
set_tests_properties(editor.model.doc_files PROPERTIES FIXTURES_SETUP fe_model_saved)
set_tests_properties(editor.model.saved_schema PROPERTIES FIXTURES_REQUIRED fe_model_saved TIMEOUT 60)
