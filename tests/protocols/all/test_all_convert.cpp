// The real EM 2040 #MRZ pings (data/vendor/em2040_MRZ_version{F,H}.kmall), decoded by the KMALL
// codec, written as .all and decoded again: every sounding keeps its travel time, angle and x/y/z
// to the .all resolution (twtt and x/y f32 exact, z f32 within 1e-4 m, angle 0.01 deg).

#include <catch2/catch.hpp>

#include "tests/protocols/all/util.hpp"
#include "tests/test_data.hpp"

using namespace mbemu;

namespace {

std::vector<model::Ping> pings_of(const protocols::Codec& codec, std::span<const std::uint8_t> bytes) {
  std::vector<model::Ping> out;
  codec.decode(bytes, [&](const protocols::Decoded& d) {
    if (const auto* p = std::get_if<model::Ping>(&d.record)) out.push_back(*p);
  });
  return out;
}

}  // namespace

TEST_CASE("Real EM 2040 pings survive conversion from KMALL to .all", "[protocol]") {
  const char* file = GENERATE("vendor/em2040_MRZ_versionF.kmall", "vendor/em2040_MRZ_versionH.kmall");
  MBEMU_REQUIRE_DATA(path, file);
  const auto kmall = test::all::read_bytes(path);
  const auto in = pings_of(protocols::kmall_codec(), kmall);
  REQUIRE(in.size() == 1);
  std::vector<std::uint8_t> all_bytes;
  auto sink = protocols::all_codec().make_writer(
      [&](std::span<const std::uint8_t> b) { all_bytes.insert(all_bytes.end(), b.begin(), b.end()); },
      model::Installation{});
  sink->write(in.front());
  sink->finish();
  const auto out = pings_of(protocols::all_codec(), all_bytes);
  REQUIRE(out.size() == 1);
  const model::Ping& a = in.front();
  const model::Ping& b = out.front();
  CHECK(b.t_utc_ns / 1'000'000 == (a.t_utc_ns + 500'000) / 1'000'000);
  CHECK(b.lat_deg == Approx(a.lat_deg).margin(0.5 / 2e7));
  CHECK(b.lon_deg == Approx(a.lon_deg).margin(0.5 / 1e7));
  CHECK(b.heading_deg == Approx(a.heading_deg).margin(0.005));
  CHECK(b.tx_sectors.size() == a.tx_sectors.size());
  REQUIRE(b.soundings.size() == a.soundings.size());
  CHECK(b.valid_soundings() == a.valid_soundings());
  for (std::size_t i = 0; i < a.soundings.size(); ++i) {
    const model::Sounding& s = a.soundings[i];
    const model::Sounding& t = b.soundings[i];
    INFO("sounding " << i);
    CHECK(t.twtt_s == s.twtt_s);
    CHECK(t.beam_angle_re_rx_deg == Approx(s.beam_angle_re_rx_deg).margin(0.005));
    CHECK(t.tx_sector == s.tx_sector);
    CHECK(t.valid() == s.valid());
    if (!s.valid() && s.invalid_reason != model::InvalidReason::none) continue;
    CHECK(t.x_m == s.x_m);
    CHECK(t.y_m == s.y_m);
    CHECK(t.z_m == Approx(s.z_m).margin(1e-4));
    CHECK(t.reflectivity_db == Approx(s.reflectivity_db).margin(0.05));
  }
}
