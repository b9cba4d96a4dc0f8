mbemu_add_test(test_daemon
  SOURCES
    test_scheduler.cpp
    test_config.cpp
  LIBS mbemu::daemon)
