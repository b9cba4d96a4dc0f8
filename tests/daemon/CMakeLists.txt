mbemu_add_test(test_daemon
  SOURCES
    test_scheduler.cpp
  LIBS mbemu::daemon)
