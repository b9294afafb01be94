# Capture readers of `facegraph db import` (plugins/expression): C3D files
# and CSV marker tracks.  Seeds: tests/fuzz/seeds/<name>/ (remade by
# seeds/make_capture_seeds.py).
fg_add_reader_fuzzer(NAME c3d
  SOURCES tests/fuzz/fuzz_c3d.c plugins/expression/fg_c3d.c plugins/expression/fg_tracks.c
          plugins/expression/fg_eutil.c
  INCLUDES plugins/expression
  LIBS -lm
  SEEDS tests/fuzz/seeds/c3d tests/fuzz/regressions/c3d
  MAX_LEN 16384)
fg_add_reader_fuzzer(NAME csv
  SOURCES tests/fuzz/fuzz_csv.c plugins/expression/fg_tracks.c plugins/expression/fg_c3d.c
          plugins/expression/fg_eutil.c
  INCLUDES plugins/expression
  LIBS -lm
  SEEDS tests/fuzz/seeds/csv tests/fuzz/regressions/csv
  DICT tests/fuzz/csv.dict
  MAX_LEN 8192)

# The intensity curve's JSON (an fg.intensity.curve param of a graph file).
fg_add_reader_fuzzer(NAME curve
  SOURCES tests/fuzz/fuzz_curve.c lib/curve/fg_curve.c
  INCLUDES lib/curve
  LIBS -lcjson -lm
  SEEDS tests/fuzz/seeds/curve tests/fuzz/regressions/curve
  DICT tests/fuzz/curve.dict
  MAX_LEN 4096)
