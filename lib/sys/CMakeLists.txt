# fg_sys: files written whole (temporary file, then rename) with the
# temporary names every writer shares, the clocks, the error message
# helper, the memory rewind (fg_rewind.h), printf's number formats
# without printf (fg_decimal.h) and XXH3 with AVX2 where the CPU has it
# (fg_xxh3.h).  Static, PIC: linked
# by the framework, the plugins that write files or time work, the editor
# and the tools.
add_library(fg_sys STATIC fg_files.c fg_clock.c fg_err.c fg_rewind.c fg_decimal.c fg_xxh3.c)
target_include_directories(fg_sys PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_sys PUBLIC facegraph::sdk)
set_target_properties(fg_sys PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

# XXH3's AVX2 build, called only where the CPU has AVX2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(fg_sys PRIVATE fg_xxh3_avx2.c)
  set_source_files_properties(fg_xxh3_avx2.c PROPERTIES COMPILE_OPTIONS -mavx2)
  set_source_files_properties(fg_xxh3.c PROPERTIES COMPILE_DEFINITIONS FG_XXH3_AVX2)
endif()
