mbemu_add_test(test_daemon
  SOURCES
    test_scheduler.cpp
    test_config.cpp
    test_modbus.cpp
    test_daemon_sim.cpp
  LIBS mbemu::daemon mbemu_modbus)
