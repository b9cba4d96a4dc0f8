# The ray engine's own sources (SVP layers, rays, height field, pyramid, HASRM, batch API).
list(APPEND MBEMU_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/svp_layers.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ray.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ray_bundle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/height_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/synthetic_svp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pyramid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hasrm.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trace_batch.cpp
  ${CMAKE_CURRENT_LIST_DIR}/synthetic_terrain.cpp
)
