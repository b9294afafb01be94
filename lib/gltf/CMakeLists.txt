# fg_gltf: glTF 2.0 reading (tinygltf, C++) and writing, behind a C
# interface (fg_gltf.h).  Static, PIC: linked by the glTF head and
# blendshape plugins and by tests.
find_package(TinyGLTF CONFIG REQUIRED)
find_package(cJSON CONFIG REQUIRED)

# fg_gltf_write: the writer alone, in C, so the export plugin that only
# writes needs neither libstdc++ nor tinygltf.
add_library(fg_gltf_write STATIC fg_gltf_write.c)
target_include_directories(fg_gltf_write PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_gltf_write PUBLIC facegraph::sdk PRIVATE fg_sys m)
set_target_properties(fg_gltf_write PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

add_library(fg_gltf STATIC fg_gltf.cc)
target_include_directories(fg_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_gltf PUBLIC facegraph::sdk fg_gltf_write PRIVATE TinyGLTF::TinyGLTF cjson fg_sys)
set_target_properties(fg_gltf PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
