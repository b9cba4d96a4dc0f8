// The built-in navigation source: geometry against an independent meridian-arc integration,
// motion rates against finite differences, and its NMEA/attitude output round-tripped through
// our parsers.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "drivers/nav_decoder.hpp"
#include "drivers/nav_format.hpp"
#include "drivers/nav_generator.hpp"
#include "drivers/nmea.hpp"

using namespace mbemu::drivers;
using mbemu::model::kNsPerSecond;
using mbemu::model::UtcNs;

namespace {

constexpr UtcNs kStart = 1700000000LL * kNsPerSecond;  // 2023-11-14T22:13:20Z

// Meridian arc length between two latitudes on WGS 84 by Simpson integration of the meridian
// radius M(phi) = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 (written here independently).
double meridian_arc_m(double lat1_deg, double lat2_deg) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const int n = 200;
  const double p1 = lat1_deg * std::numbers::pi / 180, p2 = lat2_deg * std::numbers::pi / 180;
  const double h = (p2 - p1) / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double p = p1 + i * h;
    const double s = std::sin(p);
    const double m = a * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
    sum += m * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * h / 3;
}

// Smallest difference between two headings (deg), independent of wrapping at 0/360.
double heading_diff(double a_deg, double b_deg) {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return std::min(d, 360.0 - d);
}

NavGeneratorConfig north_line() {
  NavGeneratorConfig c;
  c.waypoints = {{43.0, 5.5}, {43.02, 5.5}};  // 0.02 deg due north, about 2.2 km
  c.speed_m_s = 2.0;
  c.start_utc_ns = kStart;
  c.seed = 42;
  return c;
}

}  // namespace

TEST_CASE("A survey line due north is flown at the set speed and course", "[driver]") {
  const NavGenerator gen(north_line());
  const double len_m = meridian_arc_m(43.0, 43.02);
  CHECK(gen.path_length_m() == Approx(len_m).epsilon(1e-6));
  const auto p0 = gen.position_at(kStart);
  CHECK(p0.lat_deg == 43.0);
  CHECK(p0.lon_deg == 5.5);
  CHECK(p0.cog_deg == Approx(0.0).margin(1e-9));
  CHECK(p0.sog_m_s == Approx(2.0F));
  // After 500 s the vessel is 1000 m north: invert the arc by bisection.
  const auto p1 = gen.position_at(kStart + 500 * kNsPerSecond);
  CHECK(meridian_arc_m(43.0, p1.lat_deg) == Approx(1000.0).margin(0.05));
  // At the end of the line it turns back (loop): course 180 on the way back, and after two
  // line lengths it is home again.
  const double t_line_s = len_m / 2.0;
  const auto back = gen.position_at(kStart + mbemu::model::seconds_to_ns(t_line_s * 1.5));
  CHECK(back.cog_deg == Approx(180.0));
  CHECK(meridian_arc_m(43.0, back.lat_deg) == Approx(len_m * 0.5).margin(0.05));
  const auto home = gen.position_at(kStart + mbemu::model::seconds_to_ns(t_line_s * 2.0));
  CHECK(home.lat_deg == Approx(43.0).margin(1e-9));
}

TEST_CASE("An east-west line follows the parallel with the prime-vertical radius", "[driver]") {
  NavGeneratorConfig c = north_line();
  c.waypoints = {{60.0, 10.0}, {60.0, 10.1}};
  c.loop = false;
  const NavGenerator gen(c);
  // Length of 0.1 deg of the 60 N parallel: N cos(phi) dlon, N = a / sqrt(1 - e^2 sin^2 phi).
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double phi = 60.0 * std::numbers::pi / 180;
  const double n = a / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  CHECK(gen.path_length_m() == Approx(n * std::cos(phi) * 0.1 * std::numbers::pi / 180).epsilon(1e-9));
  CHECK(gen.position_at(kStart).cog_deg == Approx(90.0));
  // Without loop the vessel stops at the last waypoint.
  const auto end = gen.position_at(kStart + 100000 * kNsPerSecond);
  CHECK(end.lon_deg == Approx(10.1));
  CHECK(end.sog_m_s == 0.0F);
}

TEST_CASE("Motion rates are the derivatives of the motion, and a seed fixes the motion",
          "[driver]") {
  const NavGenerator gen(north_line());
  const std::int64_t h = 1'000'000;  // 1 ms central differences
  for (int i = 0; i < 50; ++i) {
    const UtcNs t = kStart + i * 737 * 1'000'000LL;
    const auto a = gen.attitude_at(t);
    const auto am = gen.attitude_at(t - h), ap = gen.attitude_at(t + h);
    CHECK(a.roll_rate_deg_s == Approx((ap.roll_deg - am.roll_deg) / 2e-3).margin(1e-4));
    CHECK(a.pitch_rate_deg_s == Approx((ap.pitch_deg - am.pitch_deg) / 2e-3).margin(1e-4));
    // Bounds: the three terms add up to at most 1.75 times the main amplitude.
    CHECK(std::abs(a.roll_deg) <= 2.5 * 1.75);
    CHECK(std::abs(a.heave_up_m) <= 0.4 * 1.75);
    CHECK(heading_diff(a.heading_deg, 0.0) <= 0.6 * 1.75 + 1e-9);  // course 0 + yaw
  }
  const NavGenerator same(north_line());
  NavGeneratorConfig other_cfg = north_line();
  other_cfg.seed = 43;
  const NavGenerator other(other_cfg);
  const UtcNs t = kStart + 12'345'000'000LL;
  CHECK(same.attitude_at(t).roll_deg == gen.attitude_at(t).roll_deg);
  CHECK(other.attitude_at(t).roll_deg != gen.attitude_at(t).roll_deg);
  // The motion is not trivially small: over a minute the roll spans more than 2 degrees.
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 600; ++i) {
    const double r = gen.attitude_at(kStart + i * 100'000'000LL).roll_deg;
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  CHECK(hi - lo > 2.0);
}

