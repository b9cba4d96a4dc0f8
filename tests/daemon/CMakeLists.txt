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
    test_multicast.cpp
    test_clock.cpp
    test_pps.cpp
    test_kcontroller.cpp
  LIBS mbemu::daemon mbemu_modbus)
add_dependencies(test_daemon mbemud)  # the SIGTERM test runs the executable
