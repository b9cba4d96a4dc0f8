# The ray engine: pure computation (Eigen and std only; no I/O, no GDAL, no Asio, no yaml-cpp).
# Source lists: engine.cmake (SVP layers, rays, height field, pyramid, HASRM, batch API) and
# baselines.cmake (DASRM with its KD-tree and Moller-Trumbore, BVH+AABB fixed step).
set(MBEMU_CORE_SOURCES)
include(engine.cmake OPTIONAL)
include(baselines.cmake OPTIONAL)
set(MBEMU_CORE_PRIVATE_DEPS)
if(MBEMU_HAVE_EMBREE)
  # The Embree chord caster (a peer method for the benchmarks), built only when Embree is found.
  list(APPEND MBEMU_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/embree_tracer.cpp)
  list(APPEND MBEMU_CORE_PRIVATE_DEPS embree)
endif()
mbemu_library(core SOURCES ${MBEMU_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads nanoflann::nanoflann
  PRIVATE_DEPS ${MBEMU_CORE_PRIVATE_DEPS})
if(MBEMU_HAVE_EMBREE)
  target_compile_definitions(mbemu_core PUBLIC MBEMU_HAVE_EMBREE=1)
endif()
# No code here reads or traps on floating-point exception flags. Without this GCC may not
# if-convert (so not vectorise) a loop in which it has moved an add into a branch: the layer
# table kernel (ray_bundle.cpp) ran scalar. Values are unchanged (IEEE results, same
# operations), only their scheduling; docs/performance.md has the A/B.
target_compile_options(mbemu_core PRIVATE -fno-trapping-math)
