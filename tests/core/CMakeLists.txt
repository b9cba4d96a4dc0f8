# Tests of the ray engine (src/core). test_core_engine: SVP layers, rays, height field, pyramid,
# HASRM, batch API, against analytic answers and the independent dense reference tracer.
# reference_tracer is a small library so that the baselines' tests can reuse it.
add_library(mbemu_test_reference_tracer STATIC reference_tracer.cpp)
target_include_directories(mbemu_test_reference_tracer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mbemu_test_reference_tracer PUBLIC mbemu::core PRIVATE mbemu_warnings
  mbemu_opt)

mbemu_add_test(test_core_engine
  SOURCES test_svp_layers.cpp test_ray.cpp test_ray_bundle.cpp test_hasrm.cpp test_real_terrain.cpp
  LIBS mbemu::core mbemu::geo mbemu_test_reference_tracer)

include(baselines.cmake OPTIONAL)

# Timing of the engine (benchmark scene of the paper's Table 2); not registered with CTest.
add_executable(engine_timing engine_timing.cpp)
target_link_libraries(engine_timing PRIVATE mbemu::core mbemu_warnings mbemu_opt)