TEST_CASE("Bad generator configurations are refused with the field named", "[driver]") {
  NavGeneratorConfig c = north_line();
  c.waypoints.resize(1);
  CHECK_THROWS_WITH(NavGenerator(c), Catch::Contains("waypoints"));
  c = north_line();
  c.speed_m_s = 0;
  CHECK_THROWS_WITH(NavGenerator(c), Catch::Contains("speed_m_s"));
  c = north_line();
  c.waypoints[1] = c.waypoints[0];
  CHECK_THROWS_WITH(NavGenerator(c), Catch::Contains("apart"));
}

TEST_CASE("Generated NMEA and PSXN,23 parse back to the generator's values", "[driver]") {
  NavGeneratorConfig gc = north_line();
  gc.start_utc_ns = kStart + 250'000'000;  // not on a whole second: ZDA still on whole seconds
  const NavGenerator gen(gc);
  NavStreamConfig sc;
  sc.position_rate_hz = 2.0;
  sc.attitude_rate_hz = 10.0;
  sc.talker = "IN";
  NavStream stream(gen, sc);

  std::vector<mbemu::model::PositionSample> pos;
  std::vector<mbemu::model::AttitudeSample> att;
  std::vector<HeadingSample> hdg;
  std::vector<mbemu::model::ClockSample> clk;
  NavHandlers h;
  h.position = [&](const auto& p) { pos.push_back(p); };
  h.attitude = [&](const auto& a) { att.push_back(a); };
  h.heading = [&](const auto& x) { hdg.push_back(x); };
  h.clock = [&](const auto& c) { clk.push_back(c); };
  NavDecoderOptions opt;
  opt.date_from_arrival = false;
  NavDecoder dec(opt, h);
  UtcNs last_t = 0;
  std::size_t chunks = 0;
  while (last_t < gc.start_utc_ns + 20 * kNsPerSecond) {
    const NavChunk& c = stream.next();
    CHECK(c.t_utc_ns >= last_t);
    last_t = c.t_utc_ns;
    // Arrival = the epoch (PSXN,23 and HDT have no time of their own).
    dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(c.bytes.data()), c.bytes.size()),
             ArrivalStamp{c.t_utc_ns, 0});
    ++chunks;
  }
  CHECK(dec.counters().rejected() == 0);
  // 20 s: 20 ZDA, 40 position epochs (GGA wins over RMC), 200 attitude epochs (+1 each at the end).
  CHECK(clk.size() == 20);
  CHECK(pos.size() >= 40);
  CHECK(att.size() >= 200);
  for (const auto& c : clk) CHECK(c.t_utc_ns % kNsPerSecond == 0);
  for (const auto& p : pos) {
    const auto ref = gen.position_at(p.t_utc_ns);
    CHECK(p.lat_deg == Approx(ref.lat_deg).margin(2e-9));  // 7 decimals of minutes
    CHECK(p.lon_deg == Approx(ref.lon_deg).margin(2e-9));
    CHECK((p.t_utc_ns - gc.start_utc_ns) % 500'000'000 == 0);  // exact epochs at 2 Hz
    CHECK(p.sog_m_s == Approx(2.0).margin(0.01));
  }
  for (const auto& a : att) {
    const auto ref = gen.attitude_at(a.t_utc_ns);
    CHECK(a.roll_deg == Approx(ref.roll_deg).margin(0.005));  // 2 decimals
    CHECK(a.pitch_deg == Approx(ref.pitch_deg).margin(0.005));
    CHECK(a.heave_up_m == Approx(ref.heave_up_m).margin(0.005));  // sign survives PSXN's heave-down
    CHECK(heading_diff(a.heading_deg, ref.heading_deg) <= 0.005 + 1e-9);
  }
  for (const auto& x : hdg) {
    CHECK(heading_diff(x.heading_deg, gen.attitude_at(x.t_utc_ns).heading_deg) <= 0.005 + 1e-9);
    CHECK(x.heading_deg < 360.0);
  }
}

