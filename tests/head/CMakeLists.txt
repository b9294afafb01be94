# The head plugin end to end: the node through the runner and fg.probe (the
# generator itself is tested in tests/face).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME head.graph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_graph.py ${FG_RUNNER}
                 ${CMAKE_CURRENT_SOURCE_DIR}/head_probe.json ${CMAKE_CURRENT_BINARY_DIR}/graph_out)
