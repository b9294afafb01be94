# bench/speech: text -> phonemes + audio + α track vs the espeak-ng CLI alone.
# Run: build/bin/bench_speech [--runs N] [--runner build/bin/facegraph]   (a 10 s English line)
add_executable(bench_speech bench_speech.c)
target_link_libraries(bench_speech PRIVATE fg_speech_core fg_common m)
# Works at all (one run of a short line); no time threshold.
add_test(NAME bench.speech.smoke COMMAND bench_speech --runs 1 --short --runner $<TARGET_FILE:facegraph>)
set_tests_properties(bench.speech.smoke PROPERTIES LABELS no_sanitize TIMEOUT 60)
add_dependencies(bench_speech facegraph fg_speech)
