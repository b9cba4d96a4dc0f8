# Protocol codec tests: one executable per format (test_protocols_<fmt>), each registered by the
# format's own tests.cmake so that the three codec folders stay independent.
foreach(fmt kmall all s7k water_column)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${fmt}/tests.cmake OPTIONAL)
endforeach()
# MB-System reading mbemu's recordings (skips where MB-System is not installed).
include(${CMAKE_CURRENT_SOURCE_DIR}/interop/tests.cmake OPTIONAL)

# `mbemu convert` / `mbemu decode` end to end across the three codecs (runs the built tool).
mbemu_add_test(test_protocols_convert SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_convert.cpp
  LIBS mbemu::protocols)
add_dependencies(test_protocols_convert mbemu)
