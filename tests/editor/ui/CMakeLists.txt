# tests/editor/ui: the widget layer under SDL's offscreen video driver, driven
# by real SDL events pushed into SDL's queue.
add_library(fe_ui_harness STATIC ui_harness.c)
target_link_libraries(fe_ui_harness PUBLIC fe_ui fg_test_support)
target_include_directories(fe_ui_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(test_ui_widgets test_ui_widgets.c)
target_link_libraries(test_ui_widgets PRIVATE fe_ui_harness m)

# Clean under ASan with no suppressions: SDL2_ttf opens the font file itself
# (no fontconfig), and the harness keeps SDL from loading Mesa's EGL.
set(fe_ui_test_env "SDL_VIDEODRIVER=offscreen;SDL_AUDIODRIVER=dummy")
foreach(case text_field slider number dropdown hot_active render text_scale modal tooltip scroll misc
             tab_order text_cache antialias)
  add_test(NAME editor.ui.${case} COMMAND test_ui_widgets ${case})
  set_tests_properties(editor.ui.${case} PROPERTIES TIMEOUT 60 ENVIRONMENT "${fe_ui_test_env}")
endforeach()

# A canvas-like frame (30 nodes, 40 wires, a panel) at 1920x1080 with the
# software renderer must stay well under 16 ms; under the sanitizers it
# only reports.
add_executable(test_ui_speed test_ui_speed.c)
target_link_libraries(test_ui_speed PRIVATE fe_ui_harness m)
if(FG_SANITIZE)
  set(fe_ui_speed_limit 0)
else()
  set(fe_ui_speed_limit 10)
endif()
add_test(NAME editor.ui.draw_speed COMMAND test_ui_speed ${fe_ui_speed_limit})
set_tests_properties(editor.ui.draw_speed PROPERTIES TIMEOUT 60 ENVIRONMENT "${fe_ui_test_env}")
