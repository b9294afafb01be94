# The SDK: the public plugin header and the CMake function for plugins.
add_library(facegraph_sdk INTERFACE)
add_library(facegraph::sdk ALIAS facegraph_sdk)
target_include_directories(facegraph_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/FacegraphPlugin.cmake)
install(DIRECTORY include/facegraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
