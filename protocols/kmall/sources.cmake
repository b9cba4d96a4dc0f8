# KMALL (SIS 5): framing, encoders, decoders, UDP partitioning, the Codec.
list(APPEND MBEMU_PROTOCOLS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/skm_batcher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/partition.cpp
  ${CMAKE_CURRENT_LIST_DIR}/water_column.cpp
  ${CMAKE_CURRENT_LIST_DIR}/udp_sender.cpp
  ${CMAKE_CURRENT_LIST_DIR}/codec.cpp)
