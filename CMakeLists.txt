cmake_minimum_required(VERSION 3.25)
project(mbemu VERSION 0.1.0 LANGUAGES CXX)

# Build options. CI turns MBEMU_WERROR on; developers may turn on the sanitizers.
option(MBEMU_WERROR "Treat compiler warnings as errors" OFF)
option(MBEMU_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MBEMU_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
option(MBEMU_TESTS "Build the Catch2 test suite" ON)
option(MBEMU_FUZZ "Build the libFuzzer targets (clang only; see tools/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(MBEMU_CCACHE ccache)
if(MBEMU_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MBEMU_CCACHE})
endif()

include(GNUInstallDirs)  # CMAKE_INSTALL_*DIR: the sim's installed-preset lookup, installation
include(cmake/mbemu_targets.cmake)
include(cmake/mbemu_deps.cmake)

# One static library per folder, in dependency order.
add_subdirectory(src/model)
add_subdirectory(src/core)
add_subdirectory(src/geo)
add_subdirectory(src/sim)
add_subdirectory(drivers)
add_subdirectory(protocols)
add_subdirectory(src/daemon)
add_subdirectory(src/web)
add_subdirectory(tools)

if(MBEMU_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Fuzz targets: libFuzzer executables with MBEMU_FUZZ, else their corpus replays as CTest tests.
if(MBEMU_FUZZ OR MBEMU_TESTS)
  add_subdirectory(fuzz)
endif()

# cmake --install and the .deb (docs/install.md).
include(cmake/mbemu_install.cmake)
