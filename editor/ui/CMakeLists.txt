# fe_ui: the immediate-mode widget layer over SDL_Renderer and SDL2_ttf.
find_package(SDL2 CONFIG REQUIRED)
find_package(SDL2_ttf CONFIG REQUIRED)
file(GLOB fe_ui_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fe_ui STATIC ${fe_ui_sources})
target_include_directories(fe_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_ui PUBLIC SDL2::SDL2 SDL2_ttf::SDL2_ttf m)
