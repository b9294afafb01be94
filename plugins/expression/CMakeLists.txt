# The expression plugin: capture database (SQLite), processing pipeline,
# patch sampler and intensity curve.  The logic lives in the static
# fg_expression_core library that the plugin and the tests both link.
find_package(SQLite3 REQUIRED)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(fg_expression_core STATIC
  fg_eutil.c fg_edb.c fg_curve.c fg_sampler.c fg_au.c fg_vocab.c fg_esim.c fg_ebuild.c fg_c3d.c fg_eimport.c fg_dbcmd.c
  )
target_include_directories(fg_expression_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_expression_core PUBLIC fg_common SQLite::SQLite3 cjson Threads::Threads m)
# The simulated actress speaks through the speech engineer's TTS core.
if(TARGET fg_speech_core OR EXISTS ${PROJECT_SOURCE_DIR}/plugins/speech/CMakeLists.txt)
  target_link_libraries(fg_expression_core PUBLIC fg_speech_core)
  target_include_directories(fg_expression_core PUBLIC ${PROJECT_SOURCE_DIR}/plugins/speech)
  target_compile_definitions(fg_expression_core PUBLIC FG_EXPR_HAVE_SPEECH=1)
endif()
set_target_properties(fg_expression_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

facegraph_add_plugin(fg_expression SOURCES fg_expression_plugin.c LIBRARIES fg_expression_core)
