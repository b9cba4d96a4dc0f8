mbemu_add_test(test_daemon
  SOURCES
    test_scheduler.cpp
    test_config.cpp
    test_realtime.cpp
    test_modbus.cpp
    test_daemon_sim.cpp
    test_end_to_end.cpp
    test_svp_sources.cpp
    test_recording.cpp
    test_recording_writer.cpp
    test_log.cpp
    test_multicast.cpp
    test_clock.cpp
    test_pps.cpp
    test_mbsystem_7k.cpp
    test_clock_discipline.cpp
    test_control_model.cpp
    test_daemon_parts.cpp
    test_nav_inputs.cpp
    test_kcontroller.cpp
    test_control_plane.cpp
    test_water_column_outputs.cpp
    test_water_column_switch.cpp
  LIBS mbemu::daemon mbemu_modbus)
add_dependencies(test_daemon mbemud)  # the SIGTERM test runs the executable
add_dependencies(test_daemon mbemu)   # test_control_plane runs `mbemu decode`
target_compile_definitions(test_daemon PRIVATE MBEMU_TOOL="$<TARGET_FILE:mbemu>")
