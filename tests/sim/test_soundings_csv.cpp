#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "src/sim/soundings_csv.hpp"

using namespace mbemu;

namespace {
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) f.push_back(cur);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}
}  // namespace

TEST_CASE("soundings.csv has its exact header and one row per beam", "[sim]") {
  CHECK(sim::kSoundingsCsvHeader ==
        "ping,beam,t_utc_s,valid,reason,lat_deg,lon_deg,x_m,y_m,z_m,true_x_m,true_y_m,true_z_m,"
        "twtt_s,beam_angle_deg,reflectivity_db");
  model::Ping ping;
  ping.ping_counter = 17;
  ping.t_utc_ns = 1'700'000'000'123'456'789LL;
  ping.lat_deg = 45.5;
  ping.lon_deg = -60.25;
  model::Sounding a;
  a.beam_index = 0;
  a.x_m = 1.25F;
  a.y_m = -30.5F;
  a.z_m = 100.125F;
  a.delta_lat_deg = 0.0F;
  a.delta_lon_deg = -0.5F;
  a.twtt_s = 0.25F;
  a.beam_angle_re_vertical_deg = -20.0F;
  a.reflectivity_db = -31.5F;
  model::Sounding b;
  b.beam_index = 1;
  b.invalid_reason = model::InvalidReason::hole;
  b.detection_type = model::DetectionType::rejected;
  b.beam_angle_re_vertical_deg = 20.0F;
  ping.soundings = {a, b};
  std::vector<sim::BeamTruth> truth(2);
  truth[0].valid = true;
  truth[0].p_surface = Eigen::Vector3d(1.0, -30.0, 100.0);
  std::string out;
  sim::append_soundings_csv(ping, truth, out);
  std::istringstream lines(out);
  std::string l0, l1, l2;
  REQUIRE(std::getline(lines, l0));
  REQUIRE(std::getline(lines, l1));
  CHECK_FALSE(std::getline(lines, l2));
  const auto f0 = fields(l0);
  const auto f1 = fields(l1);
  REQUIRE(f0.size() == 16);
  REQUIRE(f1.size() == 16);
  CHECK(f0[0] == "17");
  CHECK(f0[2] == "1700000000.123456");
  CHECK(f0[3] == "1");
  CHECK(f0[4] == "none");
  CHECK(f0[5] == "45.500000000");
  CHECK(f0[6] == "-60.750000000");
  CHECK(f0[7] == "1.2500");
  CHECK(f0[9] == "100.1250");
  CHECK(f0[12] == "100.0000");
  CHECK(f0[13] == "0.2500000");
  CHECK(f0[14] == "-20.000");
  CHECK(f0[15] == "-31.50");
  CHECK(f1[3] == "0");
  CHECK(f1[4] == "hole");
  CHECK(f1[9].empty());
  CHECK(f1[12].empty());
  CHECK(f1[14] == "20.000");
  CHECK(f1[15].empty());
}
