# mbemud: the library (everything but main) and the executable.
set(MBEMU_DAEMON_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scheduler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/control.cpp
  ${CMAKE_CURRENT_LIST_DIR}/modbus_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ping_worker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/timing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon.cpp
)
mbemu_library(daemon SOURCES ${MBEMU_DAEMON_SOURCES}
  PUBLIC_DEPS mbemu::sim mbemu::drivers mbemu::protocols mbemu::geo yaml-cpp Boost::boost
    Threads::Threads
  PRIVATE_DEPS mbemu_modbus)
