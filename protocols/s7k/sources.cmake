# Teledyne 7k / s7k: framing, records, .s7k files and the codec.
list(APPEND MBEMU_PROTOCOLS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/records.cpp
  ${CMAKE_CURRENT_LIST_DIR}/codec.cpp)
