# Speech tests: the core library directly (exact numbers, every knot rule and
# error), then the nodes end to end through graph files with the runner.
set(SPEECH_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${SPEECH_WORK})
pkg_check_modules(FG_TEST_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
find_package(Threads REQUIRED)

add_executable(test_speech_visemes test_visemes.c)
target_link_libraries(test_speech_visemes PRIVATE fg_test_support fg_speech_lib fg_face)
foreach(t ipa model knots spline)
  add_test(NAME speech.${t} COMMAND test_speech_visemes ${t})
endforeach()

add_executable(test_speech_sources test_sources.c)
target_include_directories(test_speech_sources PRIVATE ${FG_ESPEAK_INCLUDE_DIRS})
target_link_libraries(test_speech_sources PRIVATE fg_test_support fg_speech_flite fg_speech_recorded fg_speech_core fg_face fg_sys
  PkgConfig::FG_TEST_SNDFILE Threads::Threads)
foreach(t espeak_determinism espeak_begin espeak_begin_no_library espeak_long_line espeak_concurrent_forks espeak_coverage espeak_errors espeak_voices espeak_voice_cache_key espeak_voice_outside espeak_voice_store espeak_second_language espeak_voice_file flite flite_retime
          recorded_roundtrip recorded_fixtures recorded_reread recorded_errors mouth_opening lipsync)
  add_test(NAME speech.${t} COMMAND test_speech_sources ${t} ${CMAKE_CURRENT_SOURCE_DIR}/data ${SPEECH_WORK})
endforeach()

set(fg_speech_tests speech.ipa speech.model speech.knots speech.spline speech.espeak_determinism
    speech.espeak_begin speech.espeak_begin_no_library
    speech.espeak_long_line speech.espeak_concurrent_forks
    speech.espeak_coverage speech.espeak_errors speech.espeak_voices speech.espeak_voice_cache_key speech.espeak_voice_outside speech.espeak_voice_store speech.espeak_second_language speech.espeak_voice_file speech.flite speech.flite_retime
    speech.recorded_roundtrip speech.recorded_fixtures speech.recorded_reread speech.recorded_errors speech.mouth_opening
    speech.lipsync)

# End to end with the runner (graphs/speech/*.json, fg.probe), once it exists.
if(TARGET facegraph)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME speech.graphs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_graphs.py
                   ${FG_RUNNER} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/data ${SPEECH_WORK}/graphs)
  list(APPEND fg_speech_tests speech.graphs)
endif()
set_tests_properties(${fg_speech_tests} PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")

# The espeak-ng fork server: outputs, copy-on-write, deadlines, threads,
# processes killed or forked, descriptors, line servers.
add_executable(test_speech_espeak_server test_espeak_server.c)
target_include_directories(test_speech_espeak_server PRIVATE ${FG_ESPEAK_INCLUDE_DIRS})
target_link_libraries(test_speech_espeak_server PRIVATE fg_test_support fg_speech_lib fg_sys Threads::Threads)
foreach(t same no_copy_on_write overrun crash threads host_killed forked_host server_dies server_stuck
        no_descriptors line_server line_server_busy line_server_thread)
  add_test(NAME speech.espeak_server_${t} COMMAND test_speech_espeak_server ${t})
  set_tests_properties(speech.espeak_server_${t} PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endforeach()

# libespeak-ng loaded with the stand-in libpcaudio: the same samples and
# events as with the real one, and no audio library mapped; a synthesis
# started ahead in its own program: the same output as in a fork, and no
# copy-on-write of the process.
add_executable(test_speech_espeak_lib test_espeak_lib.c)
target_include_directories(test_speech_espeak_lib PRIVATE ${FG_ESPEAK_INCLUDE_DIRS})
target_link_libraries(test_speech_espeak_lib PRIVATE fg_test_support fg_speech_lib ${CMAKE_DL_LIBS})
foreach(t stand_in real_one_loaded)
  add_test(NAME speech.espeak_lib_${t} COMMAND test_speech_espeak_lib ${t})
  set_tests_properties(speech.espeak_lib_${t} PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endforeach()
add_test(NAME speech.espeak_lib_own_program COMMAND test_speech_espeak_lib own_program $<TARGET_FILE:fg_espeak_child>)
set_tests_properties(speech.espeak_lib_own_program PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")

# The recorded line's readers against hostile files (timing, NaN and rate
# checks, FIFOs).
add_executable(test_speech_readers test_readers.c)
target_link_libraries(test_speech_readers PRIVATE fg_test_support fg_speech_recorded fg_speech_core fg_face PkgConfig::FG_TEST_SNDFILE m)
foreach(t wav fifo textgrid_big textgrid_count negative_times alignment_end)
  add_test(NAME speech.readers_${t} COMMAND test_speech_readers ${t} ${SPEECH_WORK})
  set_tests_properties(speech.readers_${t} PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endforeach()

# Alignment of recordings to their transcript, and phone recognition.
add_executable(test_speech_align test_align.c)
target_link_libraries(test_speech_align PRIVATE fg_test_support fg_speech_align fg_speech_flite fg_speech_recorded fg_speech_core
  fg_face PkgConfig::FG_TEST_SNDFILE m)
if(TARGET facegraph)
  add_test(NAME speech.align_graphs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_align_graphs.py
                   ${FG_RUNNER} ${PROJECT_SOURCE_DIR} ${SPEECH_WORK}/align_graphs)
  set_tests_properties(speech.align_graphs PROPERTIES TIMEOUT 120
    ENVIRONMENT "ASAN_OPTIONS=fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()
foreach(t english dtw recordings recordings_joined recordings_joined_noisy dtw_recordings errors long_line long_line_split long_line_one_wrong yardstick
        alone_held_out resample)
  # A folder each: the cases write the same file names (line.wav, part.wav).
  file(MAKE_DIRECTORY ${SPEECH_WORK}/align_${t})
  add_test(NAME speech.align_${t} COMMAND test_speech_align ${t} ${SPEECH_WORK}/align_${t})
  set_tests_properties(speech.align_${t} PROPERTIES TIMEOUT 120 ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endforeach()
# A 27 s line aligned whole: 75-82 s under ASan on a quiet 2-core machine.
set_tests_properties(speech.align_long_line speech.align_long_line_one_wrong PROPERTIES TIMEOUT 300)

# The synthesis program started before the graph is read: taken by the
# speech node, the same WAV, stopped when the node is cached.
add_test(NAME speech.espeak_ready_child
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_ready_child.sh ${FG_RUNNER} $<TARGET_FILE:fg_espeak_child>
                 ${CMAKE_CURRENT_SOURCE_DIR}/graphs ${SPEECH_WORK}/ready_child)
set_tests_properties(speech.espeak_ready_child PROPERTIES TIMEOUT 120)
