# Objects on the seabed (issue 12): shapes, mesh files, placement, configuration, the scene's
# cull and the sonar's view of objects, against analytic answers.
mbemu_add_test(test_objects
  SOURCES test_shapes.cpp test_placement.cpp test_objects_sonar.cpp test_trace_objects.cpp
  LIBS mbemu::sim mbemu::geo mbemu::core)
target_compile_definitions(test_objects PRIVATE MBEMU_TOOL="$<TARGET_FILE:mbemu>")
add_dependencies(test_objects mbemu)
# The run-time side (control model, Modbus registers, the scene swapped between pings).
mbemu_add_test(test_objects_daemon SOURCES test_objects_daemon.cpp test_wreck_mblist.cpp
  LIBS mbemu::daemon)
target_compile_definitions(test_objects_daemon PRIVATE MBEMUD="$<TARGET_FILE:mbemud>")
add_dependencies(test_objects_daemon mbemud)
