# Third-party dependencies, all from Debian 12 packages (tools/setup.sh installs them).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GDAL REQUIRED)
find_package(nanoflann REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(assimp REQUIRED)  # object meshes (src/geo/mesh_file.cpp)
# Intel Embree 3 (libembree-dev): the `embree` tracing method, a peer for the benchmarks. Optional
# (the method is built only when found); tools/setup.sh installs it, so CI always has it.
find_package(embree 3 QUIET)
set(MBEMU_HAVE_EMBREE ${embree_FOUND})

# GeographicLib ships a find module outside CMake's default module path on Debian.
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geodesic.hpp REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY NAMES Geographic GeographicLib REQUIRED)
add_library(mbemu_geographiclib INTERFACE)
target_include_directories(mbemu_geographiclib SYSTEM INTERFACE ${GEOGRAPHICLIB_INCLUDE_DIR})
target_link_libraries(mbemu_geographiclib INTERFACE ${GEOGRAPHICLIB_LIBRARY})

find_path(MODBUS_INCLUDE_DIR modbus.h PATH_SUFFIXES modbus REQUIRED)
find_library(MODBUS_LIBRARY modbus REQUIRED)
add_library(mbemu_modbus INTERFACE)
target_include_directories(mbemu_modbus SYSTEM INTERFACE ${MODBUS_INCLUDE_DIR})
target_link_libraries(mbemu_modbus INTERFACE ${MODBUS_LIBRARY})
