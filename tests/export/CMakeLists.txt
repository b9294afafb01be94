# tests/export: the exporters' core (fg_export_core) directly, and the
# export nodes end to end through graph files with the runner.
set(EXPORT_TEST_DIR ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${EXPORT_TEST_DIR})
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The WAV files are read back with libsndfile, as the players' libraries would.
pkg_check_modules(FG_TEST_EXPORT_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
add_executable(test_export_cues_wav test_cues_wav.c)
target_link_libraries(test_export_cues_wav PRIVATE fg_test_support fg_export_core PkgConfig::FG_TEST_EXPORT_SNDFILE)
add_test(NAME export.cues COMMAND test_export_cues_wav cues ${EXPORT_TEST_DIR})
add_test(NAME export.wav COMMAND test_export_cues_wav wav ${EXPORT_TEST_DIR})

# glTF: write (gltf_gen), read back and compare the animation with our own
# positions (gltf_check.py), and the Khronos validator on both files.
add_executable(test_export_gltf_gen gltf_gen.c)
target_link_libraries(test_export_gltf_gen PRIVATE fg_test_support fg_export_core fg_gltf)
set(GLTF_DIR ${EXPORT_TEST_DIR}/gltf)
file(MAKE_DIRECTORY ${GLTF_DIR})
add_test(NAME export.gltf_write COMMAND test_export_gltf_gen ${GLTF_DIR})
set_tests_properties(export.gltf_write PROPERTIES FIXTURES_SETUP export_gltf)
add_test(NAME export.gltf_animation
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py
                 ${GLTF_DIR}/sphere.glb ${GLTF_DIR}/expect.json)
add_test(NAME export.gltf_animation_text
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py
                 ${GLTF_DIR}/sphere.gltf ${GLTF_DIR}/expect.json)
# The same with each bump cut to its cap: sparse targets and normal deltas.
add_test(NAME export.gltf_animation_sparse
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py
                 ${GLTF_DIR}/local.glb ${GLTF_DIR}/expect_local.json)
# The same as a rig (sphere-rig.bin) and its clip.
add_test(NAME export.gltf_animation_rig
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py
                 ${GLTF_DIR}/sphere_rig.gltf ${GLTF_DIR}/expect.json)
add_test(NAME export.gltf_validator
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_validator.sh ${CMAKE_CURRENT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/npm ${GLTF_DIR}/sphere.glb ${GLTF_DIR}/sphere.gltf ${GLTF_DIR}/sphere_rig.gltf
                 ${GLTF_DIR}/local.glb ${GLTF_DIR}/given_sparse.glb ${GLTF_DIR}/round_trip.glb)
# A part collapsed to a point: its normals' sums vanish (+z).
add_test(NAME export.gltf_animation_collapse
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_check.py
                 ${GLTF_DIR}/collapse.glb ${GLTF_DIR}/expect_collapse.json)
set_tests_properties(export.gltf_animation export.gltf_animation_text export.gltf_animation_sparse
                     export.gltf_animation_rig
                     export.gltf_animation_collapse export.gltf_validator PROPERTIES FIXTURES_REQUIRED export_gltf)
set_tests_properties(export.gltf_validator PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The plugin loads no C++ runtime, tinygltf or stb: the glTF writer is C.
find_program(FG_READELF NAMES readelf REQUIRED)
add_test(NAME export.plugin_needs_no_cxx
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/needed_libs.sh ${FG_READELF} $<TARGET_FILE:fg_export>)

# MP4: encode with ffmpeg and check with ffprobe; the error cases.
add_executable(test_export_video_gen video_gen.c)
target_link_libraries(test_export_video_gen PRIVATE fg_test_support fg_export_core fg_raster)
set(VIDEO_DIR ${EXPORT_TEST_DIR}/video)
file(MAKE_DIRECTORY ${VIDEO_DIR})
add_test(NAME export.video_mp4
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_video.py
                 $<TARGET_FILE:test_export_video_gen> ${VIDEO_DIR})
# Each in its own folder: every mode starts by removing its clip.mp4.
file(MAKE_DIRECTORY ${VIDEO_DIR}/no_ffmpeg ${VIDEO_DIR}/errors)
add_test(NAME export.video_no_ffmpeg COMMAND test_export_video_gen noffmpeg ${VIDEO_DIR}/no_ffmpeg)
add_test(NAME export.video_errors COMMAND test_export_video_gen errors ${VIDEO_DIR}/errors)
set_tests_properties(export.video_mp4 export.video_errors PROPERTIES RESOURCE_LOCK export_video)

# End to end through the runner: espeak → visemes → default head → deformer →
# every exporter (tests/export/graphs/speech_export.json).
set(E2E_GRAPH ${CMAKE_CURRENT_SOURCE_DIR}/graphs/speech_export.json)
set(E2E ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_e2e.py)
add_test(NAME export.e2e_outputs
         COMMAND ${E2E} outputs ${FG_RUNNER} ${E2E_GRAPH} ${EXPORT_TEST_DIR}/e2e
                 ${CMAKE_CURRENT_SOURCE_DIR}/run_validator.sh ${CMAKE_BINARY_DIR}/npm)
add_test(NAME export.e2e_no_ffmpeg
         COMMAND ${E2E} no_ffmpeg ${FG_RUNNER} ${E2E_GRAPH} ${EXPORT_TEST_DIR}/e2e_no_ffmpeg)
add_test(NAME export.e2e_camera_inside
         COMMAND ${E2E} bad_camera ${FG_RUNNER} ${E2E_GRAPH} ${EXPORT_TEST_DIR}/e2e_camera)
add_test(NAME export.e2e_unwritable_out
         COMMAND ${E2E} bad_out ${FG_RUNNER} ${E2E_GRAPH} ${EXPORT_TEST_DIR}/e2e_bad_out)
set_tests_properties(export.e2e_outputs PROPERTIES TIMEOUT 300 RESOURCE_LOCK export_video)

# graphs/demo.json (the README's first command), with probes added and a
# small video so it stays quick: every promised output checked.
add_test(NAME export.demo
         COMMAND ${E2E} demo ${FG_RUNNER} ${PROJECT_SOURCE_DIR}/graphs/demo.json
                 ${EXPORT_TEST_DIR}/demo ${CMAKE_CURRENT_SOURCE_DIR}/run_validator.sh
                 ${CMAKE_BINARY_DIR}/npm)
set_tests_properties(export.demo PROPERTIES TIMEOUT 300 RESOURCE_LOCK export_video)

# graphs/paper: every figure validates and encodes the paper's captions
# (Fig. 5 subject's left/right, Fig. 6 upper/lower), run with probes.
add_test(NAME export.paper_figures
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_paper.py ${FG_RUNNER}
                 ${PROJECT_SOURCE_DIR}/graphs/paper ${EXPORT_TEST_DIR}/paper)
set_tests_properties(export.paper_figures PROPERTIES TIMEOUT 300)

# Zero-length and one-frame clips end to end.
add_test(NAME export.e2e_short_clips
         COMMAND ${E2E} short_clips ${FG_RUNNER} ${EXPORT_TEST_DIR}/e2e_short
                 ${CMAKE_CURRENT_SOURCE_DIR}/run_validator.sh ${CMAKE_BINARY_DIR}/npm)
set_tests_properties(export.e2e_short_clips PROPERTIES TIMEOUT 300)

# scripts/contact-sheet.sh (the one command for the paper's figures) runs
# with this build's runner and writes a 4×3 sheet of 400×450 tiles.
add_test(NAME export.contact_sheet
         COMMAND ${Python3_EXECUTABLE} -c
                 "import subprocess, sys; out = sys.argv[2]; subprocess.run(['bash', sys.argv[1], out], check=True); d = open(out, 'rb').read(24); assert d[:8] == b'\\x89PNG\\r\\n\\x1a\\n', d; wh = (int.from_bytes(d[16:20], 'big'), int.from_bytes(d[20:24], 'big')); print(out, wh); assert wh == (1600, 1350), wh"
                 ${PROJECT_SOURCE_DIR}/scripts/contact-sheet.sh ${EXPORT_TEST_DIR}/contact-sheet.png)
# A script check: the renders themselves are under the sanitizers elsewhere.
set_tests_properties(export.contact_sheet PROPERTIES ENVIRONMENT "FACEGRAPH=$<TARGET_FILE:facegraph>"
                     LABELS no_sanitize
                     TIMEOUT 300)

# Blender's own glTF importer and three.js (headless Chromium) play
# graphs/demo.json's glTF as written: the mesh each evaluates at five times
# equals ours (tests/support/blender_eval.py, threejs_eval.html).
foreach(player blender threejs)
  set(eval ${PROJECT_SOURCE_DIR}/tests/support/blender_eval.py)
  if(player STREQUAL threejs)
    set(eval ${PROJECT_SOURCE_DIR}/tests/support/threejs_eval.html)
  endif()
  add_test(NAME export.${player}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_players.py ${player}
                   ${FG_RUNNER} ${PROJECT_SOURCE_DIR}/graphs/demo.json
                   ${EXPORT_TEST_DIR}/${player} ${eval})
  # The same written as a shared rig: demo.gltf reading rig-<hash>.bin.
  add_test(NAME export.${player}_rig
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_players.py ${player}
                   ${FG_RUNNER} ${PROJECT_SOURCE_DIR}/graphs/demo.json
                   ${EXPORT_TEST_DIR}/${player}_rig ${eval} --rig)
  set_tests_properties(export.${player} export.${player}_rig PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# A 30 fps glTF of a line full of bilabials (from the 100 fps motion, and
# with the graph's --fps 30) shows every closure and every peak of opening.
add_test(NAME export.fps_bilabials
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_fps.py ${FG_RUNNER}
                 ${EXPORT_TEST_DIR}/fps)
set_tests_properties(export.fps_bilabials PROPERTIES TIMEOUT 120)
