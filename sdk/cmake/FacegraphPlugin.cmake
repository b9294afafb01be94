# facegraph_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...])
#
# Builds a facegraph plugin: a shared object with hidden visibility, so only
# its entry symbol (facegraph_plugin_v1) is exported.  In the facegraph build
# tree it lands in the runner's plugin dir; out of tree it lands in the
# project's build dir (point FACEGRAPH_PLUGIN_PATH at it, or install it into
# <prefix>/lib/facegraph/plugins).
function(facegraph_add_plugin name)
  cmake_parse_arguments(FGP "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT FGP_SOURCES)
    set(FGP_SOURCES ${FGP_UNPARSED_ARGUMENTS})
  endif()
  add_library(${name} MODULE ${FGP_SOURCES})
  target_link_libraries(${name} PRIVATE facegraph::sdk ${FGP_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED FG_PLUGIN_BUILD_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FG_PLUGIN_BUILD_DIR})
    install(TARGETS ${name} LIBRARY DESTINATION ${FG_PLUGIN_SUBDIR})
  endif()
endfunction()
