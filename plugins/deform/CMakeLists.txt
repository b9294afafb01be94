# fg.face.mixer/1 and fg.face.deformer/1.  The numerical core is a static
# library so tests and benchmarks check its numbers directly.
add_library(fg_deform_core STATIC fg_deform.c fg_mix.c fg_lipsync.c)
target_include_directories(fg_deform_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_deform_core PUBLIC fg_face fg_layout fg_speech_lib PRIVATE fg_sys m)
set_target_properties(fg_deform_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

facegraph_add_plugin(fg_deform SOURCES fg_deform_plugin.c fg_deform_cache.c LIBRARIES fg_deform_core fg_sys)
