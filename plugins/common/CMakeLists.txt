# fg_common: code the built-in plugins share (marker layout, default head,
# viseme model, numerics).  Static, position-independent, linked into each
# plugin that needs it.  It includes only the SDK's public header.
file(GLOB fg_common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
pkg_check_modules(FG_LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(FG_OPENBLAS REQUIRED IMPORTED_TARGET openblas)
add_library(fg_common STATIC ${fg_common_sources})
target_include_directories(fg_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_common PUBLIC facegraph::sdk PkgConfig::FG_LAPACKE PkgConfig::FG_OPENBLAS m)
set_target_properties(fg_common PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

# fg_bind.c parses JSON; the mixer's layouts are lib/layout.
find_package(cJSON CONFIG REQUIRED)
target_link_libraries(fg_common PUBLIC cjson fg_layout)

# fg_gltf: the one C++ file, tinygltf behind a C interface (fg_gltf.h).
find_package(TinyGLTF CONFIG REQUIRED)
add_library(fg_gltf STATIC ${CMAKE_CURRENT_SOURCE_DIR}/fg_gltf.cc)
target_include_directories(fg_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_gltf PUBLIC facegraph::sdk PRIVATE TinyGLTF::TinyGLTF cjson)
set_target_properties(fg_gltf PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
