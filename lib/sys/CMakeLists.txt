# fg_sys: files written whole (temporary file, then rename) with the
# temporary names every writer shares, the clocks, the error message
# helper, the memory rewind (fg_rewind.h) and printf's number formats
# without printf (fg_decimal.h).  Static, PIC: linked
# by the framework, the plugins that write files or time work, the editor
# and the tools.
add_library(fg_sys STATIC fg_files.c fg_clock.c fg_err.c fg_rewind.c fg_decimal.c)
target_include_directories(fg_sys PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_sys PUBLIC facegraph::sdk)
set_target_properties(fg_sys PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
