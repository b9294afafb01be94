# fg_export: the file outputs (MP4, WAV, glTF, cue files).  The logic is in
# the static fg_export_core so tests/export and bench/export link it directly.
find_package(Threads REQUIRED)

add_library(fg_export_core STATIC fg_wav.c fg_cues.c fg_video.c fg_gltf_export.c
            fg_resample.c)
target_include_directories(fg_export_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_export_core PUBLIC facegraph::sdk fg_gltf_write fg_raster Threads::Threads m PRIVATE fg_sys)
set_target_properties(fg_export_core PROPERTIES POSITION_INDEPENDENT_CODE ON
                      C_VISIBILITY_PRESET hidden)

# fg_raster is the renderer library (lib/raster).
facegraph_add_plugin(fg_export SOURCES fg_export_plugin.c
                     LIBRARIES fg_export_core fg_raster)
# Only the libraries it uses: fg_raster's PNG writer (stb) is not among them.
target_link_options(fg_export PRIVATE LINKER:--as-needed)
