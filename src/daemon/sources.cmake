# mbemud: the library (everything but main) and the executable.
set(MBEMU_DAEMON_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scheduler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/control.cpp
  ${CMAKE_CURRENT_LIST_DIR}/modbus_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ping_worker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/realtime.cpp
  ${CMAKE_CURRENT_LIST_DIR}/timing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clock_discipline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/control_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/status.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_fanout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ping_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon.cpp
  ${CMAKE_CURRENT_LIST_DIR}/outputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/recording_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_control.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sim_engine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/inputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/udp_text_port.cpp
  ${CMAKE_CURRENT_LIST_DIR}/kcontroller.cpp
  ${CMAKE_CURRENT_LIST_DIR}/svp_sources.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mbemud.cpp
)
mbemu_library(daemon SOURCES ${MBEMU_DAEMON_SOURCES}
  PUBLIC_DEPS mbemu::sim mbemu::drivers mbemu::protocols mbemu::geo yaml-cpp Boost::boost
    Threads::Threads
  PRIVATE_DEPS mbemu_modbus)

add_executable(mbemud ${CMAKE_CURRENT_LIST_DIR}/main.cpp)
target_link_libraries(mbemud PRIVATE mbemu::daemon mbemu::web mbemu_warnings mbemu_opt)
set_target_properties(mbemud PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
