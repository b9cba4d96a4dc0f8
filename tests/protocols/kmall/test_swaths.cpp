// Multi-swath pings in KMALL and .all: the #MRZ (the 'X'/'N') of every swath of one ping carries
// the ping's time (the midpoint of its FIRST transmit pulse), the position and heading at that
// time, and soundings re the reference point at that time (Kongsberg EMdgmFormat.h, "Reference
// points and offsets" and EMdgmMRZ_sounding_def; third-generation .all: two pings with one
// time); a later swath's own transmit time is its sectors' transmit delay
// (protocols/swath_reference.hpp).
// A reader that positions every sounding of the joined ping from the first MRZ's position and
// heading (MB-System does, docs/interop.md) then places each sounding where the sonar saw it.
// Geometry here: soundings are placed by north/east metres with the WGS 84 radii of curvature.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/swath_reference.hpp"
#include "tests/protocols/kmall/kmall_test_util.hpp"

namespace {

using namespace mbemu;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Metres per degree of latitude and of longitude at `lat_deg` (WGS 84).
struct Scale {
  double north_m_per_deg = 0, east_m_per_deg = 0;
};
Scale scale_at(double lat_deg) {
  const double a = 6'378'137.0, e2 = 6.69437999014e-3;
  const double s = std::sin(lat_deg * kDeg);
  const double w = 1.0 - e2 * s * s;
  return {a * (1.0 - e2) / (w * std::sqrt(w)) * kDeg, a / std::sqrt(w) * std::cos(lat_deg * kDeg) * kDeg};
}

struct Geo {
  double lat_deg = 0, lon_deg = 0;
};

/// `from` moved by north/east metres.
Geo moved(Geo from, double north_m, double east_m) {
  const Scale k = scale_at(from.lat_deg);
  return {from.lat_deg + north_m / k.north_m_per_deg, from.lon_deg + east_m / k.east_m_per_deg};
}

/// One swath of a dual-swath ping at `ref` with `heading_deg`: soundings across the swath at
/// surface-frame (x, y), z 40 m (+ a little per beam); Δlat/Δlon from the same geometry.
model::Ping make_swath(std::uint8_t index, model::UtcNs t, Geo ref, float heading_deg,
                       float waterline_z_m, std::vector<Geo>& truth) {
  model::Ping p = test::make_ping(21, 2, 42);
  p.t_utc_ns = t;
  p.swaths_per_ping = 2;
  p.rx_fans_per_ping = 2;
  p.swath_along_position = index;
  p.rx_fan_index = index;
  p.lat_deg = ref.lat_deg;
  p.lon_deg = ref.lon_deg;
  p.heading_deg = heading_deg;
  p.z_water_level_re_ref_m = waterline_z_m;
  truth.clear();
  const double c = std::cos(static_cast<double>(heading_deg) * kDeg);
  const double s = std::sin(static_cast<double>(heading_deg) * kDeg);
  for (std::size_t i = 0; i < p.soundings.size(); ++i) {
    model::Sounding& snd = p.soundings[i];
    const double x = 0.5 - 0.05 * static_cast<double>(i);
    const double y = -100.0 + 10.0 * static_cast<double>(i);
    snd.x_m = static_cast<float>(x);
    snd.y_m = static_cast<float>(y);
    snd.z_m = static_cast<float>(40.0 + 0.1 * static_cast<double>(i));
    const Geo g = moved(ref, x * c - y * s, x * s + y * c);
    snd.delta_lat_deg = static_cast<float>(g.lat_deg - ref.lat_deg);
    snd.delta_lon_deg = static_cast<float>(g.lon_deg - ref.lon_deg);
    truth.push_back(g);
  }
  return p;
}

/// Pings written by a codec and decoded again; the attitude samples' times alongside.
std::vector<model::Ping> write_and_decode(const protocols::Codec& codec,
                                          const std::vector<model::Ping>& pings,
                                          std::vector<model::UtcNs>* attitude_times = nullptr) {
  std::vector<std::uint8_t> file;
  auto sink = codec.make_writer(
      [&](std::span<const std::uint8_t> b) { file.insert(file.end(), b.begin(), b.end()); },
      test::make_installation());
  for (const model::Ping& p : pings) sink->write(protocols::Record{p});
  sink->finish();
  std::vector<model::Ping> out;
  codec.decode(file, [&](const protocols::Decoded& d) {
    if (const auto* p = std::get_if<model::Ping>(&d.record)) out.push_back(*p);
    if (const auto* a = std::get_if<protocols::AttitudeBlock>(&d.record); a && attitude_times)
      for (const model::AttitudeSample& x : *a) attitude_times->push_back(x.t_utc_ns);
  });
  return out;
}

}  // namespace

