# Protocol codec tests: one executable per format (test_protocols_<fmt>), each registered by the
# format's own tests.cmake so that the three codec folders stay independent.
foreach(fmt kmall all s7k)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${fmt}/tests.cmake OPTIONAL)
endforeach()
