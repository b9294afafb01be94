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
add_subdirectory(lib/sys)
add_subdirectory(framework)
add_subdirectory(tools/check-plugin)
add_subdirectory(runner)
# The libraries under lib/, which the plugins, the editor and the tests
# link; each uses only the SDK header and the libraries before it in this
# list.  Listed by name, so a missing folder stops the configure step.
foreach(dir numerics layout curve raster playback face gltf speech)
  add_subdirectory(lib/${dir})
endforeach()
add_subdirectory(plugins)
add_subdirectory(editor)

# ---- Installation ----
# `cmake --install build --prefix P` gives P/bin/facegraph, the plugins in
# P/lib/facegraph/plugins (facegraph_add_plugin), the SDK header in
# P/include/facegraph and the packages in P/lib/cmake/facegraph and
# P/lib/pkgconfig (sdk/CMakeLists.txt); the runner's rule is in
# runner/CMakeLists.txt.  The example graphs (graphs/: runnable ones only,
# each validated once installed) and the schema go to
# P/share/facegraph/graphs, the docs and the README to P/share/doc/facegraph.
install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/facegraph/graphs)
install(FILES README.md docs/architecture.md docs/binding.md docs/markers.md docs/editor.md docs/contact-sheet.png
        DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/facegraph)
install(DIRECTORY docs/pictures docs/editor DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/facegraph)
# The read-only shared folder beside the project (../shared: the MediaPipe face
# that tests read to prove facegraph works on a mesh it did not make). A checkout
# somewhere else finds it beside the repository it was cloned from, or is told
# with -DFG_SHARED_DIR=... or the FG_SHARED_DIR environment variable.
set(fg_shared_probe assets/mediapipe-canonical-face)
if(NOT FG_SHARED_DIR)
  # Candidates: the environment, beside this checkout or any folder above it,
  # beside the local repository this one was cloned from.  The EXISTS picks
  # the first real one; when none is, the warning below says so and the
  # tests on those faces fail (none is hidden).
  set(fg_shared_candidates "$ENV{FG_SHARED_DIR}")
  set(fg_dir ${PROJECT_SOURCE_DIR})
  foreach(fg_level RANGE 4)
    list(APPEND fg_shared_candidates ${fg_dir}/../shared)
    get_filename_component(fg_dir ${fg_dir}/.. ABSOLUTE)
  endforeach()
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} remote get-url origin
                    OUTPUT_VARIABLE fg_origin OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    string(REGEX REPLACE "^file://" "" fg_origin "${fg_origin}")
    if(fg_origin MATCHES "^/")
      list(APPEND fg_shared_candidates ${fg_origin}/../shared)
    endif()
  endif()
  set(fg_shared_found "")
  foreach(c ${fg_shared_candidates})
    if(NOT fg_shared_found AND c AND EXISTS ${c}/${fg_shared_probe})
      get_filename_component(fg_shared_found ${c} ABSOLUTE)
    endif()
  endforeach()
  if(NOT fg_shared_found)
    get_filename_component(fg_shared_found ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
    message(WARNING "no ${fg_shared_probe} found beside this checkout or its origin: the tests "
                    "on the MediaPipe face will fail; pass -DFG_SHARED_DIR=<the shared folder>")
  endif()
  set(FG_SHARED_DIR ${fg_shared_found} CACHE PATH "The shared folder holding ${fg_shared_probe}")
endif()
message(STATUS "shared assets: ${FG_SHARED_DIR}")

if(FG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
