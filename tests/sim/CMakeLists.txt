mbemu_add_test(test_sim
  SOURCES test_frames.cpp test_nav_buffer.cpp test_error_model.cpp test_acoustics.cpp
          test_preset.cpp test_sonar.cpp test_steady_state.cpp
  LIBS mbemu::sim)
