# The speech plugins: fg_speech (fg.tts.espeak, fg.viseme.spline), fg_flite
# (fg.tts.flite) and fg_recorded (fg.speech.recorded), one file per set of
# libraries, so that a graph loads only what it uses.  The logic lives in
# static, PIC libraries that the unit tests and the expression plugin's
# simulated capture session link too:
#   fg_speech_core      utterances, espeak-ng (dlopen()ed on first use: only
#                       its header here), alignment files, the prebuilt
#                       viseme model, what the source nodes share
#   fg_speech_flite     Flite and its voices
#   fg_speech_recorded  recorded audio (libsndfile)
#   fg_speech_align     alignment of a recording to its transcript, or phone
#                       recognition of the audio alone (PocketSphinx, DTW
#                       on sphinxbase's MFCCs, libsamplerate)
pkg_check_modules(FG_ESPEAK REQUIRED espeak-ng)
pkg_check_modules(FG_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FG_SPHINX REQUIRED pocketsphinx sphinxbase)
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which the package
# does not ship (its headers are under the multiarch include dir).
set(fg_sphinx_includes)
foreach(d ${FG_SPHINX_INCLUDE_DIRS})
  if(EXISTS ${d})
    list(APPEND fg_sphinx_includes ${d})
  endif()
endforeach()
pkg_check_modules(FG_SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
pkg_get_variable(FG_SPHINX_MODEL_DIR pocketsphinx modeldir)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_path(FG_FLITE_INCLUDE flite/flite.h REQUIRED)
set(fg_flite_libs flite_cmu_us_slt flite_cmu_us_kal flite_cmu_us_kal16 flite_cmu_us_rms
    flite_cmu_us_awb flite_usenglish flite_cmulex flite)

# The default viseme model is computed at build time by the same code
# (fg_viseme_model_default) and compiled in; it is regenerated whenever
# fg_common changes, since the generator links it.
add_executable(fg_gen_viseme_table gen_viseme_table.c)
target_link_libraries(fg_gen_viseme_table PRIVATE fg_common)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h
  COMMAND fg_gen_viseme_table ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h
  DEPENDS fg_gen_viseme_table
  COMMENT "Building the default viseme model table" VERBATIM)

add_library(fg_speech_core STATIC
  fg_utterance.c fg_espeak.c fg_espeak_lib.c fg_espeak_voices.c fg_align.c fg_viseme_prebuilt.c
  fg_speech_nodes.c ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h)
target_include_directories(fg_speech_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${FG_ESPEAK_INCLUDE_DIRS})
target_link_libraries(fg_speech_core PUBLIC fg_common facegraph::sdk
  PRIVATE fg_sys cjson Threads::Threads ${CMAKE_DL_LIBS} m)
set_target_properties(fg_speech_core PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

add_library(fg_speech_flite STATIC fg_flite.c)
target_include_directories(fg_speech_flite PRIVATE ${FG_FLITE_INCLUDE})
target_link_libraries(fg_speech_flite PUBLIC fg_speech_core PRIVATE ${fg_flite_libs} Threads::Threads m)
set_target_properties(fg_speech_flite PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

add_library(fg_speech_recorded STATIC fg_recorded.c)
target_link_libraries(fg_speech_recorded PUBLIC fg_speech_core PRIVATE PkgConfig::FG_SNDFILE)
set_target_properties(fg_speech_recorded PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

add_library(fg_speech_align STATIC fg_aligner.c fg_sphinx.c fg_dtw.c fg_transcript.c)
target_include_directories(fg_speech_align PRIVATE ${fg_sphinx_includes})
target_link_libraries(fg_speech_align PUBLIC fg_speech_recorded PRIVATE ${FG_SPHINX_LINK_LIBRARIES}
  PkgConfig::FG_SAMPLERATE m)
target_compile_definitions(fg_speech_align PRIVATE FG_SPHINX_MODEL_DIR="${FG_SPHINX_MODEL_DIR}")
set_target_properties(fg_speech_align PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

facegraph_add_plugin(fg_speech SOURCES fg_speech_plugin.c LIBRARIES fg_speech_core)
facegraph_add_plugin(fg_flite SOURCES fg_flite_plugin.c LIBRARIES fg_speech_flite)
facegraph_add_plugin(fg_recorded SOURCES fg_recorded_plugin.c LIBRARIES fg_speech_recorded)
facegraph_add_plugin(fg_align SOURCES fg_align_plugin.c LIBRARIES fg_speech_align)
# fg_common links OpenBLAS/LAPACK for the code that needs them (building
# the viseme model, binding); a plugin that uses none of it must not load
# them (OpenBLAS alone starts its threads at load).
foreach(p fg_speech fg_flite fg_recorded fg_align)
  target_link_options(${p} PRIVATE LINKER:--as-needed)
endforeach()
