# A standalone plugin project: this is all an out-of-tree plugin needs.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<facegraph prefix>
#   cmake --build build
#   FACEGRAPH_PLUGIN_PATH=build <prefix>/bin/facegraph check-plugin build/example_plugin.so
#
# The facegraph build also adds this folder (sdk/CMakeLists.txt), where the
# SDK target already exists and find_package is skipped.
cmake_minimum_required(VERSION 3.20)
project(facegraph_example_plugin VERSION 1.0.0 LANGUAGES C)

if(NOT TARGET facegraph::sdk)
  find_package(facegraph 0.1 REQUIRED)
endif()

facegraph_add_plugin(example_plugin SOURCES example_plugin.c)
