// Parsers: real sentences from data/navlogs with values read off by hand, sign conventions,
// and every failure status. Expected numbers are worked out in the comments, not copied from
// our own output.

#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "drivers/attitude_binary.hpp"
#include "drivers/nmea.hpp"

using namespace mbemu::drivers;
using mbemu::model::kNsPerSecond;

namespace {

// Independent checksum for building test sentences: XOR of the characters after '$'.
std::string with_checksum(const std::string& body_with_dollar) {
  unsigned x = 0;
  for (std::size_t i = 1; i < body_with_dollar.size(); ++i)
    x ^= static_cast<unsigned char>(body_with_dollar[i]);
  static const char* hex = "0123456789ABCDEF";
  return body_with_dollar + "*" + hex[x >> 4] + hex[x & 15];
}

// 2014-08-01T00:00:00Z = 1406851200 s (date -u -d 2014-08-01 +%s).
constexpr std::int64_t k20140801 = 1406851200LL * kNsPerSecond;

}  // namespace

TEST_CASE("A Seapath GGA gives the position, ellipsoid height and time of day it states",
          "[driver]") {
  NavMessage m;
  REQUIRE(nmea::parse("$INGGA,000000.16,2200.110899,S,01756.359432,W,1,12,0.7,-2.76,M,4.67,M,,*6C",
                      m) == ParseStatus::ok);
  CHECK(m.type == MessageType::gga);
  // 22 deg + 0.110899 min / 60, south; 17 deg + 56.359432 min / 60, west.
  CHECK(m.lat_deg == Approx(-(22.0 + 0.110899 / 60.0)).epsilon(1e-12));
  CHECK(m.lon_deg == Approx(-(17.0 + 56.359432 / 60.0)).epsilon(1e-12));
  CHECK(m.altitude_msl_m == Approx(-2.76));
  CHECK(m.ellipsoid_height_m == Approx(-2.76 + 4.67));
  CHECK(m.time_of_day_ns == 160'000'000);
  CHECK(m.gga_quality == 1);
  CHECK(m.satellites == 12);
  CHECK(m.hdop == Approx(0.7F));
}

TEST_CASE("The talker does not matter, only the three-letter sentence type", "[driver]") {
  NavMessage a, b;
  REQUIRE(nmea::parse("$INHDT,218.26,T*1A", a) == ParseStatus::ok);
  REQUIRE(nmea::parse(with_checksum("$24HDT,218.26,T"), b) == ParseStatus::ok);
  CHECK(a.type == MessageType::hdt);
  CHECK(b.type == MessageType::hdt);
  CHECK(a.heading_deg == Approx(218.26));
  CHECK(b.heading_deg == Approx(218.26));
}

TEST_CASE("RMC carries the full date and time, speed and course", "[driver]") {
  NavMessage m;
  REQUIRE(nmea::parse(
              "$INRMC,000000.16,A,2200.110899,S,01756.359432,W,9.1,215.11,010814,24.7,W,A*3B",
              m) == ParseStatus::ok);
  CHECK(m.has(field::kUtc));
  CHECK(m.t_utc_ns == k20140801 + 160'000'000);
  CHECK(m.sog_m_s == Approx(9.1 * 1852.0 / 3600.0));
  CHECK(m.cog_deg == Approx(215.11));
  CHECK(m.lat_deg == Approx(-(22.0 + 0.110899 / 60.0)).epsilon(1e-12));
}

TEST_CASE("An RMC with status V is well formed but has no data", "[driver]") {
  NavMessage m;
  CHECK(nmea::parse(with_checksum("$GPRMC,120000.00,V,,,,,,,010814,,,N"), m) ==
        ParseStatus::no_data);
}

TEST_CASE("ZDA gives UTC from its time, day, month and year", "[driver]") {
  NavMessage m;
  REQUIRE(nmea::parse("$INZDA,000000.17,01,08,2014,,*7E", m) == ParseStatus::ok);
  CHECK(m.t_utc_ns == k20140801 + 170'000'000);
  // A zone offset (saab-r4.log) does not change the UTC fields.
  REQUIRE(nmea::parse("$GPZDA,130711,01,06,2011,01,00*49", m) == ParseStatus::ok);
  // 2011-06-01 = 1306886400 s; 13:07:11 = 47231 s.
  CHECK(m.t_utc_ns == (1306886400LL + 47231) * kNsPerSecond);
}

