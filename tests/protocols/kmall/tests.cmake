# KMALL codec tests (included from tests/protocols/CMakeLists.txt).
mbemu_add_test(test_protocols_kmall
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/test_real_samples.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_roundtrip.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_partition.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_fuzz.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_udp.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_swaths.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_skm_batching.cpp
  LIBS mbemu::protocols)
