mbemu_add_test(test_drivers
  SOURCES test_parsers.cpp test_lexer.cpp test_nav_log.cpp test_nav_generator.cpp test_transports.cpp
    test_nav_time.cpp
    test_kongsberg_text.cpp
  LIBS mbemu::drivers ZLIB::ZLIB)
