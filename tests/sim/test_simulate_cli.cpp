// End to end: `mbemu simulate` on a planned line over synthetic flat terrain writes
// soundings.csv (exact header, one row per beam per ping, depths of a flat seabed) and a .kmall
// file whose pings decode to the same soundings.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "src/sim/soundings_csv.hpp"

namespace fs = std::filesystem;
using namespace mbemu;

TEST_CASE("mbemu simulate writes soundings.csv and a decodable .kmall of the same pings",
          "[sim][tools]") {
  const fs::path exe = fs::path(MBEMU_BUILD_DIR) / "mbemu";
  REQUIRE(fs::exists(exe));
  const fs::path out =
      fs::temp_directory_path() / ("mbemu_test_simulate_cli-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const fs::path config = fs::path(MBEMU_REPO_DATA_DIR) / ".." / "config" / "sim-example.yaml";
  const std::string cmd = exe.string() + " simulate --config " + config.string() +
                          " --nav 'plan:45.0,-60.0;45.003,-60.0;speed_m_s=3' --terrain synthetic:flat:40" +
                          " --out " + out.string() + " --pings 6 --formats kmall --seed 5 > " +
                          (out.string() + ".log") + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);

  std::ifstream csv(out / "soundings.csv");
  std::string header;
  REQUIRE(std::getline(csv, header));
  CHECK(header == sim::kSoundingsCsvHeader);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(csv, line);) {
    std::vector<std::string> f;
    std::string cur;
    std::istringstream in(line);
    while (std::getline(in, cur, ',')) f.push_back(cur);
    rows.push_back(f);
  }
  REQUIRE(rows.size() == 6 * 400);  // EM 2040: 400 beams per swath, one row per beam per ping
  std::size_t valid = 0;
  for (const auto& r : rows) {
    if (r[3] != "1") continue;
    ++valid;
    // Flat seabed at 40 m; the reference point 0.5 m below the waterline; errors of the example
    // config (cm-level noise) allowed.
    CHECK(std::stod(r[9]) == Approx(39.5).margin(0.3));
    CHECK(std::stod(r[12]) == Approx(39.5).margin(0.15));
  }
  CHECK(valid > rows.size() * 9 / 10);

  // The .kmall: six #MRZ pings whose soundings match the CSV rows (float precision).
  std::ifstream k(out / "line.kmall", std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(k)), std::istreambuf_iterator<char>());
  std::vector<model::Ping> pings;
  protocols::kmall_codec().decode(bytes, [&](const protocols::Decoded& d) {
    if (const auto* p = std::get_if<model::Ping>(&d.record)) pings.push_back(*p);
  });
  REQUIRE(pings.size() == 6);
  for (std::size_t i = 0; i < pings.size(); ++i) {
    REQUIRE(pings[i].soundings.size() == 400);
    for (std::size_t b = 0; b < 400; b += 37) {
      const auto& r = rows[i * 400 + b];
      const model::Sounding& s = pings[i].soundings[b];
      CHECK((r[3] == "1") == s.valid());
      if (r[3] == "1") CHECK(static_cast<double>(s.z_m) == Approx(std::stod(r[9])).margin(1e-3));
    }
  }
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

TEST_CASE("mbemu simulate is deterministic for a seed, byte for byte", "[sim][tools]") {
  const fs::path exe = fs::path(MBEMU_BUILD_DIR) / "mbemu";
  REQUIRE(fs::exists(exe));
  const fs::path config = fs::path(MBEMU_REPO_DATA_DIR) / ".." / "config" / "sim-example.yaml";
  const auto run = [&](const std::string& tag, int seed) {
    const fs::path out = fs::temp_directory_path() / ("mbemu_test_simulate_det_" + tag);
    fs::remove_all(out);
    const std::string cmd = exe.string() + " simulate --config " + config.string() +
                            " --nav 'plan:45.0,-60.0;45.003,-60.0;speed_m_s=3;roll_deg=3'" +
                            " --terrain synthetic:rough:40:4:9 --out " + out.string() +
                            " --pings 4 --formats none --seed " + std::to_string(seed) + " > /dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream in(out / "soundings.csv", std::ios::binary);
    std::ostringstream text_stream;
    text_stream << in.rdbuf();
    const std::string text = text_stream.str();
    fs::remove_all(out);
    return text;
  };
  const std::string a = run("a", 3), b = run("b", 3), c = run("c", 4);
  REQUIRE(a.size() > 1000);
  CHECK(a == b);
  CHECK(a != c);
}
