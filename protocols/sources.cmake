list(APPEND MBEMU_PROTOCOLS_SOURCES ${CMAKE_CURRENT_LIST_DIR}/codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/swath_reference.cpp
  ${CMAKE_CURRENT_LIST_DIR}/udp_destination.cpp)
