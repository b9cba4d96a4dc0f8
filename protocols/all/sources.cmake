# Kongsberg EM .all (SIS 4): framing, datagram encoders/decoders, recording codec, UDP output.
list(APPEND MBEMU_PROTOCOLS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/install_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/datagrams.cpp
  ${CMAKE_CURRENT_LIST_DIR}/water_column.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/record_encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/udp_sender.cpp)
