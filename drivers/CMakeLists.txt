# Inputs: transports and parsers; the Modbus control plane. Source list: sources.cmake.
set(MBEMU_DRIVERS_SOURCES)
include(sources.cmake OPTIONAL)
mbemu_library(drivers SOURCES ${MBEMU_DRIVERS_SOURCES}
  PUBLIC_DEPS mbemu::model Boost::boost Threads::Threads PRIVATE_DEPS mbemu_modbus ZLIB::ZLIB)
