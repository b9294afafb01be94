# fe_app: the editor's window (everything but main.c, so tests can drive
# it), and the executable build/bin/facegraph-editor.
find_package(SDL2 CONFIG REQUIRED)
file(GLOB fe_app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM fe_app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
if(fe_app_sources) # TEMPORARY-GUARD: removed when the folder has sources
add_library(fe_app STATIC ${fe_app_sources})
target_include_directories(fe_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The other editor libraries join as their folders get sources.
foreach(lib fe_model fe_eval fe_ui)
  if(TARGET ${lib})
    target_link_libraries(fe_app PUBLIC ${lib})
    string(TOUPPER ${lib} lib_upper)
    target_compile_definitions(fe_app PUBLIC FE_HAVE_${lib_upper}=1)
  endif()
endforeach()
# The panels other modules write, as their sources appear.
foreach(panel preview params_panel curve_panel layout_panel)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe_${panel}.c)
    string(TOUPPER ${panel} panel_upper)
    target_compile_definitions(fe_app PUBLIC FE_HAVE_${panel_upper}=1)
  endif()
endforeach()
# The preview plays sound on the one audio clock (lib/playback).
if(TARGET fg_audio_clock)
  target_link_libraries(fe_app PUBLIC fg_audio_clock)
endif()
target_link_libraries(fe_app PUBLIC fg_framework fg_raster fg_layout fg_curve SDL2::SDL2 m)
add_executable(facegraph-editor main.c)
target_link_libraries(facegraph-editor PRIVATE fe_app)
install(TARGETS facegraph-editor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
