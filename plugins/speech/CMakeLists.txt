# fg_speech: TTS sources (espeak-ng, Flite), recorded lines, viseme spline.
# The logic lives in fg_speech_core (static, PIC) so the unit tests and the
# expression plugin's simulated capture session link the same code.
pkg_check_modules(FG_ESPEAK REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(FG_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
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
  fg_utterance.c fg_espeak.c fg_flite.c fg_align.c fg_viseme_prebuilt.c
  ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h)
target_include_directories(fg_speech_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fg_speech_core PUBLIC fg_common facegraph::sdk
  PRIVATE PkgConfig::FG_ESPEAK PkgConfig::FG_SNDFILE cjson ${fg_flite_libs} Threads::Threads m)
set_target_properties(fg_speech_core PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

facegraph_add_plugin(fg_speech SOURCES fg_speech_plugin.c LIBRARIES fg_speech_core)
