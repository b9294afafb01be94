# fg_blendshape: blendshape solve, ARKit curves, character export.  The
# logic is in the static fg_blendshape_core so tests/blendshape link it.
find_package(cJSON CONFIG REQUIRED)
add_library(fg_blendshape_core STATIC fg_bsolve.c fg_rig_glb.c)
target_include_directories(fg_blendshape_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The solve runs BLAS and LAPACK on every call, so it links them directly.
pkg_check_modules(FG_BS_LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(FG_BS_OPENBLAS REQUIRED IMPORTED_TARGET openblas)
target_link_libraries(fg_blendshape_core PUBLIC facegraph::sdk fg_face fg_speech_lib cjson PkgConfig::FG_BS_LAPACKE
                                                PkgConfig::FG_BS_OPENBLAS m)
set_target_properties(fg_blendshape_core PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

facegraph_add_plugin(fg_blendshape SOURCES fg_blendshape_plugin.c LIBRARIES fg_blendshape_core fg_gltf fg_sys)
