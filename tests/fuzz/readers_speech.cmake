# Readers of a recorded line (plugins/speech) and of a glTF head
# (plugins/common, plugins/gltf_head): the audio (WAV and whatever
# libsndfile reads), the alignments (TextGrid, JSON phonemes and Rhubarb
# cues, TSV cues), the glTF file and the binding JSON.  Seeds:
# tests/fuzz/seeds/<name>/ (remade by seeds/make_reader_seeds.py) and the
# speech tests' alignment files.
set(fg_align_sources plugins/speech/fg_align.c plugins/speech/fg_utterance.c plugins/common/fg_ipa.c
    plugins/common/fg_intervals.c)
set(fg_align_includes plugins/speech plugins/common)

fg_add_reader_fuzzer(NAME wav
  SOURCES tests/fuzz/fuzz_wav.c plugins/speech/fg_recorded.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  LIBS -lsndfile -lcjson -lm
  SEEDS tests/fuzz/seeds/wav
  MAX_LEN 16384)
fg_add_reader_fuzzer(NAME textgrid
  SOURCES tests/fuzz/fuzz_align.c ${fg_align_sources}
  INCLUDES ${fg_align_includes}
  DEFINES FG_FUZZ_FORMAT=FG_ALIGN_TEXTGRID FG_FUZZ_FORMAT2=FG_ALIGN_TEXTGRID
  LIBS -lcjson -lm
  SEEDS tests/speech/data tests/fuzz/seeds/textgrid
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
  SOURCES tests/fuzz/fuzz_bind.c plugins/common/fg_bind.c plugins/common/fg_capture_layout.c
          plugins/common/fg_facecoords.c plugins/common/fg_linalg.c plugins/common/fg_intervals.c
  INCLUDES plugins/common
  LIBS -lcjson -llapacke -lopenblas -lm
  SEEDS tests/fuzz/seeds/binding graphs/mediapipe
  MAX_LEN 32768)

# The glTF reader is C++ (tinygltf): built here rather than by
# fg_add_reader_fuzzer, whose flags are C's; run the same way.
find_program(FG_CLANGXX14 NAMES clang++-14)
if(FG_CLANGXX14)
  set(gltf_dir ${CMAKE_CURRENT_BINARY_DIR}/gltf_objs)
  file(MAKE_DIRECTORY ${gltf_dir})
  set(gltf_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_gltf)
  set(gltf_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
  set(gltf_inc -I${PROJECT_SOURCE_DIR}/sdk/include -I${PROJECT_SOURCE_DIR}/plugins/common)
  add_custom_command(OUTPUT ${gltf_bin}
    COMMAND ${FG_CLANGXX14} -std=c++17 ${gltf_san} -fsanitize=fuzzer-no-link ${gltf_inc}
            -c ${PROJECT_SOURCE_DIR}/plugins/common/fg_gltf.cc -o ${gltf_dir}/fg_gltf.o
    COMMAND ${FG_CLANG14} -std=c11 ${gltf_san} -fsanitize=fuzzer-no-link ${gltf_inc}
            -c ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_gltf.c -o ${gltf_dir}/fuzz_gltf.o
    COMMAND ${FG_CLANGXX14} ${gltf_san} -fsanitize=fuzzer ${gltf_dir}/fuzz_gltf.o ${gltf_dir}/fg_gltf.o
            -ltinygltf -lcjson -o ${gltf_bin}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_gltf.c ${PROJECT_SOURCE_DIR}/plugins/common/fg_gltf.cc
            ${PROJECT_SOURCE_DIR}/plugins/common/fg_gltf.h ${PROJECT_SOURCE_DIR}/sdk/include/facegraph/fg_file.h
    COMMENT "Building fuzz_gltf (clang++-14, libFuzzer + ASan + UBSan)" VERBATIM)
  add_custom_target(fg_fuzz_gltf ALL DEPENDS ${gltf_bin})
  set(gltf_args --seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/gltf --dict ${CMAKE_CURRENT_SOURCE_DIR}/gltf.dict
      --max-len 16384)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/gltf)
    list(APPEND gltf_args --seeds ${CMAKE_CURRENT_SOURCE_DIR}/regressions/gltf)
  endif()
  add_test(NAME fuzz.gltf
    COMMAND ${fg_fuzz_runner} gltf ${gltf_bin} ${CMAKE_CURRENT_BINARY_DIR}/run_gltf ${FG_FUZZ_SECONDS} ${gltf_args})
  set_tests_properties(fuzz.gltf PROPERTIES LABELS "no_sanitize;fuzz" TIMEOUT ${fg_fuzz_timeout})
else()
  message(STATUS "tests/fuzz: clang++-14 not found: fuzz.gltf skipped")
endif()
