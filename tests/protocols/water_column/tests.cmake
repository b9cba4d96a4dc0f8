# Water-column codec tests across the three formats (included from tests/protocols/CMakeLists.txt).
mbemu_add_test(test_protocols_water_column
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_water_column_codecs.cpp
  LIBS mbemu::protocols)
# Independent readers (MB-System, kmall.py, pyread7k from ../shared/tools) on water-column
# recordings; each case SKIPPED where its reader is absent.
mbemu_add_test(test_protocols_water_column_readers
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_water_column_readers.cpp
  LIBS mbemu::protocols)
add_dependencies(test_protocols_water_column_readers mbemu)  # the convert case runs the tool
