# tests/editor/eval: cancellation, coalescing, dirty re-runs, failures,
# and the files the editor writes against `facegraph run`'s.
set(FE_EVAL_TEST_ENV
  "FACEGRAPH_PLUGIN_PATH=${FG_PLUGIN_BUILD_DIR}"
  "FACEGRAPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache"
  "ASAN_OPTIONS=detect_leaks=1")
set(FE_EVAL_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/tests/framework/plugins)
foreach(t cancel demo)
  add_executable(test_editor_eval_${t} test_${t}.c)
  target_link_libraries(test_editor_eval_${t} PRIVATE fe_eval fg_test_support)
  target_compile_definitions(test_editor_eval_${t} PRIVATE
    FG_TEST_PLUGIN_DIR="${FE_EVAL_TEST_PLUGIN_DIR}" FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}"
    FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FE_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/${t}-work"
    FG_RUNNER="$<TARGET_FILE:facegraph>")
  add_dependencies(test_editor_eval_${t} fg_test_nodes facegraph)
  add_test(NAME editor.eval.${t} COMMAND test_editor_eval_${t})
  set_tests_properties(editor.eval.${t} PROPERTIES ENVIRONMENT "${FE_EVAL_TEST_ENV}" TIMEOUT 120)
endforeach()
# The demo graph runs the real plugins, ffmpeg included, and the runner twice.
set_tests_properties(editor.eval.demo PROPERTIES TIMEOUT 300)
# The preview's picture and clock, without a window (it lives in fe_app).
add_executable(test_editor_eval_preview test_preview.c)
target_link_libraries(test_editor_eval_preview PRIVATE fe_app fg_test_support)
target_compile_definitions(test_editor_eval_preview PRIVATE
  FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}" FG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FE_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/preview")
add_test(NAME editor.eval.preview COMMAND test_editor_eval_preview)
set_tests_properties(editor.eval.preview PROPERTIES TIMEOUT 120
  ENVIRONMENT "${FE_EVAL_TEST_ENV};SDL_AUDIODRIVER=dummy;SDL_VIDEODRIVER=offscreen")
# The panel in the editor's real window, driven by SDL events (the app's
# test harness, fe_test_driver).
add_executable(test_editor_eval_preview_ui test_preview_ui.c)
target_link_libraries(test_editor_eval_preview_ui PRIVATE fe_test_driver)
add_test(NAME editor.eval.preview_ui COMMAND test_editor_eval_preview_ui ${PROJECT_SOURCE_DIR}/graphs/demo.json
  ${CMAKE_CURRENT_BINARY_DIR}/preview_ui ${FG_PLUGIN_BUILD_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cache)
set_tests_properties(editor.eval.preview_ui PROPERTIES TIMEOUT 400
  ENVIRONMENT "SDL_VIDEODRIVER=offscreen;SDL_RENDER_DRIVER=software;SDL_FRAMEBUFFER_ACCELERATION=0;SDL_AUDIODRIVER=dummy")
