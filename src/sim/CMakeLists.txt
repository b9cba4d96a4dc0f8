# The sonar simulation. Source list: sources.cmake.
set(MBEMU_SIM_SOURCES)
include(sources.cmake OPTIONAL)
mbemu_library(sim SOURCES ${MBEMU_SIM_SOURCES}
  PUBLIC_DEPS mbemu::model mbemu::core mbemu::geo PRIVATE_DEPS yaml-cpp mbemu_geographiclib)
