# Catch2 2.13 (Debian): one shared main, one test executable per area, tests discovered by CTest.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(mbemu_test_main OBJECT test_main.cpp)
target_link_libraries(mbemu_test_main PUBLIC Catch2::Catch2)

# Real data: the copies shipped in the repository (data/), and ../shared/data where present.
set(MBEMU_REPO_DATA_DIR "${PROJECT_SOURCE_DIR}/data")
set(MBEMU_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

# mbemu_add_test(NAME SOURCES ... LIBS ...): a Catch2 executable registered with CTest.
function(mbemu_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:mbemu_test_main>)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} Catch2::Catch2 mbemu_warnings mbemu_opt)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MBEMU_REPO_DATA_DIR="${MBEMU_REPO_DATA_DIR}"
    MBEMU_SHARED_DATA_DIR="${MBEMU_SHARED_DATA_DIR}"
    MBEMU_BUILD_DIR="${PROJECT_BINARY_DIR}")
  # Under the sanitizers: Debian's libproj (through GDAL) frees with free() what it allocated
  # with new, which ASan reports in every terrain test; that is not our code.
  set(env "")
  if(MBEMU_SANITIZE)
    set(env ENVIRONMENT "ASAN_OPTIONS=alloc_dealloc_mismatch=0")
  endif()
  # A test that prints tests/skip.hpp's marker is reported SKIPPED.
  catch_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES SKIP_REGULAR_EXPRESSION "MBEMU-SKIPPED:" ${env})
endfunction()

# Each area's tests live in a folder mirroring the source tree.
foreach(dir model core geo sim objects protocols drivers daemon web tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
