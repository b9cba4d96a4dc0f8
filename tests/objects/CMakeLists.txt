# Objects on the seabed (issue 12): shapes, mesh files, placement, configuration, the scene's
# cull and the sonar's view of objects, against analytic answers.
mbemu_add_test(test_objects
  SOURCES test_shapes.cpp test_placement.cpp test_objects_sonar.cpp
  LIBS mbemu::sim mbemu::geo mbemu::core)
