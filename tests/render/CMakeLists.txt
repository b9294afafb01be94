# Render tests: the default head's goldens, the render and playback nodes,
# errors, and the nodes end to end through the runner.
# The test meshes and image goldens (fg_test_mesh) are tests/raster's.

# The default head (lib/face's generated head) through the renderer.
add_executable(test_head_render test_head_render.c)
target_link_libraries(test_head_render PRIVATE fg_test_support fg_raster fg_test_mesh fg_face m)
add_test(NAME render.head COMMAND test_head_render ${CMAKE_CURRENT_SOURCE_DIR}/golden)

# The default head's eyes stay in their sockets when turned, and the default
# camera frames the face in 16:9.
add_executable(test_head_eyes test_head_eyes.c)
target_link_libraries(test_head_eyes PRIVATE fg_test_support fg_raster fg_face m)
add_test(NAME render.head_eyes COMMAND test_head_eyes ${CMAKE_CURRENT_BINARY_DIR}/head_eyes)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/head_eyes)

# The playback window under SDL's offscreen video and dummy audio drivers.
find_package(SDL2 CONFIG REQUIRED)
add_executable(test_playback test_playback.c)
target_link_libraries(test_playback PRIVATE fg_test_support fg_playback_core fg_test_mesh SDL2::SDL2 m)
add_test(NAME render.playback COMMAND test_playback ${CMAKE_CURRENT_BINARY_DIR}/playback_screenshot.png)
set_tests_properties(render.playback PROPERTIES TIMEOUT 60)

# Bad input through the runner: a camera inside the head is refused with a
# message saying so, and no frame is written.
add_test(NAME render.camera_inside
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_expect_error.sh $<TARGET_FILE:facegraph>
                 ${CMAKE_CURRENT_SOURCE_DIR}/graphs/camera_inside.json ${CMAKE_CURRENT_BINARY_DIR}/camera_inside 1
                 "camera is inside or too close to the mesh")

# Playback without a usable sound card: one line, no alsa-lib noise.
add_test(NAME render.playback_no_audio
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_playback_no_audio.sh $<TARGET_FILE:facegraph>
                 ${CMAKE_CURRENT_BINARY_DIR}/playback_no_audio)
# alsa-lib leaks its configuration (some 7 KB) when a device fails to open,
# with or without facegraph's handler: leak checks are off for this run only.
set_tests_properties(render.playback_no_audio PROPERTIES TIMEOUT 60 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# The nodes that draw the head declare one camera param group: loaded
# through the registry, their yaw, pitch, distance and fov agree.
add_executable(test_camera_params test_camera_params.c)
target_link_libraries(test_camera_params PRIVATE fg_framework fg_test_support)
target_compile_definitions(test_camera_params PRIVATE FG_PLUGIN_BUILD_DIR="${FG_PLUGIN_BUILD_DIR}")
add_dependencies(test_camera_params fg_render fg_playback fg_export)
add_test(NAME render.camera_params COMMAND test_camera_params)