TEST_CASE("Both swaths of a dual-swath ping carry the time and position of its first transmit pulse",
          "[protocol]") {
  const bool kmall = GENERATE(true, false);
  const protocols::Codec& codec = kmall ? protocols::kmall_codec() : protocols::all_codec();
  INFO(protocols::format_name(codec.format));
  // Swath 1 transmits 96 ms after swath 0, 0.40 m further along a 10 deg course, heading 0.3 deg
  // more to starboard, the waterline 2 cm lower re the reference point (heave).
  const model::UtcNs t0 = test::kT0 / 1'000'000 * 1'000'000;  // on a millisecond (.all times)
  const model::UtcNs t1 = t0 + 96'000'000LL;
  const Geo ref0{59.45, 10.48};
  const Geo ref1 = moved(ref0, 0.40 * std::cos(10.0 * kDeg), 0.40 * std::sin(10.0 * kDeg));
  std::vector<Geo> truth0, truth1;
  const model::Ping s0 = make_swath(0, t0, ref0, 10.0F, -1.20F, truth0);
  const model::Ping s1 = make_swath(1, t1, ref1, 10.3F, -1.22F, truth1);

  std::vector<model::UtcNs> attitude_t;
  const auto decoded = write_and_decode(codec, {s0, s1}, &attitude_t);
  REQUIRE(decoded.size() == 2);
  const model::Ping& d0 = decoded[0];
  const model::Ping& d1 = decoded[1];
  CHECK(d0.t_utc_ns == t0);
  CHECK(d1.t_utc_ns == t0);
  CHECK(d1.ping_counter == d0.ping_counter);
  if (kmall) {
    CHECK(d1.rx_fan_index == 1);
    CHECK(d1.swath_along_position == 1);
  } else {
    // The .all writer synthesises attitude from the pings (none was given): one sample per
    // ping time, so that readers interpolating between samples never see two at one time.
    REQUIRE(!attitude_t.empty());
    for (std::size_t i = 1; i < attitude_t.size(); ++i) CHECK(attitude_t[i] > attitude_t[i - 1]);
  }
  CHECK(d1.lat_deg == d0.lat_deg);
  CHECK(d1.lon_deg == d0.lon_deg);
  CHECK(d1.heading_deg == d0.heading_deg);
  CHECK(d1.z_water_level_re_ref_m == d0.z_water_level_re_ref_m);
  // Swath 1's sectors transmit 96 ms after the ping's first pulse (plus their own delay).
  REQUIRE(d1.tx_sectors.size() == s1.tx_sectors.size());
  for (std::size_t k = 0; k < s1.tx_sectors.size(); ++k)
    CHECK(d1.tx_sectors[k].transmit_delay_s ==
          Approx(s1.tx_sectors[k].transmit_delay_s + 0.096F).margin(1e-6));

  // Each sounding, positioned from the FIRST MRZ's position and heading as a joining reader does
  // (x, y rotated by that heading) and from Δlat/Δlon, is where the sonar saw it (1 mm).
  const Scale k = scale_at(d0.lat_deg);
  const double c = std::cos(static_cast<double>(d0.heading_deg) * kDeg);
  const double s = std::sin(static_cast<double>(d0.heading_deg) * kDeg);
  const auto check_swath = [&](const model::Ping& got, const model::Ping& sent,
                               const std::vector<Geo>& truth) {
    REQUIRE(got.soundings.size() == truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      INFO("swath " << int(sent.rx_fan_index) << " sounding " << i);
      const model::Sounding& g = got.soundings[i];
      // .all writes no coordinates for a beam without a detection.
      if (!kmall && sent.soundings[i].invalid_reason != model::InvalidReason::none) continue;
      const double x = g.x_m, y = g.y_m;
      const double north_m = (d0.lat_deg - truth[i].lat_deg) * k.north_m_per_deg + x * c - y * s;
      const double east_m = (d0.lon_deg - truth[i].lon_deg) * k.east_m_per_deg + x * s + y * c;
      CHECK(std::hypot(north_m, east_m) < 1e-3);
      if (!kmall) continue;  // .all soundings carry no delta latitude/longitude
      CHECK((d0.lat_deg + static_cast<double>(g.delta_lat_deg) - truth[i].lat_deg) * k.north_m_per_deg ==
            Approx(0.0).margin(1e-3));
      CHECK((d0.lon_deg + static_cast<double>(g.delta_lon_deg) - truth[i].lon_deg) * k.east_m_per_deg ==
            Approx(0.0).margin(1e-3));
      // Depth below the waterline and travel time are the sounding's own.
      CHECK(g.z_m - got.z_water_level_re_ref_m ==
            Approx(sent.soundings[i].z_m - sent.z_water_level_re_ref_m).margin(1e-4));
      CHECK(g.twtt_s == Approx(sent.soundings[i].twtt_s).margin(1e-6));
    }
  };
  check_swath(d0, s0, truth0);
  check_swath(d1, s1, truth1);
}

