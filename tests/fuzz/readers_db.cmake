# The expression database reader (plugins/expression: fg_edb.c and the
# sampler it feeds): fuzz_db.c on whole SQLite files.  Seed:
# tests/fuzz/seeds/db/tiny.db, a complete built database of 512-byte pages
# (remade by `make_db_seed FILE`, built with the expression tests).
set(fg_fuzz_db_sources tests/fuzz/fuzz_db.c plugins/expression/fg_edb.c plugins/expression/fg_sampler.c
    plugins/expression/fg_eutil.c)
if(COMMAND fg_add_reader_fuzzer)
  fg_add_reader_fuzzer(NAME db
    SOURCES ${fg_fuzz_db_sources}
    INCLUDES plugins/expression
    LIBS -lsqlite3 -lm
    SEEDS tests/fuzz/seeds/db
    MAX_LEN 65536)
  return()
endif()
# Without the shared reader harness: the same build, and libFuzzer run
# directly for a bounded time on a fresh corpus seeded with the seed dir.
set(fg_fuzz_db_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_db)
set(fg_fuzz_db_abs "")
foreach(s ${fg_fuzz_db_sources})
  list(APPEND fg_fuzz_db_abs ${PROJECT_SOURCE_DIR}/${s})
endforeach()
file(GLOB fg_fuzz_db_headers ${PROJECT_SOURCE_DIR}/plugins/expression/*.h)
add_custom_command(OUTPUT ${fg_fuzz_db_bin}
  COMMAND ${FG_CLANG14} -std=c11 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR}/sdk/include
          -I${PROJECT_SOURCE_DIR}/plugins/expression ${fg_fuzz_db_abs} -lsqlite3 -lm -o ${fg_fuzz_db_bin}
  DEPENDS ${fg_fuzz_db_abs} ${fg_fuzz_db_headers} ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/plugin.h
  COMMENT "Building fuzz_db (clang-14, libFuzzer + ASan + UBSan)" VERBATIM)
add_custom_target(fg_fuzz_db ALL DEPENDS ${fg_fuzz_db_bin})
set(FG_FUZZ_DB_SECONDS 20 CACHE STRING "Seconds the fuzz.db test fuzzes")
add_test(NAME fuzz.db
  COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" -max_total_time=$2 -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix=\"$1/\" \"$1\" \"$3\""
          ${fg_fuzz_db_bin} ${CMAKE_CURRENT_BINARY_DIR}/run_db ${FG_FUZZ_DB_SECONDS} ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/db)
math(EXPR fg_fuzz_db_timeout "${FG_FUZZ_DB_SECONDS} + 45")
set_tests_properties(fuzz.db PROPERTIES LABELS "no_sanitize;fuzz" TIMEOUT ${fg_fuzz_db_timeout}
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
