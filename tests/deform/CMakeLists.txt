# Deform tests: deformer (eq. 1-3), layouts (eq. 4-5), mixer, and (through
# the runner) graphs and error messages.  glTF reading and binding are
# tested in tests/gltf and tests/face.
set(FG_MEDIAPIPE_DIR ${FG_SHARED_DIR}/assets/mediapipe-canonical-face)
set(FG_DEFORM_BINDINGS ${CMAKE_CURRENT_SOURCE_DIR}/../../graphs/mediapipe)

add_executable(test_deform_weights test_deform.c)
target_link_libraries(test_deform_weights PRIVATE fg_test_support fg_deform_core fg_gltf fg_face)
add_test(NAME deform.weights COMMAND test_deform_weights ${FG_MEDIAPIPE_DIR} ${FG_DEFORM_BINDINGS})

# The cache's last entries in memory: the plugin's source, built in.
add_executable(test_deform_cache test_deform_cache.c ${PROJECT_SOURCE_DIR}/plugins/deform/fg_deform_cache.c)
target_include_directories(test_deform_cache PRIVATE ${PROJECT_SOURCE_DIR}/plugins/deform)
target_link_libraries(test_deform_cache PRIVATE fg_test_support fg_deform_core fg_sys ${CMAKE_DL_LIBS})
add_test(NAME deform.cache_memory COMMAND test_deform_cache)

add_executable(test_deform_lipsync test_lipsync.c)
target_link_libraries(test_deform_lipsync PRIVATE fg_test_support fg_deform_core fg_gltf fg_face)
add_test(NAME deform.lipsync_rule COMMAND test_deform_lipsync)

# The mixer (plugins/deform/fg_mix.c) with every layout preset on the
# default head; the presets' hand-written weights come from tests/layout.
add_executable(test_deform_mix test_mix.c)
target_link_libraries(test_deform_mix PRIVATE fg_test_support fg_layout fg_deform_core fg_face fg_gltf)
target_include_directories(test_deform_mix PRIVATE ${PROJECT_SOURCE_DIR}/tests/layout) # layout_presets.h
add_test(NAME deform.mix COMMAND test_deform_mix)

# Through the runner: the demo graph on the MediaPipe face (only the head
# swapped), its motion probed; expression amplitude through the deformer.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME deform.graphs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_graphs.py ${FG_RUNNER} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/graphs_out ${FG_SHARED_DIR})

# Lip sync under the six emotions, lower face and whole face, 100 and 30
# fps: p/b/m closed, vowels open, no crossing, measured on the deformed mesh.
add_test(NAME deform.lipsync
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_lipsync.py ${FG_RUNNER} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/lipsync_out ${FG_SHARED_DIR})
set_tests_properties(deform.lipsync PROPERTIES TIMEOUT 120)

# Hostile head files and FIFOs in place of inputs and cache files: refused
# at once, never a hang.
add_test(NAME deform.hostile
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_hostile.py ${FG_RUNNER} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/hostile_out ${FG_SHARED_DIR})
set_tests_properties(deform.hostile PROPERTIES TIMEOUT 300)

# `facegraph bind propose` on the MediaPipe and ICT FaceKit heads.
add_test(NAME deform.bind_propose
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_propose.py ${FG_RUNNER} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/propose_out ${FG_SHARED_DIR})
# The deformer's weights are kept on disk between runs, and a damaged file
# is rebuilt rather than trusted.
add_test(NAME deform.weights_cache
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_weights_cache.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_BINARY_DIR}/weights_cache)
set_tests_properties(deform.weights_cache PROPERTIES TIMEOUT 120)

# Its motion is computed again in each process, never written to the node
# cache, while the nodes around it are.
add_test(NAME deform.memory_only
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_memory_only.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_BINARY_DIR}/memory_only)
set_tests_properties(deform.memory_only PROPERTIES TIMEOUT 120)
