# drivers/ source list (explicit; no GLOB).
list(APPEND MBEMU_DRIVERS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/nmea.cpp
  ${CMAKE_CURRENT_LIST_DIR}/attitude_binary.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lexer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/time_gate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_generator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/transports.cpp
  ${CMAKE_CURRENT_LIST_DIR}/kongsberg_svp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/kctrl_command.cpp
)
