# The expression database reader (plugins/expression: fg_edb.c and the
# sampler it feeds): fuzz_db.c on whole SQLite files.  Seed:
# tests/fuzz/seeds/db/tiny.db, a complete built database of 512-byte pages
# (remade by `make_db_seed FILE`, built with the expression tests).
set(fg_fuzz_db_sources tests/fuzz/fuzz_db.c plugins/expression/fg_edb.c plugins/expression/fg_sampler.c
    plugins/expression/fg_eutil.c)
fg_add_reader_fuzzer(NAME db
  SOURCES ${fg_fuzz_db_sources}
  INCLUDES plugins/expression
  LIBS -lsqlite3 -lm
  SEEDS tests/fuzz/seeds/db tests/fuzz/regressions/db
  MAX_LEN 65536)
