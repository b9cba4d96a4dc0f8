# Tests of the baselines (DASRM, BVH + AABB fixed step), seabed meshes and the scene tracer.
mbemu_add_test(test_core_baselines
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/test_mesh.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_bvh.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_dasrm.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_scene.cpp
  LIBS mbemu::core mbemu_test_reference_tracer)
