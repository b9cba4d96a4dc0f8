// mbemu trace --objects: independent reference checks can include objects.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/objects/objects_fixtures.hpp"

namespace fs = std::filesystem;

TEST_CASE("mbemu trace --objects hits a box on a flat seabed and names it", "[tools]") {
  const fs::path dir = mbemu::test::temp_dir("mbemu-trace-objects");
  // 100 m deep, 50 x 50 cells of 10 m, UTM 32N (EPSG:32632) from northing 6000000, easting 500000.
  {
    std::ofstream asc(dir / "flat.asc");
    asc << "ncols 50\nnrows 50\nxllcorner 500000\nyllcorner 6000000\ncellsize 10\n";
    for (int r = 0; r < 50; ++r) {
      for (int c = 0; c < 50; ++c) asc << "-100 ";
      asc << '\n';
    }
    std::ofstream(dir / "flat.prj")
        << R"(PROJCS["WGS 84 / UTM zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",)"
           R"(6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],)"
           R"(PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],)"
           R"(PARAMETER["central_meridian",9],PARAMETER["scale_factor",0.9996],)"
           R"(PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1]])";
    std::ofstream(dir / "iso.csv") << "depth_m,speed_m_s\n0,1500\n200,1500\n";
    std::ofstream(dir / "objects.yaml")
        << "scene:\n  objects:\n"
           "    - {name: c1, box_m: [20, 10, 4], x_north_m: 6000250, y_east_m: 500250}\n";
    std::ofstream(dir / "rays.csv") << "id,x0,y0,z0,dx,dy,dz\n"
                                       "on,6000250,500250,5,0,0,1\n"
                                       "beside,6000250,500300,5,0,0,1\n";
  }
  const std::string cmd = std::string(MBEMU_TOOL) + " trace --terrain " + (dir / "flat.asc").string() +
                          " --svp " + (dir / "iso.csv").string() + " --rays " +
                          (dir / "rays.csv").string() + " --objects " +
                          (dir / "objects.yaml").string() + " --out " + (dir / "out.csv").string() +
                          " 2> " + (dir / "err.txt").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(dir / "out.csv");
  std::string header, on, beside;
  std::getline(in, header);
  std::getline(in, on);
  std::getline(in, beside);
  CHECK(header == "id,hit,x,y,z,t_oneway_s,path_m,theta_deg,object");
  CHECK_THAT(on, Catch::StartsWith("on,1,6000250.000000,500250.000000,96.000000,"));
  CHECK_THAT(on, Catch::EndsWith(",c1"));
  CHECK_THAT(beside, Catch::StartsWith("beside,1,6000250.000000,500300.000000,100.000000,"));
  CHECK_THAT(beside, Catch::EndsWith(","));
  fs::remove_all(dir);
}
