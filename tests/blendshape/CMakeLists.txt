# Blendshape tests: the solve and ARKit names directly; through the runner a
# small character with several meshes, a skin and a texture round-trips
# through fg.head.gltf/1 and fg.export.rig/1, and the ICT FaceKit character
# is animated by a real speech + expression clip.
add_executable(test_blendshape_solve test_bsolve.c)
target_link_libraries(test_blendshape_solve PRIVATE fg_test_support fg_blendshape_core)
# A 10 s clip solves in about 30 ms here; sanitizers make it 30x slower.
if(FG_SANITIZE)
  add_test(NAME blendshape.solve COMMAND test_blendshape_solve 0)
else()
  add_test(NAME blendshape.solve COMMAND test_blendshape_solve 200)
endif()

add_executable(test_blendshape_rig_glb test_rig_glb.c)
target_link_libraries(test_blendshape_rig_glb PRIVATE fg_test_support fg_blendshape_core fg_gltf)
add_test(NAME blendshape.rig_glb
         COMMAND test_blendshape_rig_glb ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/gltf/morph_targets.glb
                 ${CMAKE_CURRENT_BINARY_DIR})

find_package(Python3 COMPONENTS Interpreter REQUIRED)
foreach(section small ict arkit)
  add_test(NAME blendshape.rig.${section}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_rig.py ${FG_RUNNER} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/rig_${section} ${FG_SHARED_DIR} ${section})
  set_tests_properties(blendshape.rig.${section} PROPERTIES TIMEOUT 300)
endforeach()
