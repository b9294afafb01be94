# fg_curve: the intensity curve (keys and generators), parsed from its JSON
# and evaluated.  Static, PIC: linked by the intensity-curve plugin, by the
# editor's curve editor and by tests.
find_package(cJSON CONFIG REQUIRED)
add_library(fg_curve STATIC fg_curve.c)
target_include_directories(fg_curve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_curve PUBLIC facegraph::sdk PRIVATE cjson m)
set_target_properties(fg_curve PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