TEST_CASE("VTG, HDG, THS and GST decode their fields", "[driver]") {
  NavMessage m;
  REQUIRE(nmea::parse("$INVTG,215.11,T,239.79,M,9.1,N,16.9,K,A*05", m) == ParseStatus::ok);
  CHECK(m.cog_deg == Approx(215.11));
  CHECK(m.sog_m_s == Approx(9.1 * 1852.0 / 3600.0));
  // Old VTG without the km/h value (saab-r4.log).
  REQUIRE(nmea::parse("$GPVTG,3.0,T,,,0.50,N,,,D*16", m) == ParseStatus::ok);
  CHECK(m.sog_m_s == Approx(0.5 * 1852.0 / 3600.0));
  // No course while stationary (polarx2.log): no data.
  CHECK(nmea::parse("$GPVTG,,T,,M,0.0,N,0.0,K,A*23", m) == ParseStatus::no_data);

  // HDG from bundg_zeus_9.log: magnetic 229.8, no deviation, variation 1.3 E -> true 231.1.
  REQUIRE(nmea::parse("$SDHDG,229.8,,,1.3,E*36", m) == ParseStatus::ok);
  CHECK(m.heading_deg == Approx(231.1));
  REQUIRE(nmea::parse(with_checksum("$HCHDG,10.0,2.0,W,3.0,W"), m) == ParseStatus::ok);
  CHECK(m.heading_deg == Approx(5.0));

  REQUIRE(nmea::parse(with_checksum("$GNTHS,359.95,A"), m) == ParseStatus::ok);
  CHECK(m.heading_deg == Approx(359.95));
  CHECK(nmea::parse(with_checksum("$GNTHS,359.95,V"), m) == ParseStatus::no_data);

  REQUIRE(nmea::parse("$GPGST,112257.00,0.387,317.719,3.872,1.791,317.563,10.659,180.746*61", m) ==
          ParseStatus::ok);
  CHECK(m.lat_sigma_m == Approx(317.563));
  CHECK(m.lon_sigma_m == Approx(10.659));
  CHECK(m.height_sigma_m == Approx(180.746));
  CHECK(m.time_of_day_ns == (11 * 3600 + 22 * 60 + 57) * kNsPerSecond);
}

TEST_CASE("PSXN,23 maps Seapath roll, pitch and heave-down to the model's conventions",
          "[driver]") {
  // Seapath: roll + port up, pitch + bow up, heave + down. Model: roll + starboard down (the
  // same rotation as port up), pitch + bow up, heave + up.
  NavMessage m;
  REQUIRE(nmea::parse("$PSXN,23,0.35,-1.74,218.26,0.58*13", m) == ParseStatus::ok);
  CHECK(m.type == MessageType::psxn23);
  CHECK(m.roll_deg == Approx(0.35));
  CHECK(m.pitch_deg == Approx(-1.74));
  CHECK(m.heading_deg == Approx(218.26));
  CHECK(m.heave_up_m == Approx(-0.58));  // 0.58 m down is -0.58 m up

  REQUIRE(nmea::parse("$PSXN,20,1,0,0,0*3A", m) == ParseStatus::ok);
  CHECK(m.type == MessageType::psxn20);
  CHECK(m.quality[0] == 1);
  CHECK(m.quality[3] == 0);
  REQUIRE(nmea::parse("$PSXN,22,0.03,-0.80*1F", m) == ParseStatus::ok);
  CHECK(m.type == MessageType::psxn22);
  CHECK(nmea::parse(with_checksum("$PSXN,24,0.1,0.2,0.3,0.4"), m) == ParseStatus::unsupported);
}

TEST_CASE("PASHR maps the POS MV/OxTS attitude to the model's conventions", "[driver]") {
  // rst39.log: heading 10.51, roll +0.39 (starboard down), pitch -0.79 (bow down), heave -0.84
  // (+ up, so 0.84 m below the mean), accuracies 0.151 / 0.075 / 0.555 deg.
  NavMessage m;
  REQUIRE(nmea::parse("$PASHR,204132.000,010.51,T,+00.39,-00.79,-00.84,0.151,0.075,0.555,1,0*03",
                      m) == ParseStatus::ok);
  CHECK(m.type == MessageType::pashr);
  CHECK(m.heading_deg == Approx(10.51));
  CHECK(m.roll_deg == Approx(0.39));
  CHECK(m.pitch_deg == Approx(-0.79));
  CHECK(m.heave_up_m == Approx(-0.84));
  CHECK(m.roll_sigma_deg == Approx(0.151));
  CHECK(m.heading_sigma_deg == Approx(0.555));
  CHECK(m.time_of_day_ns == (20 * 3600 + 41 * 60 + 32) * kNsPerSecond);
  // The Ashtech family ($PASHR,ATT,...) is another sentence.
  CHECK(nmea::parse(with_checksum("$PASHR,ATT,1234,1,2,3"), m) == ParseStatus::unsupported);
}

