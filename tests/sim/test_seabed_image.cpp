// Seabed-image snippets: each beam's samples cover its share of the footprint in range
// (sim::si_samples_per_beam). The rule is checked against both real EM 2040 #MRZ samples, and a
// simulated shallow-water EM 2040 ping fits one #MRZ datagram as the real ones do (51 kB).

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/format.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/sonar.hpp"
#include "tests/sim/sim_fixtures.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;

namespace {

model::Ping first_ping(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  model::Ping out;
  protocols::kmall_codec().decode(bytes, [&](const protocols::Decoded& d) {
    if (const auto* p = std::get_if<model::Ping>(&d.record)) out = *p;
  });
  return out;
}

}  // namespace

TEST_CASE("The seabed-image rule gives the real EM 2040 samples' counts from their geometry",
          "[sim]") {
  // Real: version F (4.6 m, 30 637 Hz) 1 218 samples, version H (39 m, 15 318.6 Hz) 1 518; the
  // rule on each beam's TWTT and angle (flat seabed: incidence = beam angle) at the file's SI
  // rate and mean beam spacing is within 5 % of both.
  struct Case {
    const char* file;
    std::size_t real_samples;
  };
  const Case c = GENERATE(Case{"vendor/em2040_MRZ_versionF.kmall", 1218},
                          Case{"vendor/em2040_MRZ_versionH.kmall", 1518});
  MBEMU_REQUIRE_DATA(path, c.file);
  const model::Ping p = first_ping(path);
  REQUIRE(p.soundings.size() == 400);
  REQUIRE(p.si_samples_cdb.size() == c.real_samples);
  const double spacing_rad =
      sim::deg2rad(std::fabs(static_cast<double>(p.soundings.front().beam_angle_re_vertical_deg -
                                                 p.soundings.back().beam_angle_re_vertical_deg))) /
      static_cast<double>(p.soundings.size() - 1);
  std::size_t total = 0;
  for (const model::Sounding& s : p.soundings)
    total += static_cast<std::size_t>(sim::si_samples_per_beam(
        static_cast<double>(s.twtt_s), sim::deg2rad(std::fabs(static_cast<double>(s.beam_angle_re_vertical_deg))),
        spacing_rad, static_cast<double>(p.si_sample_rate_hz), 64));
  CHECK(static_cast<double>(total) == Approx(static_cast<double>(c.real_samples)).epsilon(0.05));
}

TEST_CASE("A shallow-water EM 2040 ping's MRZ fits one datagram as the real one does", "[sim]") {
  // The demo's depth, 52 m: the real sample at 39 m carries 3-4 samples per beam in 51 kB.
  const std::string dir = std::string(MBEMU_REPO_DATA_DIR) + "/../config";
  sim::SonarConfig config;
  config.preset = sim::load_preset(sim::find_preset("em2040", {dir}));
  config.installation = test::plain_installation();
  config.seed = 7;
  const double depth_m = 52.0;
  const auto field = test::flat_field(depth_m);
  const auto terrain = test::place(field);
  const auto tracer = std::make_shared<test::FlatTracer>(depth_m, field);
  constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;
  sim::NavBuffer nav;
  test::fill_track(nav, *terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::Sonar sonar(config, tracer, terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.soundings.size() == 400);
  // Within the real H sample's coverage (+-46 deg) a beam carries 2-8 samples there (mean 3.8 at
  // 39 m); here, 52 m, the same few; the outer beams (to 70 deg) carry more, as the rule says.
  std::size_t inner_beams = 0, inner_samples = 0;
  for (const model::Sounding& s : ping.soundings) {
    CHECK(s.si_num_samples >= sim::kMinSiSamplesPerBeam);
    CHECK(s.si_num_samples <= config.preset.max_si_samples_per_beam);
    if (std::fabs(static_cast<double>(s.beam_angle_re_vertical_deg)) > 46.0) continue;
    ++inner_beams;
    inner_samples += s.si_num_samples;
  }
  REQUIRE(inner_beams > 100);
  const double inner_per_beam = static_cast<double>(inner_samples) / static_cast<double>(inner_beams);
  CHECK(inner_per_beam >= 3.0);
  CHECK(inner_per_beam <= 7.0);
  std::vector<std::uint8_t> mrz;
  protocols::kmall::encode_mrz(ping, mrz);
  CHECK(mrz.size() <= protocols::kmall::kMaxUdpDatagramBytes);
}
