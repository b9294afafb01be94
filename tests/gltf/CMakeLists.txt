# lib/gltf's own tests: both MediaPipe files give the same surface; crafted
# files check transforms, index types, strips and every refusal.
add_executable(test_gltf test_gltf.c)
target_include_directories(test_gltf PRIVATE ${PROJECT_SOURCE_DIR}/tests/deform) # test_util.h
target_link_libraries(test_gltf PRIVATE fg_test_support fg_gltf fg_face)
add_test(NAME gltf.read COMMAND test_gltf ${FG_SHARED_DIR}/assets/mediapipe-canonical-face)
