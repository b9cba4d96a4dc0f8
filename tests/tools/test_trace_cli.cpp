#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_data.hpp"

namespace fs = std::filesystem;

namespace {

// One directory per test process: CTest runs the test cases of this file in parallel, and a
// shared directory let two of them overwrite each other's err.txt.
fs::path work_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("mbemu_test_tools-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Runs the mbemu tool with arguments; returns its exit status; stderr goes to err_file.
int run_tool(const std::string& args, const fs::path& err_file) {
  const std::string cmd = std::string(MBEMU_TOOL) + " " + args + " > /dev/null 2> " + err_file.string();
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct OutRow {
  int hit = 0;
  double x = 0, y = 0, z = 0, t = 0, path = 0, theta_deg = 0;
};

std::map<std::string, OutRow> read_output(const fs::path& p, std::string* header = nullptr) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  std::map<std::string, OutRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    while (f.size() < 8) f.emplace_back();
    OutRow r;
    r.hit = std::stoi(f[1]);
    if (r.hit == 1) {
      r.x = std::stod(f[2]);
      r.y = std::stod(f[3]);
      r.z = std::stod(f[4]);
      r.t = std::stod(f[5]);
      r.path = std::stod(f[6]);
      r.theta_deg = std::stod(f[7]);
    } else {
      CHECK(f[2].empty());  // no fake values for a miss
    }
    rows[f[0]] = r;
  }
  return rows;
}

// A flat seabed 100 m deep as an ESRI ASCII grid (elevation -100) in UTM 32N, 50 x 50 cells of 10 m.
fs::path write_flat_grid(const fs::path& dir) {
  const fs::path asc = dir / "flat.asc";
  std::ofstream out(asc);
  out << "ncols 50\nnrows 50\nxllcorner 500000\nyllcorner 6000000\ncellsize 10\nNODATA_value -9999\n";
  for (int r = 0; r < 50; ++r) {
    for (int c = 0; c < 50; ++c) out << (r == 10 && c == 40 ? "-9999" : "-100") << ' ';
    out << '\n';
  }
  std::ofstream prj(dir / "flat.prj");
  prj << R"(PROJCS["WGS 84 / UTM zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",9],PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1],AXIS["Easting",EAST],AXIS["Northing",NORTH]])";
  return asc;
}

}  // namespace

TEST_CASE("mbemu trace gives straight-ray answers over a flat seabed in isovelocity water", "[tools]") {
  const fs::path dir = work_dir();
  const fs::path grid = write_flat_grid(dir);
  {
    std::ofstream svp(dir / "iso.csv");
    svp << "depth_m,speed_m_s\n0,1500\n200,1500\n";
    std::ofstream rays(dir / "rays.csv");
    rays << "id,x0,y0,z0,dx,dy,dz\n";
    // Rays from the grid's centre (northing 6000250, easting 500250) at 5 m depth.
    for (int deg = 0; deg <= 60; deg += 15) {
      const double th = deg * M_PI / 180.0;
      rays << "a" << deg << ",6000250,500250,5," << std::sin(th) << ",0," << std::cos(th) << '\n';
      rays << "e" << deg << ",6000250,500250,5,0," << 2 * std::sin(th) << ',' << 2 * std::cos(th) << '\n';
    }
    rays << "off,6000250,500250,5,1,0,0.01\n";    // nearly horizontal: leaves the grid
    rays << "hole,6000395,500405,5,0,0,1\n";      // straight down onto the no-data node (row 10, column 40)
  }
  for (const char* method : {"hasrm", "dasrm", "bvh"}) {
    SECTION(method) {
      const fs::path out = dir / (std::string("out_") + method + ".csv");
      const int rc = run_tool("trace --terrain " + grid.string() + " --svp " + (dir / "iso.csv").string() +
                                  " --rays " + (dir / "rays.csv").string() + " --method " + method +
                                  " --out " + out.string(),
                              dir / "err.txt");
      INFO(slurp(dir / "err.txt"));
      REQUIRE(rc == 0);
      std::string header;
      const auto rows = read_output(out, &header);
      CHECK(header == "id,hit,x,y,z,t_oneway_s,path_m,theta_deg");
      const double tol_m = std::string(method) == "bvh" ? 0.05 : 0.01;
      for (int deg = 0; deg <= 60; deg += 15) {
        const double th = deg * M_PI / 180.0;
        const double range_m = 95.0 / std::cos(th);
        const OutRow& a = rows.at("a" + std::to_string(deg));
        const OutRow& e = rows.at("e" + std::to_string(deg));
        REQUIRE(a.hit == 1);
        REQUIRE(e.hit == 1);
        CHECK(a.x == Approx(6000250.0 + 95.0 * std::tan(th)).margin(tol_m));
        CHECK(a.y == Approx(500250.0).margin(tol_m));
        CHECK(e.y == Approx(500250.0 + 95.0 * std::tan(th)).margin(tol_m));
        CHECK(a.z == Approx(100.0).margin(tol_m));
        CHECK(a.path == Approx(range_m).margin(tol_m));
        CHECK(a.t == Approx(range_m / 1500.0).epsilon(1e-5));
        CHECK(a.theta_deg == Approx(deg).margin(1e-6));
      }
      CHECK(rows.at("off").hit == 0);
      CHECK(rows.at("hole").hit == 0);
    }
  }
}

