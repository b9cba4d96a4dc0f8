# Interoperability of mbemu's recordings with MB-System (mbinfo, mblist), included from
# tests/protocols/CMakeLists.txt. The checks are reported SKIPPED where MB-System is not found.
mbemu_add_test(test_protocols_interop
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interop_mbsystem.cpp
  LIBS mbemu::protocols)
add_dependencies(test_protocols_interop mbemu)
