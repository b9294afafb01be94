# tests/fuzz: libFuzzer targets, built with clang-14 by custom commands (the
# main build's compiler and flags are untouched) and run for a bounded time
# by ctest through run_fuzz.sh.  Only when clang-14 and its libFuzzer
# runtime (libclang-rt-14-dev) are present.
#
#   fuzz.graph_loader   the graph loader and validator (fuzz_graph.c)
#   readers_*.cmake     readers of outside data, one file per area, each
#                       adding its targets with fg_add_reader_fuzzer()
#                       (a fuzz target: tests/fuzz/fuzz_<name>.c defining
#                       LLVMFuzzerTestOneInput; seeds: tests/fuzz/seeds/<name>/
#                       and the inputs that once failed,
#                       tests/fuzz/regressions/<name>/, both named in SEEDS)
#
# A fuzz test that cannot be built here is still a test: it reports the
# reason and ctest counts it skipped (exit 77).
function(fg_fuzz_skipped name reason)
  message(STATUS "tests/fuzz: ${reason}")
  add_test(NAME ${name} COMMAND sh -c "echo \"$0\"; exit 77" "${reason}")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "no_sanitize;fuzz")
endfunction()
find_program(FG_CLANG14 NAMES clang-14)
if(NOT FG_CLANG14)
  fg_fuzz_skipped(fuzz.skipped "clang-14 not found: no fuzz.* test is built (scripts/install-deps.sh installs it)")
  return()
endif()
# clang-14 without libclang-rt-14-dev cannot link -fsanitize=fuzzer: probe
# once, so a machine without the runtime skips the targets instead of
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
  fg_fuzz_skipped(fuzz.skipped "${FG_CLANG14} cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?): "
                                "no fuzz.* test is built (scripts/install-deps.sh installs it)")
  return()
endif()
find_package(cJSON CONFIG REQUIRED)

