cmake_minimum_required(VERSION 3.20)
project(facegraph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(FG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FG_BUILD_TESTS "Build the test suite" ON)
option(FG_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(FG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
# The build tree mirrors the install tree, so the runner finds its plugins
# at <bindir>/../lib/facegraph/plugins in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(FG_PLUGIN_SUBDIR lib/facegraph/plugins)
set(FG_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/${FG_PLUGIN_SUBDIR})

find_package(PkgConfig REQUIRED)

add_subdirectory(sdk)
add_subdirectory(framework)
add_subdirectory(plugins)

# ---- Installation ----
# `cmake --install build --prefix P` gives P/bin/facegraph, the plugins in
# P/lib/facegraph/plugins (facegraph_add_plugin), the SDK header in
# P/include/facegraph and the packages in P/lib/cmake/facegraph and
# P/lib/pkgconfig (sdk/CMakeLists.txt); the runner's rule is in
# framework/CMakeLists.txt.
if(EXISTS ${PROJECT_SOURCE_DIR}/editor/CMakeLists.txt)
  add_subdirectory(editor)
endif()
if(FG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FG_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
