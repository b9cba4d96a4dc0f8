# Teledyne 7k / s7k: framing, records, .s7k files and the codec, the 7k sonar TCP server.
list(APPEND MBEMU_PROTOCOLS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/records.cpp
  ${CMAKE_CURRENT_LIST_DIR}/water_column.cpp
  ${CMAKE_CURRENT_LIST_DIR}/codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/server.cpp)
