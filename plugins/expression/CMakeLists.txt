# The expression plugins.  Two files, so a graph that samples expression
# motion loads only SQLite and cJSON:
#   fg_expression.so     fg.expression.sampler, fg.intensity.curve
#                        (fg_expression_core: database reader, sampler,
#                        intensity curve from lib/curve);
#   fg_expression_db.so  `facegraph db` and the default database's maker
#                        (fg_expression_db_core: simulation through the TTS,
#                        processing with LAPACK, C3D/CSV import).
# The tests and the benchmark link the static cores.
find_package(SQLite3 REQUIRED)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(fg_expression_core STATIC fg_eutil.c fg_edb.c fg_sampler.c fg_default_db.c fg_etmp.c)
target_include_directories(fg_expression_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_expression_core PUBLIC fg_curve fg_sys facegraph::sdk SQLite::SQLite3 cjson m ${CMAKE_DL_LIBS})
set_target_properties(fg_expression_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

add_library(fg_expression_db_core STATIC fg_au.c fg_vocab.c fg_esim.c fg_ebuild.c fg_c3d.c fg_tracks.c fg_eimport.c
            fg_dbcmd.c)
target_link_libraries(fg_expression_db_core PUBLIC fg_expression_core fg_common Threads::Threads m)
# The simulated actress speaks through the speech plugin's TTS core.
target_link_libraries(fg_expression_db_core PUBLIC fg_speech_core)
target_include_directories(fg_expression_db_core PUBLIC ${PROJECT_SOURCE_DIR}/plugins/speech)
set_target_properties(fg_expression_db_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

facegraph_add_plugin(fg_expression SOURCES fg_expression_plugin.c LIBRARIES fg_expression_core)
facegraph_add_plugin(fg_expression_db SOURCES fg_expression_db_plugin.c LIBRARIES fg_expression_db_core)