TEST_CASE("Checksums are required, compared, and accepted in lower case", "[driver]") {
  NavMessage m;
  // Lower-case hex, as the gyro in NBP1406_gyr1 sends it.
  CHECK(nmea::parse("$HEHDT,218.19,T*1c", m) == ParseStatus::ok);
  CHECK(nmea::parse("$HEHDT,218.19,T*1C", m) == ParseStatus::ok);
  CHECK(nmea::parse("$HEHDT,218.19,T*1D", m) == ParseStatus::bad_checksum);
  CHECK(nmea::parse("$HEHDT,218.18,T*1C", m) == ParseStatus::bad_checksum);  // one digit changed
  CHECK(nmea::parse("$HEHDT,218.19,T", m) == ParseStatus::missing_checksum);
  CHECK(nmea::parse("$HEHDT,218.19,T*1", m) == ParseStatus::missing_checksum);
  CHECK(nmea::parse("$HEHDT,218.19,T*zz", m) == ParseStatus::missing_checksum);
  CHECK(nmea::parse("HEHDT,218.19,T*1C", m) == ParseStatus::bad_frame);
  CHECK(nmea::parse("", m) == ParseStatus::bad_frame);
  // Trailing CR LF is allowed.
  CHECK(nmea::parse("$HEHDT,218.19,T*1C\r\n", m) == ParseStatus::ok);
}

TEST_CASE("Short, empty and malformed fields give their own statuses", "[driver]") {
  NavMessage m;
  CHECK(nmea::parse("$GPHDT,,T*1B", m) == ParseStatus::no_data);  // hemi.log style empty heading
  CHECK(nmea::parse(with_checksum("$GPGGA,120000,5000.0,N"), m) == ParseStatus::too_few_fields);
  CHECK(nmea::parse(with_checksum("$GPGGA,126000,5000.0,N,00100.0,E,1,08,1.0,10.0,M,0.0,M,,"), m) ==
        ParseStatus::bad_field);  // minute 60
  CHECK(nmea::parse(with_checksum("$GPGGA,120000,5000.0,X,00100.0,E,1,08,1.0,10.0,M,0.0,M,,"), m) ==
        ParseStatus::bad_field);  // hemisphere X
  CHECK(nmea::parse(with_checksum("$GPGGA,120000,5000.0,N,00100.0,E,0,00,,,M,,M,,"), m) ==
        ParseStatus::no_data);  // quality 0
  CHECK(nmea::parse(with_checksum("$GPHDT,abc,T"), m) == ParseStatus::bad_field);
  CHECK(nmea::parse(with_checksum("$PSXN,23,200.0,0.0,0.0,0.0"), m) == ParseStatus::bad_field);
  CHECK(nmea::parse(with_checksum("$GPZDA,120000,32,08,2014,,"), m) == ParseStatus::bad_field);
  CHECK(nmea::parse("$GPGSV,5,5,17,50,45,190,*43", m) == ParseStatus::unsupported);
  CHECK(nmea::parse("!AIVDM,1,1,,B,13aGhtw0R<OJf=6LgQ?Ad1FF05`L,0*24", m) ==
        ParseStatus::unsupported);
}

TEST_CASE("Times of day keep their fraction to the nanosecond", "[driver]") {
  CHECK(nmea::parse_time_of_day("235959.999") == (86399LL * kNsPerSecond + 999'000'000));
  CHECK(nmea::parse_time_of_day("000000") == 0);
  CHECK(nmea::parse_time_of_day("123456.123456789") ==
        ((12 * 3600 + 34 * 60 + 56) * kNsPerSecond + 123'456'789));
  CHECK_FALSE(nmea::parse_time_of_day("240000"));
  CHECK_FALSE(nmea::parse_time_of_day("12345"));
  CHECK_FALSE(nmea::parse_time_of_day("123456,5"));
}

