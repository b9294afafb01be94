# The expression plugin, one file: fg_expression.so holds
# fg.expression.sampler, fg.intensity.curve and `facegraph db`, which also
# makes the default database on first use.  The logic is in two static
# cores, which the tests and the benchmark link:
#   fg_expression_core     database reader, sampler, intensity curve
#                          (lib/curve);
#   fg_expression_db_core  simulation through the TTS (lib/speech),
#                          processing (lib/numerics: LAPACK), C3D/CSV
#                          import, the command, the default database.
find_package(SQLite3 REQUIRED)
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(fg_expression_core STATIC fg_eutil.c fg_edb.c fg_sampler.c fg_etmp.c)
target_include_directories(fg_expression_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_expression_core PUBLIC fg_curve fg_sys facegraph::sdk SQLite::SQLite3 cjson m ${CMAKE_DL_LIBS})
set_target_properties(fg_expression_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

add_library(fg_expression_db_core STATIC fg_au.c fg_vocab.c fg_esim.c fg_ebuild.c fg_c3d.c fg_tracks.c fg_eimport.c
            fg_dbcmd.c fg_default_db.c)
# The simulated actress speaks through lib/speech; the processing runs
# LAPACK through lib/numerics, which loads it only when a database is built.
target_link_libraries(fg_expression_db_core PUBLIC fg_expression_core fg_face fg_speech_lib fg_linalg
                      Threads::Threads m)
set_target_properties(fg_expression_db_core PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

facegraph_add_plugin(fg_expression SOURCES fg_expression_plugin.c LIBRARIES fg_expression_db_core)
# The db command and the default database's maker were a second file,
# fg_expression_db.so, before: an install over such a one removes it (it
# would be refused as a duplicate provider of `db`), and so does the build.
install(CODE "file(REMOVE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${FG_PLUGIN_SUBDIR}/fg_expression_db.so\")")
file(REMOVE ${FG_PLUGIN_BUILD_DIR}/fg_expression_db.so)
