# The ray engine: pure computation (Eigen and std only; no I/O, no GDAL, no Asio, no yaml-cpp).
# Source lists: engine.cmake (SVP layers, rays, height field, pyramid, HASRM, batch API) and
# baselines.cmake (DASRM with its KD-tree and Moller-Trumbore, BVH+AABB fixed step).
set(MBEMU_CORE_SOURCES)
include(engine.cmake OPTIONAL)
include(baselines.cmake OPTIONAL)
mbemu_library(core SOURCES ${MBEMU_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads nanoflann::nanoflann)
