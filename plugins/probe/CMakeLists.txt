# fg.probe/1: writes any buffer as .npy + .json.  The writer lives in a
# static library so the tests can check it directly.
find_package(cJSON CONFIG REQUIRED)
add_library(fg_probe_core STATIC fg_probe_core.c)
target_include_directories(fg_probe_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_probe_core PUBLIC facegraph::sdk cjson)
set_target_properties(fg_probe_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
facegraph_add_plugin(fg_probe SOURCES probe.c LIBRARIES fg_probe_core)