TEST_CASE("A later swath whose first swath was not written keeps its own time and position",
          "[protocol]") {
  std::vector<Geo> truth;
  const model::Ping s1 = make_swath(1, test::kT0, Geo{59.45, 10.48}, 10.0F, -1.2F, truth);
  model::Ping other_first = make_swath(0, test::kT0 - 96'000'000LL, Geo{59.4499, 10.48}, 10.0F,
                                       -1.2F, truth);
  other_first.ping_counter = s1.ping_counter - 1;  // the previous ping's first swath
  const auto decoded = write_and_decode(protocols::kmall_codec(), {other_first, s1});
  REQUIRE(decoded.size() == 2);
  CHECK(decoded[1].t_utc_ns == s1.t_utc_ns);
  CHECK(decoded[1].lat_deg == s1.lat_deg);
  REQUIRE(decoded[1].soundings.size() == s1.soundings.size());
  for (std::size_t i = 0; i < s1.soundings.size(); ++i) {
    CHECK(decoded[1].soundings[i].x_m == s1.soundings[i].x_m);
    CHECK(decoded[1].soundings[i].delta_lat_deg == s1.soundings[i].delta_lat_deg);
  }
}

TEST_CASE("Re-referring a swath to its own ping time changes nothing", "[protocol]") {
  std::vector<Geo> truth;
  const model::Ping s0 = make_swath(0, test::kT0, Geo{59.45, 10.48}, 10.0F, -1.2F, truth);
  model::Ping same = s0;
  same.rx_fan_index = 1;  // a second rx fan of the same transmission (dual RX)
  protocols::refer_to_first_swath(s0, same);
  CHECK(same.t_utc_ns == s0.t_utc_ns);
  for (std::size_t i = 0; i < s0.soundings.size(); ++i) {
    CHECK(same.soundings[i].x_m == s0.soundings[i].x_m);
    CHECK(same.soundings[i].y_m == s0.soundings[i].y_m);
  }
}

