# Placeholder until the framework lands: the runner executable.
add_executable(facegraph main.c)
target_link_libraries(facegraph PRIVATE facegraph::sdk)
