# fg_audio_clock: the playback clock (SDL audio device, wall clock without
# one) shared by fg.playback/1 and the editor's preview.
find_package(SDL2 CONFIG REQUIRED)
add_library(fg_audio_clock STATIC fg_audio_clock.c)
target_include_directories(fg_audio_clock PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_audio_clock PUBLIC facegraph::sdk PRIVATE SDL2::SDL2 ${CMAKE_DL_LIBS} m)
set_target_properties(fg_audio_clock PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
