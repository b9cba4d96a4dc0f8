# Kongsberg .all codec tests (included from tests/protocols/CMakeLists.txt).
mbemu_add_test(test_protocols_all
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/test_all_sample.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_roundtrip.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_fuzz.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_udp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_convert.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_alloc.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_all_seabed_image.cpp
  LIBS mbemu::protocols)
