# The head plugin end to end: the node through the runner and fg.probe (the
# generator itself is tested in tests/face).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME head.graph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_graph.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_SOURCE_DIR}/head_probe.json ${CMAKE_CURRENT_BINARY_DIR}/graph_out)

# A character's COLOR_0 through fg.head.gltf/1 and fg.export.gltf/1.
add_test(NAME head.gltf_colors
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_gltf_colors.py ${FG_RUNNER}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gltf_colors ${FG_SHARED_DIR})
