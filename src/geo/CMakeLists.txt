# Geodesy and environment loading: local frames (GeographicLib), terrain rasters (GDAL),
# SVP files. Source list: sources.cmake.
set(MBEMU_GEO_SOURCES)
include(sources.cmake OPTIONAL)
mbemu_library(geo SOURCES ${MBEMU_GEO_SOURCES}
  PUBLIC_DEPS mbemu::core mbemu::model PRIVATE_DEPS GDAL::GDAL mbemu_geographiclib assimp::assimp)
