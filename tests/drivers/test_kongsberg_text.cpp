// Kongsberg profile sentences (S00/S01/S10/S12) and K-Controller commands ($KSSIS, $SMR20):
// fixed examples following the layout Sound Speed Manager writes (one point per line, "\" CR LF
// after the checksum), checksums computed independently, plus broken variants.

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "drivers/kctrl_command.hpp"
#include "drivers/kongsberg_svp.hpp"

using mbemu::drivers::KongsbergSvp;
using mbemu::drivers::KssisCommand;
using mbemu::drivers::ParseStatus;

namespace {

// SSM's S01 layout, checksum 0x3d computed with Python (XOR of every byte between '$' and '*').
const std::string kS01 =
    "$MVS01,00000,0004,093000,17,12,2026,0.00,1512.3,10.50,34.00,\r\n"
    "5.00,1510.0,10.00,34.10,\r\n50.00,1490.5,6.00,34.50,\r\n12000.00,1675.8,0.00,0.00,\r\n"
    "6518.39,N,16823.25,W,0.0,,Source: hyo2.soundspeed,*3d\\\r\n";

/// "$" + body + "*hh" with the XOR checksum (written here, independently of the parser).
std::string sentence(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02x", sum);
  return "$" + body + tail + "\\\r\n";
}

}  // namespace

TEST_CASE("An S01 profile as Sound Speed Manager sends it parses point by point", "[driver]") {
  KongsbergSvp svp;
  REQUIRE(mbemu::drivers::parse_kongsberg_svp(kS01, svp) == ParseStatus::ok);
  CHECK(std::string(svp.format) == "S01");
  CHECK(svp.apply_now);
  REQUIRE(svp.profile.points.size() == 4);
  CHECK(svp.profile.points[0].depth_m == 0.0);
  CHECK(svp.profile.points[0].speed_m_s == Approx(1512.3));
  CHECK(svp.profile.points[1].temperature_c == Approx(10.0));
  CHECK(svp.profile.points[2].salinity_psu == Approx(34.5));
  CHECK(svp.profile.points[3].depth_m == Approx(12000.0));
  CHECK(svp.profile.points[3].speed_m_s == Approx(1675.8));
  // 2026-12-17 09:30:00 UTC
  CHECK(svp.profile.t_utc_ns == 1'797'499'800LL * 1'000'000'000LL);
  CHECK(svp.profile.lat_deg == Approx(65.0 + 18.39 / 60.0));
  CHECK(svp.profile.lon_deg == Approx(-(168.0 + 23.25 / 60.0)));
}

TEST_CASE("S00, S10 and S12 parse; S1x is flagged for the operator", "[driver]") {
  KongsbergSvp svp;
  const std::string s00 = sentence("MVS00,00000,0002,120000,01,01,2025,0.00,1500.0,,,\r\n"
                                   "100.00,1490.0,,,\r\n,,,,0.0,,");
  REQUIRE(mbemu::drivers::parse_kongsberg_svp(s00, svp) == ParseStatus::ok);
  CHECK(svp.apply_now);
  REQUIRE(svp.profile.points.size() == 2);
  CHECK(svp.profile.points[1].speed_m_s == Approx(1490.0));
  CHECK(svp.profile.lat_deg == 0.0);

  const std::string s10 = sentence("MVS10,00000,0002,120000,01,01,2025,0.00,1500.0,,,100.00,1490.0,,,");
  REQUIRE(mbemu::drivers::parse_kongsberg_svp(s10, svp) == ParseStatus::ok);
  CHECK_FALSE(svp.apply_now);

  const std::string s12 =
      sentence("MVS12,00000,0002,120000,01,01,2025,0.00,1500.0,10.0,35.0,\r\n100.00,1490.0,5.0,35.0,\r\n"
               "0530.00,S,00512.00,E,0.0,,x,");
  REQUIRE(mbemu::drivers::parse_kongsberg_svp(s12, svp) == ParseStatus::ok);
  CHECK(std::string(svp.format) == "S12");
  CHECK_FALSE(svp.apply_now);
  CHECK(svp.profile.lat_deg == Approx(-5.5));
  CHECK(svp.profile.lon_deg == Approx(5.2));
}

