mbemu_add_test(test_geo SOURCES test_terrain.cpp test_svp_file.cpp
  LIBS mbemu::geo GDAL::GDAL mbemu_geographiclib)
