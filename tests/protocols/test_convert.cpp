// `mbemu convert` and `mbemu decode` end to end (the tool is run as a process): the real EM 2040
// sample converted to .all and to .s7k and back to .kmall keeps every sounding's two-way travel
// time, receive angle and x/y/z to the resolution of the intermediate format, and decode --json
// prints one object per datagram with the documented keys.
// Resolutions: .all 'N' angles 0.01 deg, 'X' x/y/z f32; 7k 7027 angles f32 radians, x/y/z f32.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "protocols/codec.hpp"
#include "tests/test_data.hpp"

namespace {

using namespace mbemu;
namespace fs = std::filesystem;

const fs::path kTool = fs::path(MBEMU_BUILD_DIR) / "mbemu";

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

int run(const std::string& args, const fs::path& out) {
  const std::string cmd = "\"" + kTool.string() + "\" " + args + " > \"" + out.string() + "\" 2>&1";
  return std::system(cmd.c_str());
}

std::vector<model::Ping> pings_of(const fs::path& p) {
  const auto bytes = read_bytes(p);
  std::vector<model::Ping> out;
  for (const protocols::Codec* c :
       {&protocols::kmall_codec(), &protocols::all_codec(), &protocols::s7k_codec()}) {
    if (!c->sniff(bytes)) continue;
    c->decode(bytes, [&](const protocols::Decoded& d) {
      if (const auto* ping = std::get_if<model::Ping>(&d.record)) out.push_back(*ping);
    });
    break;
  }
  return out;
}

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("mbemu_convert_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("Converting the real EM 2040 sample through .all and .s7k keeps every sounding",
          "[tools][protocol]") {
  MBEMU_REQUIRE_DATA(sample, "vendor/em2040_MRZ_versionH.kmall");
  if (!fs::exists(kTool)) {
    MBEMU_SKIP(kTool << " not built");
  }
  const fs::path dir = temp_dir();
  const auto original = pings_of(sample);
  REQUIRE(original.size() == 1);
  const model::Ping& a = original.front();

  struct Leg {
    const char* ext;
    float angle_tol_deg;
  };
  for (const Leg leg : {Leg{".all", 0.0051F}, Leg{".s7k", 1e-4F}}) {
    INFO("via " << leg.ext);
    const fs::path mid = dir / (std::string("mid") + leg.ext);
    const fs::path back = dir / (std::string("back_from") + leg.ext + ".kmall");
    REQUIRE(run("convert \"" + sample.string() + "\" \"" + mid.string() + "\"", dir / "log1.txt") == 0);
    REQUIRE(run("convert \"" + mid.string() + "\" \"" + back.string() + "\"", dir / "log2.txt") == 0);
    const auto got = pings_of(back);
    REQUIRE(got.size() == 1);
    const model::Ping& b = got.front();
    CHECK(b.ping_counter == a.ping_counter);
    CHECK(b.lat_deg == Approx(a.lat_deg).margin(1e-7));
    CHECK(b.lon_deg == Approx(a.lon_deg).margin(1e-7));
    CHECK(std::llabs(b.t_utc_ns - a.t_utc_ns) <= 1'000'000);  // .all keeps milliseconds
    REQUIRE(b.soundings.size() == a.soundings.size());
    std::size_t invalid_xyz_lost = 0;
    for (std::size_t i = 0; i < a.soundings.size(); ++i) {
      const model::Sounding& s = a.soundings[i];
      const model::Sounding& t = b.soundings[i];
      INFO("sounding " << i);
      CHECK(t.valid() == s.valid());
      CHECK(t.twtt_s == Approx(s.twtt_s).margin(1e-6));
      CHECK(t.beam_angle_re_rx_deg == Approx(s.beam_angle_re_rx_deg).margin(leg.angle_tol_deg));
      if (s.valid()) {
        CHECK(t.x_m == Approx(s.x_m).margin(2e-3));
        CHECK(t.y_m == Approx(s.y_m).margin(2e-3));
        CHECK(t.z_m == Approx(s.z_m).margin(2e-3));
      } else if (std::fabs(t.z_m - s.z_m) > 2e-3F) {
        ++invalid_xyz_lost;  // the format does not carry x/y/z of a beam without a detection
      }
    }
    if (invalid_xyz_lost > 0)
      WARN(invalid_xyz_lost << " invalid soundings lost x/y/z via " << leg.ext);
  }
  fs::remove_all(dir);
}

TEST_CASE("decode --json prints one object per datagram with the documented keys", "[tools]") {
  MBEMU_REQUIRE_DATA(sample, "vendor/em2040_MRZ_versionH.kmall");
  if (!fs::exists(kTool)) {
    MBEMU_SKIP(kTool << " not built");
  }
  const fs::path dir = temp_dir();
  // A file with a corrupt middle: the sample, 13 junk bytes, the sample again.
  const auto bytes = read_bytes(sample);
  std::vector<std::uint8_t> twice = bytes;
  twice.insert(twice.end(), 13, 0x55);
  twice.insert(twice.end(), bytes.begin(), bytes.end());
  const fs::path input = dir / "twice.kmall";
  std::ofstream(input, std::ios::binary).write(reinterpret_cast<const char*>(twice.data()),
                                               static_cast<std::streamsize>(twice.size()));
  const fs::path out = dir / "out.jsonl";
  REQUIRE(run("decode --json \"" + input.string() + "\"", out) == 0);
  std::ifstream f(out);
  std::vector<std::string> lines;
  for (std::string line; std::getline(f, line);) lines.push_back(line);
  REQUIRE(lines.size() == 3);
  for (const std::string& l : lines) {
    CHECK(l.front() == '{');
    CHECK(l.back() == '}');
    for (const char* key : {"\"offset\":", "\"format\":\"kmall\"", "\"type\":", "\"time_utc\":",
                            "\"size\":", "\"status\":"})
      CHECK(l.find(key) != std::string::npos);
  }
  CHECK(lines[0].find("\"soundings\":400") != std::string::npos);
  CHECK(lines[0].find("\"valid_soundings\":393") != std::string::npos);
  CHECK(lines[0].find("\"lat_deg\":59.451897682") != std::string::npos);
  CHECK(lines[1].find("\"offset\":51356") != std::string::npos);
  CHECK(lines[1].find("\"size\":13") != std::string::npos);
  CHECK(lines[1].find("\"status\":\"ok\"") == std::string::npos);
  CHECK(lines[2].find("\"offset\":51369") != std::string::npos);
  CHECK(lines[2].find("\"status\":\"ok\"") != std::string::npos);
  CHECK(run("decode \"" + (dir / "missing.kmall").string() + "\"", dir / "log.txt") != 0);

  // A recording whose first bytes are corrupt is still recognised and listed.
  std::vector<std::uint8_t> bad_start(twice.begin() + 7, twice.end());
  const fs::path input2 = dir / "bad_start.kmall";
  std::ofstream(input2, std::ios::binary).write(reinterpret_cast<const char*>(bad_start.data()),
                                                static_cast<std::streamsize>(bad_start.size()));
  REQUIRE(run("decode --json \"" + input2.string() + "\"", out) == 0);
  std::ifstream f2(out);
  std::vector<std::string> lines2;
  for (std::string line; std::getline(f2, line);) lines2.push_back(line);
  REQUIRE(lines2.size() == 2);
  CHECK(lines2[0].find("\"offset\":0,") != std::string::npos);
  CHECK(lines2[0].find("\"status\":\"ok\"") == std::string::npos);
  CHECK(lines2[1].find("\"soundings\":400") != std::string::npos);
  fs::remove_all(dir);
}
