# The paper's baselines (section 2.2 DASRM, section 3 BVH + AABB fixed step), seabed meshes,
# the tracer factory and the scene tracer (terrain + objects).
list(APPEND MBEMU_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/triangle_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_shapes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/kd_tree.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bvh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hole_map.cpp)
list(APPEND MBEMU_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/dasrm.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fixed_step.cpp)
list(APPEND MBEMU_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/tracer_factory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_tracer.cpp)
