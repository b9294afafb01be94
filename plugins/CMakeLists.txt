# Every folder under plugins/ with a CMakeLists.txt is a plugin (or, for
# common/, the static helper library the built-in plugins share).  Plugins
# include only the SDK's public headers and common/.
add_subdirectory(common)
file(GLOB fg_plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT fg_plugin_dirs)
foreach(dir ${fg_plugin_dirs})
  get_filename_component(leaf ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT leaf STREQUAL "common")
    add_subdirectory(${dir})
  endif()
endforeach()
