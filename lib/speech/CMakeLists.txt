# fg_speech_lib (the plugin file fg_speech.so has the name fg_speech): speech
# as plain C: IPA classes (fg_ipa), the viseme model,
# knots and spline (fg_visemes), utterances, espeak-ng (dlopen()ed on first
# use, so only its header is needed here; voices checked without loading
# it), alignment files and the prebuilt default viseme model.  Static, PIC:
# linked by the speech plugins, the expression database's simulated
# capture session, the deformer's lip rules and tests.
pkg_check_modules(FG_ESPEAK REQUIRED espeak-ng)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)

# The viseme model on its own, for the generator below: the default model
# is computed at build time by the same code (fg_viseme_model_default) and
# compiled in, regenerated whenever that code changes.
add_library(fg_speech_model OBJECT fg_ipa.c fg_visemes.c fg_visemes_model.c)
target_include_directories(fg_speech_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_speech_model PUBLIC facegraph::sdk fg_face fg_linalg m)
set_target_properties(fg_speech_model PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

add_executable(fg_gen_viseme_table gen_viseme_table.c)
target_link_libraries(fg_gen_viseme_table PRIVATE fg_speech_model)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h
  COMMAND fg_gen_viseme_table ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h
  DEPENDS fg_gen_viseme_table
  COMMENT "Building the default viseme model table" VERBATIM)

# The stand-in libpcaudio.so.0 (fg_espeak_lib.h): a library of its own,
# with no libraries it needs (not even libc) and no sanitizer, compiled
# into the speech library as bytes that it loads from memory.
add_library(fg_no_audio_device MODULE fg_no_audio_device.c)
target_compile_options(fg_no_audio_device PRIVATE -fno-sanitize=all -fvisibility=hidden)
target_link_options(fg_no_audio_device PRIVATE -fno-sanitize=all -nostdlib -Wl,-soname,libpcaudio.so.0 -Wl,-z,defs)
set_target_properties(fg_no_audio_device PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fg_no_audio_device_blob.c
  COMMAND ${CMAKE_COMMAND} -DIN=$<TARGET_FILE:fg_no_audio_device> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fg_no_audio_device_blob.c
          -DNAME=fg_no_audio_device_elf -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_file.cmake
  DEPENDS fg_no_audio_device ${CMAKE_CURRENT_SOURCE_DIR}/embed_file.cmake
  COMMENT "Embedding the stand-in libpcaudio" VERBATIM)

# fg_align.c: the alignment-file reader (TextGrid, JSON, Rhubarb), which
# the recorded line and the expression importer share.
add_library(fg_speech_lib STATIC fg_utterance.c fg_espeak.c fg_espeak_lib.c fg_espeak_server.c fg_espeak_voices.c
  fg_viseme_prebuilt.c
  fg_align.c ${CMAKE_CURRENT_BINARY_DIR}/fg_viseme_table.h ${CMAKE_CURRENT_BINARY_DIR}/fg_no_audio_device_blob.c)
target_include_directories(fg_speech_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${FG_ESPEAK_INCLUDE_DIRS})
target_link_libraries(fg_speech_lib PUBLIC fg_speech_model PRIVATE fg_sys cjson Threads::Threads ${CMAKE_DL_LIBS} m)
set_target_properties(fg_speech_lib PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

# The program a synthesis started ahead runs in (fg_espeak_child.h): beside
# the plugins, where the speech library's code looks for it.
add_executable(fg_espeak_child fg_espeak_child.c)
target_link_libraries(fg_espeak_child PRIVATE fg_speech_lib)
set_target_properties(fg_espeak_child PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FG_PLUGIN_BUILD_DIR})
install(TARGETS fg_espeak_child RUNTIME DESTINATION ${FG_PLUGIN_SUBDIR})
