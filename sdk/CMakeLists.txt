# The SDK: the public plugin header, the CMake function for plugins, and the
# installable package (CMake config + pkg-config) that out-of-tree plugin
# authors use.  It knows nothing of the framework.
add_library(facegraph_sdk INTERFACE)
add_library(facegraph::sdk ALIAS facegraph_sdk)
set_target_properties(facegraph_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(facegraph_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(facegraph_sdk INTERFACE c_std_11)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/FacegraphPlugin.cmake)

# The ABI major comes from the header, so the package can never disagree.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/facegraph/plugin.h fg_abi_line
     REGEX "^#define FG_ABI_MAJOR [0-9]+")
string(REGEX REPLACE "^#define FG_ABI_MAJOR ([0-9]+).*" "\\1" FG_ABI_MAJOR "${fg_abi_line}")

# ---- installation: headers, CMake package, pkg-config ----
include(CMakePackageConfigHelpers)
set(FG_CMAKE_PACKAGE_DIR lib/cmake/facegraph)
install(DIRECTORY include/facegraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS facegraph_sdk EXPORT facegraphTargets)
install(EXPORT facegraphTargets NAMESPACE facegraph:: DESTINATION ${FG_CMAKE_PACKAGE_DIR})
configure_package_config_file(cmake/facegraphConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/facegraphConfig.cmake
  INSTALL_DESTINATION ${FG_CMAKE_PACKAGE_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR FG_PLUGIN_SUBDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/facegraphConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/facegraphConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/facegraphConfigVersion.cmake
  cmake/FacegraphPlugin.cmake
  DESTINATION ${FG_CMAKE_PACKAGE_DIR})
configure_file(cmake/facegraph.pc.in ${CMAKE_CURRENT_BINARY_DIR}/facegraph.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/facegraph.pc DESTINATION lib/pkgconfig)
# What a plugin author starts from: the guide and the example project
# (a standalone CMake project: copy it, build it against this prefix).
install(FILES ${PROJECT_SOURCE_DIR}/docs/plugin-guide.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/facegraph)
install(DIRECTORY example/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/facegraph/example)

# ---- the example plugin, built in the main build too (it must stay
# warning-free) but kept off the runner's plugin path and out of the
# installation: tests load it explicitly. ----
set(FG_PLUGIN_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/example-plugins)
set(FG_PLUGIN_NO_INSTALL ON)
add_subdirectory(example)
