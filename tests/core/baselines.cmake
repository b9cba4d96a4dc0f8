# Tests of the baselines (DASRM, BVH + AABB fixed step), the Embree caster (skipped when built
# without Embree), seabed meshes and the scene tracer.
mbemu_add_test(test_core_baselines
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/test_mesh.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_bvh.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_dasrm.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_scene.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_hole_rule.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_embree.cpp
  LIBS mbemu::core mbemu_test_reference_tracer)

# `mbemu bench --quick --json`: the JSON's shape, not its timings.
if(TARGET mbemu)
  add_test(NAME bench_quick_json
    COMMAND ${CMAKE_COMMAND} -DMBEMU=$<TARGET_FILE:mbemu> -P ${CMAKE_CURRENT_LIST_DIR}/bench_json_check.cmake)
  set_tests_properties(bench_quick_json PROPERTIES TIMEOUT 300 LABELS "core;tools")
endif()

# The baselines on real survey data (needs the geo loader, hence its own executable).
mbemu_add_test(test_core_baselines_real
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_dasrm_real.cpp
  LIBS mbemu::core mbemu::geo mbemu_test_reference_tracer)
