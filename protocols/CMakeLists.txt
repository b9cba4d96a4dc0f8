# Vendor datagrams: kmall/, all/, s7k/ (each lists its sources in its sources.cmake) and the
# shared byte-level helpers and output transports here (sources.cmake).
set(MBEMU_PROTOCOLS_SOURCES)
include(sources.cmake OPTIONAL)
include(kmall/sources.cmake OPTIONAL)
include(all/sources.cmake OPTIONAL)
include(s7k/sources.cmake OPTIONAL)
mbemu_library(protocols SOURCES ${MBEMU_PROTOCOLS_SOURCES}
  PUBLIC_DEPS mbemu::model Boost::boost Threads::Threads)
