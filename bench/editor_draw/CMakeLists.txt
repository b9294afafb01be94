# bench/editor_draw: frames per second of the editor's window drawing a
# 30-node graph at 1920x1080 (software renderer, one core).
add_executable(bench_editor_draw bench_editor_draw.c)
target_link_libraries(bench_editor_draw PRIVATE fe_app)
# Only that the benchmark runs (2 frames, 1 run); no timing is checked.
add_test(NAME bench.editor_draw.smoke
  COMMAND bench_editor_draw ${PROJECT_SOURCE_DIR}/graphs/demo.json ${FG_PLUGIN_BUILD_DIR} 2 1)
set_tests_properties(bench.editor_draw.smoke PROPERTIES LABELS no_sanitize
  ENVIRONMENT "SDL_VIDEODRIVER=offscreen;SDL_AUDIODRIVER=dummy")
