// mbemu simulate --water-column and mbemu plot --water-column end to end: the fans go through
// the codecs (line.kmwcd, line.wcd, 7018 in line.s7k), decode back one per ping with each beam's
// bottom sample at its sounding's range, and plot draws from each of the three file kinds.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

#include "protocols/codec.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kPings = 4;

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<char> chars{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return {chars.begin(), chars.end()};
}

/// The records of type T that a file decodes to (ok datagrams only), in file order.
template <class T>
std::vector<T> decoded(const fs::path& p) {
  const std::vector<std::uint8_t> bytes = file_bytes(p);
  const mbemu::protocols::Codec* codec = mbemu::protocols::detect_codec(bytes);
  std::vector<T> out;
  if (codec == nullptr) return out;
  codec->decode(bytes, [&out](const mbemu::protocols::Decoded& d) {
    if (d.info.status != mbemu::protocols::DecodeStatus::ok) return;
    if (const auto* r = std::get_if<T>(&d.record)) out.push_back(*r);
  });
  return out;
}

/// A simulated line with water column, made once per test process in a directory of its own and
/// removed when the process ends. Empty (no files) when simulate failed.
struct SimulatedLine {
  fs::path dir = fs::temp_directory_path() / ("mbemu_test_wc-" + std::to_string(::getpid()));
  SimulatedLine() {
    fs::remove_all(dir);
    const std::string cmd = std::string(MBEMU_TOOL) + " simulate --config " + MBEMU_SOURCE_DIR +
                            "/config/sim-example.yaml --nav 'plan:45.0,-60.0;45.002,-60.0;speed_m_s=4'"
                            " --terrain synthetic:flat:50 --pings " + std::to_string(kPings) +
                            " --water-column --out " + dir.string() + " > /dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) fs::remove_all(dir);
  }
  ~SimulatedLine() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  SimulatedLine(const SimulatedLine&) = delete;
  SimulatedLine& operator=(const SimulatedLine&) = delete;
};

const fs::path& simulated_line() {
  static const SimulatedLine line;
  return line.dir;
}

}  // namespace

TEST_CASE("simulate --water-column writes one fan per ping through each codec, bottom at the sounding",
          "[tools]") {
  const fs::path& dir = simulated_line();
  REQUIRE(fs::exists(dir / "line.kmall"));
  CHECK_FALSE(fs::exists(dir / "water_column.mbwc"));  // the interim dump is gone
  const std::string recording = GENERATE(as<std::string>{}, "line.kmall", "line.all", "line.s7k");
  const std::string companion = recording == "line.kmall" ? "line.kmwcd"
                                : recording == "line.all" ? "line.wcd"
                                                          : "line.s7k";
  INFO(recording << " with its water column in " << companion);
  REQUIRE(fs::exists(dir / companion));
  const auto pings = decoded<mbemu::model::Ping>(dir / recording);
  const auto fans = decoded<mbemu::model::WaterColumn>(dir / companion);
  REQUIRE(pings.size() == static_cast<std::size_t>(kPings));
  REQUIRE(fans.size() == pings.size());
  if (companion != recording) CHECK(decoded<mbemu::model::WaterColumn>(dir / recording).empty());
  std::size_t compared = 0;
  for (std::size_t k = 0; k < fans.size(); ++k) {
    const mbemu::model::WaterColumn& w = fans[k];
    const mbemu::model::Ping& p = pings[k];
    INFO("ping " << k);
    CHECK(w.ping_counter == p.ping_counter);
    REQUIRE(w.beams.size() == p.soundings.size());
    for (std::size_t b = 0; b < w.beams.size(); ++b) {
      const mbemu::model::Sounding& s = p.soundings[b];
      if (!s.valid() || !(s.twtt_s > 0.0F)) continue;
      INFO("beam " << b << ": twtt " << s.twtt_s << " s, " << w.sample_rate_hz << " Hz, bottom sample "
                    << w.beams[b].detected_range_samples << " of " << w.beams[b].num_samples);
      // The physics' bottom sample is the sounding's two-way travel time in samples. A 7018
      // carries no detection (that is the 7027's) and takes its sample rate from the 7000 (the
      // ping's, not the water column's: see docs/water-column.md), so only the .kmwcd and .wcd
      // are compared here.
      if (companion == "line.s7k") continue;
      const double sounding_samples = static_cast<double>(s.twtt_s) * static_cast<double>(w.sample_rate_hz);
      CHECK(std::fabs(static_cast<double>(w.beams[b].detected_range_samples) - sounding_samples) <= 1.0);
      ++compared;
    }
  }
  if (companion != "line.s7k") CHECK(compared > fans.size() * 100);  // most beams have a bottom
}

TEST_CASE("plot --water-column draws a fan and an echogram from each kind of recording", "[tools]") {
  const fs::path& dir = simulated_line();
  REQUIRE(fs::exists(dir / "line.kmall"));
  const std::string file = GENERATE(as<std::string>{}, "line.kmwcd", "line.wcd", "line.s7k", "line.kmall");
  const std::string format = GENERATE(as<std::string>{}, "png", "svg");
  INFO(file << " as " << format);
  const fs::path out = dir / ("plot_" + file + "_" + format);
  const std::string cmd = std::string(MBEMU_TOOL) + " plot --water-column " + (dir / file).string() +
                          " --ping 1 --format " + format + " --out " + out.string() + " > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  for (const std::string stem : {"wc_fan_ping1", "wc_echogram"}) {
    const fs::path p = out / (stem + "." + format);
    REQUIRE(fs::exists(p));
    const std::vector<std::uint8_t> bytes = file_bytes(p);
    REQUIRE(bytes.size() > 100);
    if (format == "png")
      CHECK(std::string(bytes.begin() + 1, bytes.begin() + 4) == "PNG");
    else
      CHECK(std::string(bytes.begin(), bytes.end()).find("data:image/png;base64,") != std::string::npos);
  }
}

TEST_CASE("plot --water-column refuses a file that is no recording", "[tools]") {
  const fs::path& dir = simulated_line();
  REQUIRE(fs::exists(dir / "soundings.csv"));
  const std::string cmd = std::string(MBEMU_TOOL) + " plot --water-column " + (dir / "soundings.csv").string() +
                          " --out " + (dir / "plot_csv").string() + " > /dev/null 2>&1";
  CHECK(std::system(cmd.c_str()) != 0);
  CHECK_FALSE(fs::exists(dir / "plot_csv" / "wc_echogram.svg"));
}
