# facegraph_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...] [CHECK])
#
# Builds a facegraph plugin: a MODULE (a shared object loaded with dlopen)
# named <name>.so, with hidden visibility so that only its entry symbol
# (facegraph_plugin_v1, made by FG_PLUGIN) is exported.
#
#  - In the facegraph source tree it lands in the runner's plugin dir
#    (build/lib/facegraph/plugins) and installs into <prefix>/lib/facegraph/
#    plugins.
#  - Out of tree (after find_package(facegraph)) it lands in the project's
#    build dir: run it with FACEGRAPH_PLUGIN_PATH=<that dir>.  `cmake
#    --install` puts it into ${FACEGRAPH_PLUGIN_INSTALL_DIR} (default
#    lib/facegraph/plugins under the project's own prefix), or, with
#    -DFACEGRAPH_INSTALL_TO_FACEGRAPH=ON, into the plugin dir of the
#    facegraph installation that find_package found, where the runner finds
#    it with no environment variable.
#  - CHECK adds a ctest `<name>.check-plugin` that runs
#    `facegraph check-plugin` on the built file (needs enable_testing()).
function(facegraph_add_plugin name)
  cmake_parse_arguments(FGP "CHECK" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT FGP_SOURCES)
    set(FGP_SOURCES ${FGP_UNPARSED_ARGUMENTS})
  endif()
  if(NOT FGP_SOURCES)
    message(FATAL_ERROR "facegraph_add_plugin(${name}): no SOURCES given")
  endif()
  add_library(${name} MODULE ${FGP_SOURCES})
  target_link_libraries(${name} PRIVATE facegraph::sdk ${FGP_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED FG_PLUGIN_BUILD_DIR)
    # Inside the facegraph build.  FG_PLUGIN_NO_INSTALL (set by a directory
    # such as sdk/ or tests/) keeps examples and test plugins out of the
    # runner's plugin dir and out of the installation.
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FG_PLUGIN_BUILD_DIR})
    if(NOT FG_PLUGIN_NO_INSTALL)
      install(TARGETS ${name} LIBRARY DESTINATION ${FG_PLUGIN_SUBDIR})
      # tests/sdk runs check-plugin on every built-in plugin.
      set_property(GLOBAL APPEND PROPERTY FG_BUILTIN_PLUGINS ${name})
    endif()
    if(FGP_CHECK AND TARGET facegraph)
      add_test(NAME ${name}.check-plugin
               COMMAND $<TARGET_FILE:facegraph> check-plugin $<TARGET_FILE:${name}>)
    endif()
  else()
    # Out of tree, against an installed SDK (facegraphConfig.cmake).
    if(FACEGRAPH_INSTALL_TO_FACEGRAPH)
      set(dest "${FACEGRAPH_PLUGIN_DIR}")
    else()
      set(dest "${FACEGRAPH_PLUGIN_INSTALL_DIR}")
    endif()
    install(TARGETS ${name} LIBRARY DESTINATION "${dest}")
    if(FGP_CHECK)
      add_test(NAME ${name}.check-plugin
               COMMAND "${FACEGRAPH_EXECUTABLE}" check-plugin $<TARGET_FILE:${name}>)
    endif()
  endif()
endfunction()
