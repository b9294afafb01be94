# fg_gltf: glTF 2.0 reading and writing (meshes, morph targets, weight
# animation), tinygltf behind a C interface (fg_gltf.h).  Static, PIC:
# linked by the glTF head, blendshape and export plugins and by tests.
find_package(TinyGLTF CONFIG REQUIRED)
find_package(cJSON CONFIG REQUIRED)
add_library(fg_gltf STATIC fg_gltf.cc)
target_include_directories(fg_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_gltf PUBLIC facegraph::sdk PRIVATE TinyGLTF::TinyGLTF cjson fg_sys)
set_target_properties(fg_gltf PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