# FG_FUZZ_SECONDS: how long each fuzz.* test fuzzes.  The targets are
# sanitized already, so the ASan build of the suite skips them
# (no_sanitize); each test's TIMEOUT leaves 45 s more for running the seeds
# on a slow, shared machine (run_fuzz.sh caps the whole run below that).
set(FG_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz.* test fuzzes")
math(EXPR fg_fuzz_timeout "${FG_FUZZ_SECONDS} + 45")
set(fg_fuzz_runner ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
set(fg_fuzz_cflags -std=c11 -O1 -g -fno-omit-frame-pointer
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
# The readers' objects: instrumented for libFuzzer, linked with its main.
set(fg_fuzz_compile_flags -O1 -g -fno-omit-frame-pointer
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
set(fg_fuzz_link_flags -fsanitize=fuzzer,address,undefined)
find_program(FG_CLANGXX14 NAMES clang++-14)

# fg_add_reader_fuzzer(NAME name SOURCES file.c|file.cc...
#                      [INCLUDES dir...] [DEFINES NAME=VALUE...] [FLAGS flag...]
#                      [LIBS -lfoo...] [SEEDS dir...] [DICT file] [MAX_LEN bytes])
# Builds fuzz_<name> from SOURCES (the fuzz target first, then the reader's
# own files; relative paths, here and in INCLUDES, SEEDS and DICT, are from
# the repository root) with clang-14 / clang++-14 (.c as C11, .cc/.cpp as
# C++17, each to its own object), libFuzzer, ASan and UBSan, and adds the
# ctest `fuzz.<name>`: run_fuzz.sh fuzzes it for FG_FUZZ_SECONDS from the
# files in SEEDS (committed seeds under tests/fuzz/seeds/<name>/, the
# inputs that once failed under tests/fuzz/regressions/<name>/; a SEEDS
# folder that is missing stops the configure step) and fails on any crash,
# leak, timeout or out-of-memory.  The SDK headers are always on the include path; the
# headers of every INCLUDES dir rebuild the target.
function(fg_add_reader_fuzzer)
  cmake_parse_arguments(F "" "NAME;DICT;MAX_LEN" "SOURCES;INCLUDES;DEFINES;FLAGS;LIBS;SEEDS" ${ARGN})
  if(NOT F_NAME OR NOT F_SOURCES)
    message(FATAL_ERROR "fg_add_reader_fuzzer: NAME and SOURCES are required")
  endif()
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${F_NAME})
  set(obj_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${F_NAME}.objs)
  set(flags -I${PROJECT_SOURCE_DIR}/sdk/include ${F_FLAGS})
  set(headers ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h)
  foreach(dir ${F_INCLUDES})
    if(NOT IS_ABSOLUTE ${dir})
      set(dir ${PROJECT_SOURCE_DIR}/${dir})
    endif()
    list(APPEND flags -I${dir})
    file(GLOB dir_headers ${dir}/*.h ${dir}/*.hpp)
    list(APPEND headers ${dir_headers})
  endforeach()
  foreach(d ${F_DEFINES})
    list(APPEND flags -D${d})
  endforeach()
  set(objs "")
  set(linker ${FG_CLANG14})
  set(i 0)
  foreach(src ${F_SOURCES})
    if(NOT IS_ABSOLUTE ${src})
      set(src ${PROJECT_SOURCE_DIR}/${src})
    endif()
    get_filename_component(base ${src} NAME)
    set(obj ${obj_dir}/${i}-${base}.o)
    if(src MATCHES "\\.(cc|cpp|cxx)$")
      if(NOT FG_CLANGXX14)
        fg_fuzz_skipped(fuzz.${F_NAME} "clang++-14 not found: fuzz.${F_NAME} is not built")
        return()
      endif()
      set(compiler ${FG_CLANGXX14} -std=c++17)
      set(linker ${FG_CLANGXX14})
    else()
      set(compiler ${FG_CLANG14} -std=c11)
    endif()
    add_custom_command(OUTPUT ${obj}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${obj_dir}
      COMMAND ${compiler} ${fg_fuzz_compile_flags} ${flags} -c ${src} -o ${obj}
      DEPENDS ${src} ${headers}
      COMMENT "fuzz_${F_NAME}: compiling ${base} (clang-14, ASan + UBSan)" VERBATIM)
    list(APPEND objs ${obj})
    math(EXPR i "${i} + 1")
  endforeach()
  add_custom_command(OUTPUT ${bin}
    COMMAND ${linker} ${fg_fuzz_link_flags} ${objs} ${F_LIBS} -o ${bin}
    DEPENDS ${objs}
    COMMENT "Linking fuzz_${F_NAME} (libFuzzer + ASan + UBSan)" VERBATIM)
  add_custom_target(fg_fuzz_${F_NAME} ALL DEPENDS ${bin})

  set(args ${F_NAME} ${bin} ${CMAKE_CURRENT_BINARY_DIR}/run_${F_NAME} ${FG_FUZZ_SECONDS})
  foreach(dir ${F_SEEDS})
    if(NOT IS_ABSOLUTE ${dir})
      set(dir ${PROJECT_SOURCE_DIR}/${dir})
    endif()
    if(NOT IS_DIRECTORY ${dir})
      message(FATAL_ERROR "fuzz.${F_NAME}: no seed folder ${dir}")
    endif()
    list(APPEND args --seeds ${dir})
    set_property(GLOBAL APPEND PROPERTY FG_FUZZ_SEED_DIRS ${dir})
  endforeach()
  if(F_DICT)
    if(NOT IS_ABSOLUTE ${F_DICT})
      set(F_DICT ${PROJECT_SOURCE_DIR}/${F_DICT})
    endif()
    list(APPEND args --dict ${F_DICT})
  endif()
  if(F_MAX_LEN)
    list(APPEND args --max-len ${F_MAX_LEN})
  endif()
  add_test(NAME fuzz.${F_NAME} COMMAND ${fg_fuzz_runner} ${args})
  set_tests_properties(fuzz.${F_NAME} PROPERTIES LABELS "no_sanitize;fuzz" TIMEOUT ${fg_fuzz_timeout})
endfunction()

# ---- the graph loader: the framework library, with fake node types ----
file(GLOB fg_fuzz_fw_sources ${PROJECT_SOURCE_DIR}/framework/src/*.c)
list(FILTER fg_fuzz_fw_sources EXCLUDE REGEX "/batch_[a-z]+\\.c$") # batch: its own library (libgcrypt)
file(GLOB fg_fuzz_sys_sources ${PROJECT_SOURCE_DIR}/lib/sys/*.c) # linked by the framework
list(APPEND fg_fuzz_fw_sources ${fg_fuzz_sys_sources})
file(GLOB fg_fuzz_fw_headers ${PROJECT_SOURCE_DIR}/framework/include/*.h ${PROJECT_SOURCE_DIR}/lib/sys/*.h)
list(APPEND fg_fuzz_fw_sources ${PROJECT_SOURCE_DIR}/lib/curve/fg_curve.c) # the host's curve_eval
set(fg_fuzz_dir ${CMAKE_CURRENT_BINARY_DIR})
set(fg_fuzz_plugin ${fg_fuzz_dir}/fuzz_nodes.so)
set(fg_fuzz_bin ${fg_fuzz_dir}/fuzz_graph)
get_target_property(fg_cjson_inc cjson INTERFACE_INCLUDE_DIRECTORIES)
set(fg_fuzz_inc -I${PROJECT_SOURCE_DIR}/framework/include -I${PROJECT_SOURCE_DIR}/lib/sys -I${PROJECT_SOURCE_DIR}/sdk/include
    -I${PROJECT_SOURCE_DIR}/lib/curve)
foreach(dir ${fg_cjson_inc})
  list(APPEND fg_fuzz_inc -I${dir})
endforeach()

add_custom_command(OUTPUT ${fg_fuzz_plugin}
  COMMAND ${FG_CLANG14} -std=c11 -Wall -Wextra -O1 -g -fPIC -shared -fvisibility=hidden
          -I${PROJECT_SOURCE_DIR}/sdk/include ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_nodes.c -o ${fg_fuzz_plugin}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_nodes.c ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h
  COMMENT "Building fuzz_nodes.so (clang-14)" VERBATIM)
add_custom_command(OUTPUT ${fg_fuzz_bin}
  COMMAND ${FG_CLANG14} ${fg_fuzz_cflags}
          ${fg_fuzz_inc} "-DFG_INSTALL_PLUGIN_DIR=\"/nonexistent\"" "-DFG_VERSION=\"fuzz\""
          "-DFG_FUZZ_PLUGIN_DEFAULT=\"${fg_fuzz_plugin}\""
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph.c ${fg_fuzz_fw_sources}
          -lcjson -lz -ldl -lm -o ${fg_fuzz_bin}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph.c ${fg_fuzz_fw_sources} ${fg_fuzz_fw_headers}
          ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h
  COMMENT "Building the graph fuzzer (clang-14, libFuzzer + ASan + UBSan)" VERBATIM)
add_custom_target(fg_fuzz_graph ALL DEPENDS ${fg_fuzz_bin} ${fg_fuzz_plugin})

# Seeds: every graph file of the repo, good and bad on purpose (the graph
# regressions are .json files under tests/fuzz/regressions/).
add_test(NAME fuzz.graph_loader
  COMMAND ${fg_fuzz_runner} graph_loader ${fg_fuzz_bin} ${fg_fuzz_dir}/run ${FG_FUZZ_SECONDS}
          --glob "*.json" --seeds ${PROJECT_SOURCE_DIR}/graphs --seeds ${PROJECT_SOURCE_DIR}/tests
          --dict ${CMAKE_CURRENT_SOURCE_DIR}/graph.dict --max-len 65536 --env FG_FUZZ_PLUGIN=${fg_fuzz_plugin})
set_tests_properties(fuzz.graph_loader PROPERTIES LABELS "no_sanitize;fuzz" TIMEOUT ${fg_fuzz_timeout})

# ---- readers of outside data: one file per area ----
include(${CMAKE_CURRENT_SOURCE_DIR}/readers_capture.cmake) # C3D, CSV marker tracks
include(${CMAKE_CURRENT_SOURCE_DIR}/readers_speech.cmake)  # WAV, TextGrid, cues, glTF + binding
include(${CMAKE_CURRENT_SOURCE_DIR}/readers_db.cmake)      # the SQLite database

# Every folder of inputs that once failed seeds its fuzzer: one no fuzzer
# names would be silently unused.
get_property(fg_fuzz_seed_dirs GLOBAL PROPERTY FG_FUZZ_SEED_DIRS)
file(GLOB fg_fuzz_regressions LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/regressions/*)
foreach(dir ${fg_fuzz_regressions})
  if(IS_DIRECTORY ${dir} AND NOT dir IN_LIST fg_fuzz_seed_dirs)
    message(FATAL_ERROR "tests/fuzz: ${dir} seeds no fuzzer (name it in its fuzzer's SEEDS)")
  endif()
endforeach()
