# Readers of a recorded line (plugins/speech, lib/speech) and of a glTF
# head (lib/gltf, lib/face): the audio (WAV and whatever
# libsndfile reads), the alignments (TextGrid, JSON phonemes and Rhubarb
# cues, TSV cues), the glTF file and the binding JSON.  Seeds:
# tests/fuzz/seeds/<name>/ (remade by seeds/make_reader_seeds.py) and the
# speech tests' alignment files.
set(fg_align_sources lib/speech/fg_align.c lib/speech/fg_utterance.c lib/speech/fg_ipa.c
    lib/numerics/fg_intervals.c)
set(fg_align_includes plugins/speech lib/speech lib/numerics)

fg_add_reader_fuzzer(NAME wav
  SOURCES tests/fuzz/fuzz_wav.c plugins/speech/fg_recorded.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  LIBS -lsndfile -lcjson -lm
  SEEDS tests/fuzz/seeds/wav tests/fuzz/regressions/wav
  MAX_LEN 16384)
fg_add_reader_fuzzer(NAME textgrid
  SOURCES tests/fuzz/fuzz_align.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  DEFINES FG_FUZZ_FORMAT=FG_ALIGN_TEXTGRID FG_FUZZ_FORMAT2=FG_ALIGN_TEXTGRID
  LIBS -lcjson -lm
  SEEDS tests/speech/data tests/fuzz/seeds/textgrid tests/fuzz/regressions/textgrid
  DICT tests/fuzz/textgrid.dict
  MAX_LEN 8192)
fg_add_reader_fuzzer(NAME align_json
  SOURCES tests/fuzz/fuzz_align.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  DEFINES FG_FUZZ_FORMAT=FG_ALIGN_JSON FG_FUZZ_FORMAT2=FG_ALIGN_RHUBARB_JSON
  LIBS -lcjson -lm
  SEEDS tests/speech/data
  MAX_LEN 8192)
fg_add_reader_fuzzer(NAME cues_tsv
  SOURCES tests/fuzz/fuzz_align.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  DEFINES FG_FUZZ_FORMAT=FG_ALIGN_RHUBARB_TSV FG_FUZZ_FORMAT2=FG_ALIGN_RHUBARB_TSV
  LIBS -lcjson -lm
  SEEDS tests/speech/data
  MAX_LEN 4096)
fg_add_reader_fuzzer(NAME binding
  SOURCES tests/fuzz/fuzz_bind.c lib/face/fg_bind.c lib/face/fg_capture_layout.c lib/face/fg_facecoords.c
          lib/numerics/fg_linalg.c lib/numerics/fg_lapack.c lib/numerics/fg_intervals.c
  INCLUDES lib/face lib/numerics
  DEFINES FG_OPENBLAS_SONAME="libopenblas.so.0" FG_LAPACKE_SONAME="liblapacke.so.3"
  LIBS -lcjson -ldl -lm
  SEEDS tests/fuzz/seeds/binding graphs/mediapipe tests/fuzz/regressions/binding
  MAX_LEN 32768)

# The glTF reader is C++ (tinygltf): the harness compiles it with clang++-14.
fg_add_reader_fuzzer(NAME gltf
  SOURCES tests/fuzz/fuzz_gltf.c lib/gltf/fg_gltf.cc plugins/blendshape/fg_rig_glb.c lib/sys/fg_files.c lib/sys/fg_err.c
  INCLUDES lib/gltf plugins/blendshape lib/sys
  LIBS -ltinygltf -lcjson
  SEEDS tests/fuzz/seeds/gltf tests/fuzz/regressions/gltf
  DICT tests/fuzz/gltf.dict
  MAX_LEN 16384)

# The transcript of fg.speech.align/1: the file, then its words.
fg_add_reader_fuzzer(NAME transcript
  SOURCES tests/fuzz/fuzz_transcript.c plugins/speech/fg_transcript.c
  INCLUDES ${fg_align_includes}
  SEEDS tests/fuzz/seeds/transcript
  MAX_LEN 20000)
