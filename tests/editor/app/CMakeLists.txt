# tests/editor/app: the canvas's geometry, and scripted runs of the
# editor's window with real SDL events (offscreen video driver).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FE_TEST_STB REQUIRED IMPORTED_TARGET stb)

add_executable(test_fe_canvas_view test_canvas_view.c)
target_link_libraries(test_fe_canvas_view PRIVATE fg_test_support fe_app m)
add_test(NAME editor.app.canvas_view COMMAND test_fe_canvas_view)

# The harness the scripted tests (also the panels' ones) link.
add_library(fe_test_driver STATIC fe_test_driver.c fe_test_demo.c)
target_include_directories(fe_test_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_test_driver PUBLIC fe_app fg_test_support PkgConfig::FE_TEST_STB m)

set(FE_APP_TEST_DIR ${CMAKE_CURRENT_BINARY_DIR}/work)
set(FE_APP_GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden)
function(fe_app_test name)
  add_executable(test_fe_${name} test_${name}.c)
  target_link_libraries(test_fe_${name} PRIVATE fe_test_driver)
  add_test(NAME editor.app.${name} COMMAND test_fe_${name} ${ARGN})
  set_tests_properties(editor.app.${name} PROPERTIES TIMEOUT 90
    ENVIRONMENT "SDL_VIDEODRIVER=offscreen;SDL_RENDER_DRIVER=software;SDL_FRAMEBUFFER_ACCELERATION=0;SDL_AUDIODRIVER=dummy")
endfunction()

fe_app_test(build_demo ${PROJECT_SOURCE_DIR}/graphs/demo.json ${FE_APP_TEST_DIR}/build_demo
  ${FG_PLUGIN_BUILD_DIR} ${FE_APP_GOLDEN})
fe_app_test(files ${FE_APP_TEST_DIR}/files ${FG_PLUGIN_BUILD_DIR})
fe_app_test(edit ${PROJECT_SOURCE_DIR}/graphs/demo.json ${FE_APP_TEST_DIR}/edit ${FG_PLUGIN_BUILD_DIR})
fe_app_test(bad_input ${FE_APP_TEST_DIR}/bad_input ${FG_PLUGIN_BUILD_DIR}
  ${FE_APP_TEST_DIR}/bad_input/placeholder.png)
# A failing stage comes from the framework tests' test.fail node.
fe_app_test(failing_stage ${FE_APP_TEST_DIR}/failing_stage
  "${FG_PLUGIN_BUILD_DIR}:${PROJECT_BINARY_DIR}/tests/framework/plugins"
  ${FE_APP_TEST_DIR}/failing_stage/failed_node.png)
add_dependencies(test_fe_failing_stage fg_test_nodes)
fe_app_test(recovery ${FE_APP_TEST_DIR}/recovery ${FG_PLUGIN_BUILD_DIR})
fe_app_test(screens ${PROJECT_SOURCE_DIR}/graphs/demo.json ${FE_APP_TEST_DIR}/screens
  ${FG_PLUGIN_BUILD_DIR} ${FE_APP_GOLDEN})
fe_app_test(clipboard_x11 ${PROJECT_SOURCE_DIR}/graphs/demo.json ${FE_APP_TEST_DIR}/clipboard_x11
  ${FG_PLUGIN_BUILD_DIR})
set_tests_properties(editor.app.clipboard_x11 PROPERTIES ENVIRONMENT
  "SDL_AUDIODRIVER=dummy;ASAN_OPTIONS=fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_x11.supp")
# The command line: --help, and a bad option refused with a reason.
add_test(NAME editor.app.cli_help COMMAND facegraph-editor --help)
set_tests_properties(editor.app.cli_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: facegraph-editor")
add_test(NAME editor.app.cli_bad_size COMMAND facegraph-editor --size 10x10)
set_tests_properties(editor.app.cli_bad_size PROPERTIES WILL_FAIL TRUE)
# The pictures of docs/editor.md (not a test): see that file.
add_executable(make_docs_shots make_docs_shots.c)
target_link_libraries(make_docs_shots PRIVATE fe_test_driver)

# edits
# The param, curve and layout panels driven by real mouse events.
# With the framework's test nodes, for a LIST param (test.list/1).
fe_app_test(edits_panels ${FE_APP_TEST_DIR}/edits_panels
            ${FG_PLUGIN_BUILD_DIR}:${PROJECT_BINARY_DIR}/tests/framework/plugins)
# end edits
