# fe_app: the editor's window (everything but main.c, so tests can drive
# it), and the executable build/bin/facegraph-editor.  The preview plays
# sound on the one audio clock (lib/playback).
find_package(SDL2 CONFIG REQUIRED)
file(GLOB fe_app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM fe_app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
add_library(fe_app STATIC ${fe_app_sources})
target_include_directories(fe_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_app PUBLIC fe_model fe_eval fe_ui fg_audio_clock fg_framework fg_raster fg_layout fg_curve
                      SDL2::SDL2 m)
add_executable(facegraph-editor main.c)
target_link_libraries(facegraph-editor PRIVATE fe_app)
install(TARGETS facegraph-editor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