TEST_CASE("A later swath with a degraded position status is still re its first swath",
          "[protocol]") {
  // Every real-time ping of a live mbemud has its navigation extrapolated to the ping time, so
  // position status 1: its swath 1 was left at its own time and position, and MB-System put its
  // soundings up to 2 m off (interop_mbsystem_live).
  std::vector<Geo> truth0, truth1;
  model::Ping s0 = make_swath(0, test::kT0, Geo{59.45, 10.48}, 10.0F, -1.2F, truth0);
  model::Ping s1 = make_swath(1, test::kT0 + 96'000'000LL, moved(Geo{59.45, 10.48}, 0.4, 0.0),
                              10.0F, -1.2F, truth1);
  s0.position_status = 1;
  s1.position_status = 1;
  protocols::refer_to_first_swath(s0, s1);
  CHECK(s1.t_utc_ns == s0.t_utc_ns);
  CHECK(s1.lat_deg == s0.lat_deg);
  CHECK(s1.lon_deg == s0.lon_deg);
  CHECK(s1.position_status == 1);
}

TEST_CASE("7k restates a later swath at its own transmit, in time order", "[protocol]") {
  std::vector<Geo> truth;
  const model::UtcNs t0 = test::kT0 / 1'000'000 * 1'000'000;
  model::Ping s1 = make_swath(1, t0, Geo{59.45, 10.48}, 10.0F, -1.2F, truth);
  REQUIRE(s1.tx_sectors.size() >= 2);
  for (std::size_t k = 0; k < s1.tx_sectors.size(); ++k)
    s1.tx_sectors[k].transmit_delay_s = 0.096F + 0.001F * static_cast<float>(k);
  protocols::OwnTransmitTimes own;
  // At its first sector's transmit, the delays re that.
  const model::Ping& a = own.restate(s1, 0);
  CHECK(std::llabs(a.t_utc_ns - (t0 + 96'000'000)) <= 10);  // the float delay's rounding
  CHECK(a.tx_sectors[0].transmit_delay_s == Approx(0.0).margin(1e-7));
  CHECK(a.tx_sectors[1].transmit_delay_s == Approx(0.001).margin(1e-7));
  CHECK(a.lat_deg == s1.lat_deg);
  CHECK(a.soundings[3].x_m == s1.soundings[3].x_m);
  // Not before the stream's last record when that is at most 2 ms later; each sector keeps its
  // own transmit time (a small negative delay).
  const model::Ping& b = own.restate(s1, t0 + 96'300'000);
  CHECK(b.t_utc_ns == t0 + 96'300'000);
  CHECK(b.tx_sectors[0].transmit_delay_s == Approx(-0.0003).margin(1e-7));
  const model::Ping& c = own.restate(s1, t0 + 99'000'000);
  CHECK(std::llabs(c.t_utc_ns - (t0 + 96'000'000)) <= 10);
  // A ping transmitting at its stated time is given as it is.
  model::Ping s0 = s1;
  s0.tx_sectors[0].transmit_delay_s = 0.0F;
  CHECK(&own.restate(s0, t0 + 1'000'000) == &s0);

  // Through the codecs: a dual-swath ping read from KMALL and written as .s7k has each swath at
  // its own transmit time.
  std::vector<Geo> truth0, truth1;
  const model::Ping w0 = make_swath(0, t0, Geo{59.45, 10.48}, 10.0F, -1.20F, truth0);
  const model::Ping w1 =
      make_swath(1, t0 + 96'000'000, moved(Geo{59.45, 10.48}, 0.4, 0.0), 10.0F, -1.20F, truth1);
  const auto from_kmall = write_and_decode(protocols::kmall_codec(), {w0, w1});
  REQUIRE(from_kmall.size() == 2);
  REQUIRE(from_kmall[1].t_utc_ns == t0);  // as KMALL carries it
  const auto in_7k = write_and_decode(protocols::s7k_codec(), from_kmall);
  REQUIRE(in_7k.size() == 2);
  CHECK(std::llabs(in_7k[0].t_utc_ns - t0) <= 1'000);  // 7k times: float seconds, about 1 us
  CHECK(std::llabs(in_7k[1].t_utc_ns - (t0 + 96'000'000)) <= 1'000);
}
