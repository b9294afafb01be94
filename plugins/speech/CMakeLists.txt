# The speech plugins: fg_speech (fg.tts.espeak, fg.viseme.spline), fg_flite
# (fg.tts.flite), fg_recorded (fg.speech.recorded) and fg_align
# (fg.speech.align), one file per set of libraries, so that a graph loads
# only what it uses.  Utterances, espeak-ng and the viseme model are the
# fg_speech_lib library (lib/speech); the static, PIC libraries here hold what
# only these plugins need, linked by the unit tests too:
#   fg_speech_core      what the source nodes share (fg_speech_nodes.c)
#   fg_speech_flite     Flite and its voices
#   fg_speech_recorded  recorded audio (libsndfile)
#   fg_speech_align     alignment of a recording to its transcript, or phone
#                       recognition of the audio alone (PocketSphinx, DTW
#                       on sphinxbase's MFCCs, libsoxr)
pkg_check_modules(FG_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FG_SPHINX REQUIRED pocketsphinx sphinxbase)
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which the package
# does not ship (its headers are under the multiarch include dir).  The
# EXISTS drops only that dead path; a missing header still fails the build.
set(fg_sphinx_includes)
foreach(d ${FG_SPHINX_INCLUDE_DIRS})
  if(EXISTS ${d})
    list(APPEND fg_sphinx_includes ${d})
  endif()
endforeach()
pkg_check_modules(FG_SOXR REQUIRED IMPORTED_TARGET soxr)
pkg_get_variable(FG_SPHINX_MODEL_DIR pocketsphinx modeldir)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_path(FG_FLITE_INCLUDE flite/flite.h REQUIRED)
set(fg_flite_libs flite_cmu_us_slt flite_cmu_us_kal flite_cmu_us_kal16 flite_cmu_us_rms
    flite_cmu_us_awb flite_usenglish flite_cmulex flite)

add_library(fg_speech_core STATIC fg_speech_nodes.c)
target_include_directories(fg_speech_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_speech_core PUBLIC fg_speech_lib facegraph::sdk PRIVATE m)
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
  PkgConfig::FG_SOXR m)
target_compile_definitions(fg_speech_align PRIVATE FG_SPHINX_MODEL_DIR="${FG_SPHINX_MODEL_DIR}")
set_target_properties(fg_speech_align PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

facegraph_add_plugin(fg_speech SOURCES fg_speech_plugin.c LIBRARIES fg_speech_core)
facegraph_add_plugin(fg_flite SOURCES fg_flite_plugin.c LIBRARIES fg_speech_flite)
facegraph_add_plugin(fg_recorded SOURCES fg_recorded_plugin.c LIBRARIES fg_speech_recorded)
facegraph_add_plugin(fg_align SOURCES fg_align_plugin.c LIBRARIES fg_speech_align)
# fg_linalg links OpenBLAS/LAPACK for the code that needs them (building
# the viseme model, binding); a plugin that uses none of it must not load
# them (OpenBLAS alone starts its threads at load).
foreach(p fg_speech fg_flite fg_recorded fg_align)
  target_link_options(${p} PRIVATE LINKER:--as-needed)
endforeach()