TEST_CASE("Broken profile sentences are refused with their reason", "[driver]") {
  KongsbergSvp svp;
  std::string bad = kS01;
  bad[bad.find("1512.3")] = '2';  // one digit changed: the checksum no longer matches
  CHECK(mbemu::drivers::parse_kongsberg_svp(bad, svp) == ParseStatus::bad_checksum);
  CHECK(svp.profile.points.empty());
  const std::string no_sum = kS01.substr(0, kS01.find('*'));
  CHECK(mbemu::drivers::parse_kongsberg_svp(no_sum, svp) == ParseStatus::missing_checksum);
  // Four points announced, two given.
  CHECK(mbemu::drivers::parse_kongsberg_svp(
            sentence("MVS01,00000,0004,120000,01,01,2025,0.00,1500.0,10,35,10.0,1499.0,10,35"), svp) ==
        ParseStatus::too_few_fields);
  CHECK(mbemu::drivers::parse_kongsberg_svp(
            sentence("MVS01,00000,0002,120000,01,01,2025,0.00,fast,10,35,10.0,1499.0,10,35,"), svp) ==
        ParseStatus::bad_field);
  CHECK(mbemu::drivers::parse_kongsberg_svp(
            sentence("MVS01,00000,0002,120000,41,01,2025,0.00,1500,10,35,10.0,1499.0,10,35,"), svp) ==
        ParseStatus::bad_field);
  // Temperature and salinity only: we derive no speed.
  CHECK(mbemu::drivers::parse_kongsberg_svp(
            sentence("MVS02,00000,0002,120000,01,01,2025,0.00,,10,35,10.0,,10,35,"), svp) ==
        ParseStatus::unsupported);
  CHECK(mbemu::drivers::parse_kongsberg_svp("0.0 1500\n100 1490\n", svp) == ParseStatus::bad_frame);
  CHECK_FALSE(mbemu::drivers::looks_like_kongsberg_svp("( SoundVelocity 1.0 0 ...)"));
  CHECK(mbemu::drivers::looks_like_kongsberg_svp(kS01));
}

TEST_CASE("K-Controller commands split into code, sounder and arguments", "[driver]") {
  KssisCommand c;
  REQUIRE(mbemu::drivers::parse_kssis("$KSSIS,454,EM2040_1\n\r", c) == ParseStatus::ok);
  CHECK(c.code == 454);
  CHECK(c.sounder == "EM2040_1");
  CHECK(c.n_args == 0);
  REQUIRE(mbemu::drivers::parse_kssis("$KSSIS,473,EM2040_1,ON", c) == ParseStatus::ok);
  CHECK(c.code == 473);
  REQUIRE(c.n_args == 1);
  CHECK(c.args[0] == "ON");
  REQUIRE(mbemu::drivers::parse_kssis("$KSSIS,997", c) == ParseStatus::ok);
  CHECK(c.code == 997);
  CHECK(c.sounder.empty());
  CHECK(mbemu::drivers::parse_kssis("$KSSIS,start,EM2040_1", c) == ParseStatus::bad_field);
  CHECK(mbemu::drivers::parse_kssis("$KSSIS,", c) == ParseStatus::too_few_fields);
  CHECK(mbemu::drivers::parse_kssis("$KSSIS,458,EM2040_1*00", c) == ParseStatus::bad_checksum);
  CHECK(mbemu::drivers::parse_kssis("$MVS01,00000", c) == ParseStatus::bad_frame);
}

TEST_CASE("SIS 4's profile request names the model it asks", "[driver]") {
  int model = 0;
  // Checksum 0x25 computed with Python.
  REQUIRE(mbemu::drivers::parse_r20("$SMR20,EMX=2040,*25\\\r\n", model) == ParseStatus::ok);
  CHECK(model == 2040);
  REQUIRE(mbemu::drivers::parse_r20(sentence("SMR20,EMX=0712,"), model) == ParseStatus::ok);
  CHECK(model == 712);
  CHECK(mbemu::drivers::parse_r20("$SMR20,EMX=2040,*26\\\r\n", model) == ParseStatus::bad_checksum);
  CHECK(mbemu::drivers::parse_r20("$SMR20,EMX=2040,", model) == ParseStatus::missing_checksum);
  CHECK(mbemu::drivers::parse_r20(sentence("SMR20,MODEL=2040,"), model) == ParseStatus::bad_field);
}

TEST_CASE("K-Controller replies follow its multicast and detected-sounder layouts", "[driver]") {
  CHECK(mbemu::drivers::kssis_multicast_reply("EM2040_1", "225.1.20.40", 6020) ==
        "$KSSIS,455,EM2040_1,225.1.20.40,6020");
  mbemu::drivers::DetectedSounder s;
  s.name = "EM2040_1";
  s.ip = "127.0.0.1";
  s.type = "EM2040";
  s.pinging = true;
  s.data_address = "225.1.20.40";
  s.data_port = 6020;
  s.command_port = 14002;
  s.description = "mbemu";
  const std::vector<mbemu::drivers::DetectedSounder> list{s};
  CHECK(mbemu::drivers::kssis_detected_reply(list) ==
        "$KSSIS,12,NAME=EM2040_1~~IP=127.0.0.1~~TYPE=EM2040~~SYSTEM_ID=1~~STARTED=1~~IS_PINGING=1"
        "~~DATA_MACST_IP=225.1.20.40~~DATA_MACST_PORT=6020~~CMDPORT_PORT=14002~~SYSTEM_DESC=mbemu$$$");
}
