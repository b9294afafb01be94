# fg_layout: the mixer's region layouts (split trees and presets, their
# weights).  Static, PIC: linked by the mixer, by the editor's layout editor
# and by tests, so that neither includes a plugin's files.
find_package(cJSON CONFIG REQUIRED)
add_library(fg_layout STATIC fg_layout.c)
target_include_directories(fg_layout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_layout PUBLIC facegraph::sdk PRIVATE cjson m)
set_target_properties(fg_layout PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
