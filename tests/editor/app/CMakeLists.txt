# tests/editor/app: the canvas's geometry, and scripted runs of the
# editor's window with real SDL events (offscreen video driver).
add_executable(test_fe_canvas_view test_canvas_view.c)
target_link_libraries(test_fe_canvas_view PRIVATE fe_app m)
add_test(NAME editor.app.canvas_view COMMAND test_fe_canvas_view)