TEST_CASE("mbemu trace fans over the real BAG survey with holes: hits lie on its 51-53 m seabed", "[tools]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const fs::path dir = work_dir();
  {
    std::ofstream svp(dir / "bering.csv");
    svp << "depth_m,speed_m_s\n0,1462\n15,1457\n30,1447.2\n100,1447.5\n";
    std::ofstream rays(dir / "bag_rays.csv");
    rays << "id,x0,y0,z0,dx,dy,dz\n";
    // A 120-degree fan across track from the survey's centre (gdalinfo: 621859.873 E, 7245026.912 N).
    for (int k = 0; k < 121; ++k) {
      const double th = (-60.0 + k) * M_PI / 180.0;
      rays << k << ",7245026.9,621859.9,3,0," << std::sin(th) << ',' << std::cos(th) << '\n';
    }
  }
  const fs::path out = dir / "bag_out.csv";
  const int rc = run_tool("trace --terrain " + bag.string() + " --svp " + (dir / "bering.csv").string() +
                              " --rays " + (dir / "bag_rays.csv").string() + " --out " + out.string(),
                          dir / "err.txt");
  INFO(slurp(dir / "err.txt"));
  REQUIRE(rc == 0);
  const auto rows = read_output(out);
  REQUIRE(rows.size() == 121);
  int hits = 0;
  for (const auto& [id, r] : rows) {
    if (r.hit != 1) continue;
    ++hits;
    CHECK(r.z >= 50.98);
    CHECK(r.z <= 52.96);
  }
  // The survey has holes and an irregular outline: some, but not all, beams find the seabed.
  CHECK(hits > 10);
  CHECK(hits <= 121);
}

TEST_CASE("mbemu trace rejects bad arguments and bad files with a clear message and status", "[tools]") {
  const fs::path dir = work_dir();
  const fs::path grid = write_flat_grid(dir);
  std::ofstream(dir / "iso.csv") << "depth_m,speed_m_s\n0,1500\n200,1500\n";
  std::ofstream(dir / "bad_rays.csv") << "id,x0,y0,z0,dx,dy,dz\n1,6000250,500250,5,0,0,1\n2,6000250,500250,5,0,0,-1\n";
  const fs::path err = dir / "err.txt";
  CHECK(run_tool("trace --terrain " + grid.string() + " --svp " + (dir / "iso.csv").string(), err) == 2);
  CHECK(slurp(err).find("--rays") != std::string::npos);
  CHECK(run_tool("trace --terrain " + grid.string() + " --svp " + (dir / "iso.csv").string() + " --rays " +
                     (dir / "bad_rays.csv").string(), err) == 1);
  CHECK(slurp(err).find("bad_rays.csv:3") != std::string::npos);
  CHECK(run_tool("trace --terrain " + grid.string() + " --svp " + (dir / "iso.csv").string() + " --rays " +
                     (dir / "bad_rays.csv").string() + " --method nope", err) == 2);
  CHECK(slurp(err).find("--method") != std::string::npos);
  CHECK(run_tool("trace --terrain /nonexistent.tif --svp x --rays y", err) == 1);
  CHECK(slurp(err).find("/nonexistent.tif") != std::string::npos);
  CHECK(run_tool("frobnicate", err) == 2);
}

TEST_CASE("mbemu convert to .s7k completes the file: its 7200 header points at the closing 7300", "[tools]") {
  MBEMU_REQUIRE_DATA(kmall, "vendor/em2040_MRZ_versionH.kmall");
  const fs::path dir = work_dir();
  const fs::path out = dir / "converted.s7k";
  REQUIRE(run_tool("convert " + kmall.string() + " " + out.string(), dir / "err.txt") == 0);
  std::ifstream in(out, std::ios::binary);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto u32 = [&](std::size_t at) {
    REQUIRE(at + 4 <= b.size());
    return static_cast<std::uint32_t>(b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24);
  };
  // 7k DFD: data record frame field "record type" at byte 32, "optional data offset" at byte 12;
  // the 7200's optional data is {u32 catalogue size, u64 catalogue offset}.
  REQUIRE(u32(32) == 7200U);
  const std::uint32_t od = u32(12);
  REQUIRE(od > 0);
  const std::uint32_t cat_size = u32(od);
  const std::uint64_t cat_offset = u32(od + 4) | static_cast<std::uint64_t>(u32(od + 8)) << 32;
  REQUIRE(cat_offset + cat_size == b.size());  // the catalogue is the last record
  CHECK(u32(static_cast<std::size_t>(cat_offset) + 32) == 7300U);
  CHECK(u32(static_cast<std::size_t>(cat_offset) + 8) == cat_size);  // its own size field
}
