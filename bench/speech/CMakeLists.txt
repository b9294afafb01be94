# bench/speech: text -> phonemes + audio + α track vs the espeak-ng CLI alone.
# Run: build/bin/bench_speech [--runs N] [--runner build/bin/facegraph]   (a 10 s English line)
add_executable(bench_speech bench_speech.c)
target_link_libraries(bench_speech PRIVATE fg_speech_core fg_face m)
# Works at all (one run of a short line); no time threshold.
add_test(NAME bench.speech.smoke COMMAND bench_speech --runs 1 --short --runner $<TARGET_FILE:facegraph>)
set_tests_properties(bench.speech.smoke PROPERTIES LABELS no_sanitize TIMEOUT 60)
add_dependencies(bench_speech facegraph fg_speech)

# bench/speech: a recorded line into phonemes (with and without its
# transcript) vs pocketsphinx_continuous; with --runner the whole line to
# glTF + WAV + cues.  Run: build/bin/bench_align --runs 5 --runner ""
add_executable(bench_align bench_align.c)
pkg_check_modules(FG_BENCH_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_get_variable(FG_BENCH_SPHINX_MODEL_DIR pocketsphinx modeldir)
target_link_libraries(bench_align PRIVATE fg_speech_align fg_speech_core fg_face PkgConfig::FG_BENCH_SNDFILE m)
target_compile_definitions(bench_align PRIVATE FG_SPHINX_MODEL_DIR="${FG_BENCH_SPHINX_MODEL_DIR}")
add_test(NAME bench.align.smoke COMMAND bench_align --runs 1 --short --runner $<TARGET_FILE:facegraph>)
set_tests_properties(bench.align.smoke PROPERTIES LABELS no_sanitize TIMEOUT 60)
add_dependencies(bench_align facegraph fg_align)
