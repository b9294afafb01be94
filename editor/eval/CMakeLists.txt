# fe_eval: evaluating the edited graph on a worker thread (no SDL).
find_package(Threads REQUIRED)
file(GLOB fe_eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(fe_eval_sources) # TEMPORARY-GUARD: removed when the folder has sources
add_library(fe_eval STATIC ${fe_eval_sources})
target_include_directories(fe_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_eval PUBLIC fe_model fg_framework fg_raster Threads::Threads m)
endif()
# The preview (editor/app/fe_preview.c) plays through lib/playback's clock;
# until fe_app links fg_audio_clock itself, it is added once fe_app exists.
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL fe_eval_link_audio_clock)
function(fe_eval_link_audio_clock)
  if(TARGET fe_app)
    target_link_libraries(fe_app PUBLIC fg_audio_clock)
  endif()
endfunction()