TEST_CASE("Generated EM3000 and TSS1 attitude parse back with their resolutions", "[driver]") {
  const NavGenerator gen(north_line());
  for (AttitudeFormat fmt : {AttitudeFormat::em3000, AttitudeFormat::tss1}) {
    NavStreamConfig sc;
    sc.position_rate_hz = 0;
    sc.zda = false;
    sc.attitude = fmt;
    sc.attitude_rate_hz = 50;
    NavStream stream(gen, sc);
    std::vector<mbemu::model::AttitudeSample> att;
    NavHandlers h;
    h.attitude = [&](const auto& a) { att.push_back(a); };
    NavDecoderOptions opt;
    opt.lexer.em3000 = fmt == AttitudeFormat::em3000;
    NavDecoder dec(opt, h);
    std::vector<UtcNs> times;
    for (int i = 0; i < 500; ++i) {
      const NavChunk& c = stream.next();
      CHECK(c.binary == (fmt == AttitudeFormat::em3000));
      times.push_back(c.t_utc_ns);
      dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(c.bytes.data()), c.bytes.size()),
               ArrivalStamp{c.t_utc_ns, 0});
    }
    INFO("format " << static_cast<int>(fmt));
    REQUIRE(att.size() == 500);
    for (std::size_t i = 0; i < att.size(); ++i) {
      CHECK(att[i].t_utc_ns == kStart + static_cast<std::int64_t>(i) * 20'000'000);
      const auto ref = gen.attitude_at(att[i].t_utc_ns);
      CHECK(att[i].roll_deg == Approx(ref.roll_deg).margin(0.005));
      CHECK(att[i].pitch_deg == Approx(ref.pitch_deg).margin(0.005));
      CHECK(att[i].heave_up_m == Approx(ref.heave_up_m).margin(0.005));
      if (fmt == AttitudeFormat::em3000)
        CHECK(heading_diff(att[i].heading_deg, ref.heading_deg) <= 0.005 + 1e-9);
    }
  }
}

TEST_CASE("Translated sentences keep their decimals and get a valid checksum", "[driver]") {
  const std::string in =
      "$INGGA,000000.16,2200.110899,S,01756.359432,W,1,12,0.7,-2.76,M,4.67,M,,*6C";
  const std::string out = format::translate_sentence(in, 65.0, 23.5);
  // -22.00184832 + 65 = 42.99815168 N = 42 deg 59.889101 min; -17.93932387 + 23.5 = 5.56067613 E
  // = 5 deg 33.640568 min.
  CHECK(out.rfind("$INGGA,000000.16,4259.889101,N,00533.640568,E,1,12,0.7,-2.76,M,4.67,M,,*", 0) ==
        0);
  NavMessage m;
  CHECK(nmea::parse(out, m) == ParseStatus::ok);
  // Not a position sentence: unchanged.
  CHECK(format::translate_sentence("$INHDT,218.26,T*1A", 1.0, 1.0) == "$INHDT,218.26,T*1A");
  // A longitude pushed past 180 wraps to the west.
  const std::string w = format::translate_sentence(
      "$GPGLL,5012.790800,N,17959.000000,E,130711,A,D*44", 0.0, 0.1);
  REQUIRE(nmea::parse(w, m) == ParseStatus::unsupported);  // GLL: valid, not decoded
  CHECK(w.find("17955.000000,W") != std::string::npos);
}

TEST_CASE("An INS gives its position with its attitude: the built-in source and KM binary",
          "[driver]") {
  const NavGenerator gen(north_line());
  const UtcNs t = kStart + 12 * kNsPerSecond;
  const auto a = gen.attitude_at(t);
  const auto p = gen.position_at(t);
  REQUIRE(a.has_position());
  CHECK(a.lat_deg == p.lat_deg);
  CHECK(a.lon_deg == p.lon_deg);
  CHECK(a.ellipsoid_height_m == p.ellipsoid_height_m);

  // A KM binary sample through the decoder: position kept with the attitude unless its status
  // says the position is invalid (bit 0).
  std::vector<std::uint8_t> f(132, 0);
  const auto put = [&](std::size_t at, auto v) { std::memcpy(f.data() + at, &v, sizeof v); };
  std::memcpy(f.data(), "#KMB", 4);
  put(4, std::uint16_t{132});
  put(6, std::uint16_t{1});
  put(8, static_cast<std::uint32_t>(t / kNsPerSecond));
  put(12, std::uint32_t{0});
  put(20, 43.0123);
  put(28, 5.4321);
  put(36, 12.5F);
  put(48, 10.0F);  // heading
  std::vector<mbemu::model::AttitudeSample> got;
  NavHandlers h;
  h.attitude = [&got](const mbemu::model::AttitudeSample& s) { got.push_back(s); };
  NavDecoderOptions o;
  o.lexer.kmb = true;
  NavDecoder dec(o, std::move(h));
  dec.feed(f, ArrivalStamp{t, 1});
  put(16, std::uint32_t{1});  // position invalid
  dec.feed(f, ArrivalStamp{t, 2});
  REQUIRE(got.size() == 2);
  REQUIRE(got[0].has_position());
  CHECK(got[0].lat_deg == 43.0123);
  CHECK(got[0].lon_deg == 5.4321);
  CHECK(got[0].ellipsoid_height_m == Approx(12.5));
  CHECK_FALSE(got[1].has_position());
}