TEST_CASE("TSS1 decodes the documented example", "[driver]") {
  // ":1A4770 -0016H 0429 -0680": heave -16 cm (+ up), status H (heading aided, stable),
  // roll +4.29 deg (+ port up = model), pitch -6.80 deg (+ bow up).
  NavMessage m;
  REQUIRE(binary::parse_tss1(":1A4770 -0016H 0429 -0680\r\n", m) == ParseStatus::ok);
  CHECK(m.heave_up_m == Approx(-0.16));
  CHECK(m.roll_deg == Approx(4.29));
  CHECK(m.pitch_deg == Approx(-6.80));
  CHECK_FALSE(m.status_reduced);
  REQUIRE(binary::parse_tss1(":1A4770 -0016h 0429 -0680", m) == ParseStatus::ok);
  CHECK(m.status_reduced);
  CHECK(binary::parse_tss1(":1A4770 -0016H 0429 -068", m) == ParseStatus::bad_frame);
  CHECK(binary::parse_tss1(":1A4770 -0016X 0429 -0680", m) == ParseStatus::bad_field);
  CHECK(binary::parse_tss1(":1A47G0 -0016H 0429 -0680", m) == ParseStatus::bad_field);
  CHECK(binary::parse_tss1(":1A4770 -00a6H 0429 -0680", m) == ParseStatus::bad_field);
}

TEST_CASE("An EM3000 frame decodes little-endian roll, pitch, heave and heading", "[driver]") {
  // Built by hand: roll 429 = 0x01AD, pitch -680 = 0xFD58, heave -16 = 0xFFF0,
  // heading 21826 = 0x5542 (218.26 deg).
  const std::vector<std::uint8_t> f{0x90, 0x90, 0xAD, 0x01, 0x58, 0xFD, 0xF0, 0xFF, 0x42, 0x55};
  NavMessage m;
  REQUIRE(binary::parse_em3000(f, m) == ParseStatus::ok);
  CHECK(m.roll_deg == Approx(4.29));
  CHECK(m.pitch_deg == Approx(-6.80));
  CHECK(m.heave_up_m == Approx(-0.16));
  CHECK(m.heading_deg == Approx(218.26));
  CHECK_FALSE(m.status_invalid);
  auto g = f;
  g[0] = 0x9A;
  REQUIRE(binary::parse_em3000(g, m) == ParseStatus::ok);
  CHECK(m.status_invalid);
  g[0] = 0x90;
  g[8] = 0xA0;  // heading 0x8CA0 = 36000 > 35999
  g[9] = 0x8C;
  CHECK(binary::parse_em3000(g, m) == ParseStatus::bad_field);
  g = f;
  g[1] = 0x91;
  CHECK(binary::parse_em3000(g, m) == ParseStatus::bad_frame);
  CHECK(binary::parse_em3000(std::span(f).first(9), m) == ParseStatus::bad_frame);
}

TEST_CASE("A KM binary frame decodes time, position, attitude and its heave-down sign",
          "[driver]") {
  std::vector<std::uint8_t> f(132, 0);
  const auto put = [&](std::size_t at, auto v) { std::memcpy(f.data() + at, &v, sizeof v); };
  std::memcpy(f.data(), "#KMB", 4);
  put(4, std::uint16_t{132});
  put(6, std::uint16_t{1});
  put(8, std::uint32_t{1406851200});
  put(12, std::uint32_t{250'000'000});
  put(16, std::uint32_t{1U << 17});  // reduced roll/pitch
  put(20, -22.5);
  put(28, -17.25);
  put(36, 12.5F);
  put(40, 1.5F);    // roll, + port up
  put(44, -2.0F);   // pitch, + bow up
  put(48, 359.5F);  // heading
  put(52, 0.75F);   // heave, + down
  put(68, 3.0F);    // north velocity
  put(72, 4.0F);    // east velocity
  NavMessage m;
  REQUIRE(binary::parse_kmb(f, m) == ParseStatus::ok);
  CHECK(m.t_utc_ns == k20140801 + 250'000'000);
  CHECK(m.lat_deg == -22.5);
  CHECK(m.lon_deg == -17.25);
  CHECK(m.ellipsoid_height_m == Approx(12.5));
  CHECK(m.roll_deg == Approx(1.5));
  CHECK(m.pitch_deg == Approx(-2.0));
  CHECK(m.heading_deg == Approx(359.5));
  CHECK(m.heave_up_m == Approx(-0.75));
  CHECK(m.sog_m_s == Approx(5.0));                           // 3-4-5 triangle
  CHECK(m.cog_deg == Approx(std::atan2(4.0, 3.0) * 180.0 / 3.14159265358979323846));
  CHECK(m.status_reduced);
  CHECK_FALSE(m.status_invalid);
  put(4, std::uint16_t{130});
  CHECK(binary::parse_kmb(f, m) == ParseStatus::bad_frame);
}
