# tests/fuzz: a libFuzzer target over the graph loader and validator, built
# with clang-14 by custom commands (the main build's compiler and flags are
# untouched) and run for a bounded time by ctest.  Only when clang-14 and
# its libFuzzer runtime (libclang-rt-14-dev) are present.
find_program(FG_CLANG14 NAMES clang-14)
if(NOT FG_CLANG14)
  message(STATUS "tests/fuzz: clang-14 not found: fuzz.graph_loader skipped (scripts/install-deps.sh installs it)")
  return()
endif()
# clang-14 without libclang-rt-14-dev cannot link -fsanitize=fuzzer: probe
# once, so a machine without the runtime skips the target instead of
# failing the build.
if(NOT DEFINED FG_CLANG14_LIBFUZZER)
  set(probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(MAKE_DIRECTORY ${probe_dir})
  file(WRITE ${probe_dir}/probe.c
    "#include <stddef.h>\n#include <stdint.h>\n"
    "int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
  execute_process(COMMAND ${FG_CLANG14} -fsanitize=fuzzer,address,undefined ${probe_dir}/probe.c -o ${probe_dir}/probe
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(FG_CLANG14_LIBFUZZER ON CACHE INTERNAL "clang-14 links libFuzzer + ASan + UBSan")
  else()
    set(FG_CLANG14_LIBFUZZER OFF CACHE INTERNAL "clang-14 links libFuzzer + ASan + UBSan")
  endif()
endif()
if(NOT FG_CLANG14_LIBFUZZER)
  message(STATUS "tests/fuzz: ${FG_CLANG14} cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?): "
                 "fuzz.graph_loader skipped (scripts/install-deps.sh installs it)")
  return()
endif()
find_package(cJSON CONFIG REQUIRED)

# The framework minus the CLI: the loader, validator, registry and host.
file(GLOB fg_fuzz_fw_sources ${PROJECT_SOURCE_DIR}/framework/src/*.c)
list(FILTER fg_fuzz_fw_sources EXCLUDE REGEX "/(main|cli)\\.c$")
file(GLOB fg_fuzz_fw_headers ${PROJECT_SOURCE_DIR}/framework/include/*.h)
set(fg_fuzz_dir ${CMAKE_CURRENT_BINARY_DIR})
set(fg_fuzz_plugin ${fg_fuzz_dir}/fuzz_nodes.so)
set(fg_fuzz_bin ${fg_fuzz_dir}/fuzz_graph)
get_target_property(fg_cjson_inc cjson INTERFACE_INCLUDE_DIRECTORIES)
set(fg_fuzz_inc -I${PROJECT_SOURCE_DIR}/framework/include -I${PROJECT_SOURCE_DIR}/sdk/include)
foreach(dir ${fg_cjson_inc})
  list(APPEND fg_fuzz_inc -I${dir})
endforeach()

add_custom_command(OUTPUT ${fg_fuzz_plugin}
  COMMAND ${FG_CLANG14} -std=c11 -Wall -Wextra -O1 -g -fPIC -shared -fvisibility=hidden
          -I${PROJECT_SOURCE_DIR}/sdk/include ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_nodes.c -o ${fg_fuzz_plugin}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_nodes.c ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h
  COMMENT "Building fuzz_nodes.so (clang-14)" VERBATIM)
add_custom_command(OUTPUT ${fg_fuzz_bin}
  COMMAND ${FG_CLANG14} -std=c11 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          ${fg_fuzz_inc} "-DFG_INSTALL_PLUGIN_DIR=\"/nonexistent\"" "-DFG_VERSION=\"fuzz\""
          "-DFG_FUZZ_PLUGIN_DEFAULT=\"${fg_fuzz_plugin}\""
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph.c ${fg_fuzz_fw_sources}
          -lcjson -lz -ldl -lm -o ${fg_fuzz_bin}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph.c ${fg_fuzz_fw_sources} ${fg_fuzz_fw_headers}
          ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h
  COMMENT "Building the graph fuzzer (clang-14, libFuzzer + ASan + UBSan)" VERBATIM)
add_custom_target(fg_fuzz_graph ALL DEPENDS ${fg_fuzz_bin} ${fg_fuzz_plugin})

# FG_FUZZ_SECONDS: how long ctest fuzzes (default 30 s).  The target is
# sanitized already, so the ASan build of the suite skips it (no_sanitize).
# The ctest TIMEOUT bounds the whole test (seeds + fuzzing + a slow, shared
# machine) to 60 s.
set(FG_FUZZ_SECONDS 30 CACHE STRING "Seconds the fuzz.graph_loader test fuzzes (keep <= 45: the test times out at 60 s)")
add_test(NAME fuzz.graph_loader
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fg_fuzz_bin} ${fg_fuzz_plugin} ${PROJECT_SOURCE_DIR}
          ${fg_fuzz_dir}/run ${FG_FUZZ_SECONDS})
set_tests_properties(fuzz.graph_loader PROPERTIES LABELS "no_sanitize;fuzz" TIMEOUT 60)
include(${CMAKE_CURRENT_SOURCE_DIR}/readers_db.cmake OPTIONAL)      # the SQLite database
