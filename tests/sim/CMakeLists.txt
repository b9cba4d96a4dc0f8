mbemu_add_test(test_sim
  SOURCES test_frames.cpp test_nav_buffer.cpp test_error_model.cpp test_acoustics.cpp
          test_preset.cpp test_sonar.cpp test_steady_state.cpp
          test_soundings_csv.cpp test_water_column.cpp
  LIBS mbemu::sim mbemu::protocols)
# End to end through the mbemu tool (a separate executable: it needs the whole tool built).
mbemu_add_test(test_sim_cli SOURCES test_simulate_cli.cpp test_seabed_image.cpp LIBS mbemu::sim mbemu::protocols)
add_dependencies(test_sim_cli mbemu)

# Benchmark of the ping simulation (not a test: timings never go into tests).
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE mbemu::sim mbemu_warnings mbemu_opt)
target_include_directories(bench_sim PRIVATE ${PROJECT_SOURCE_DIR})
