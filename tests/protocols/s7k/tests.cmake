# Teledyne 7k / s7k codec tests (included by tests/protocols/CMakeLists.txt).
mbemu_add_test(test_protocols_s7k
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/test_frame.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_records.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_server.cpp
  LIBS mbemu::protocols)
