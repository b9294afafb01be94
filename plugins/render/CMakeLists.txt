# The renderer itself is lib/raster (fg_raster).

# fg_playback_core: the SDL2 playback window; its clock is lib/playback's
# (fg_audio_clock), the one the editor's preview plays by too.
find_package(SDL2 CONFIG REQUIRED)
add_library(fg_playback_core STATIC fg_playback.c)
target_include_directories(fg_playback_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_playback_core PUBLIC fg_raster PRIVATE fg_audio_clock SDL2::SDL2 m)
set_target_properties(fg_playback_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

# Two plugin files, so that a graph that renders frames never loads SDL2
# (~14 ms of dynamic linking at every start): fg_render.so has
# fg.render.frames/1, fg_playback.so has fg.playback/1.
facegraph_add_plugin(fg_render SOURCES fg_render_plugin.c fg_render_node.c LIBRARIES fg_raster)
facegraph_add_plugin(fg_playback SOURCES fg_playback_plugin.c fg_render_node.c LIBRARIES fg_playback_core fg_raster)
