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
# Benchmark of pings over the wreck (not a test: timings never go into tests).
add_executable(bench_objects bench_objects.cpp)
target_link_libraries(bench_objects PRIVATE mbemu::sim mbemu_warnings mbemu_opt)
target_include_directories(bench_objects PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_objects PRIVATE MBEMU_REPO_DATA_DIR="${MBEMU_REPO_DATA_DIR}")
