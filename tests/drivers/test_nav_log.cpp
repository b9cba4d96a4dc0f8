// Real logs from data/navlogs: every sentence is accepted, counts per type match numbers
// counted independently with grep (the command is given above each table), and the first and
// last positions and times match values read from the files by eye.

#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "drivers/nav_log.hpp"
#include "drivers/nmea.hpp"
#include "tests/test_data.hpp"

using namespace mbemu::drivers;
using mbemu::model::kNsPerSecond;
using mbemu::model::UtcNs;

namespace {

// Per-type counts were made with (one command for all files):
//   grep -v '^#' FILE | sed -E 's/^[0-9]{4}-[0-9T:.-]+Z //' | cut -d, -f1,2 |
//     sed -E 's/^\$(P[A-Z]+),([0-9]+).*/\1\2/; s/^\$(P[A-Z]+)$/\1/; s/,.*//;
//            s/^[$!][A-Z0-9]{2}([A-Z]{3})$/\1/' | sort | uniq -c
std::uint64_t intact(const NavLog& log, MessageType t) { return log.counters.intact(t); }
std::uint64_t ok(const NavLog& log, MessageType t) { return log.counters.count(t, ParseStatus::ok); }

constexpr UtcNs k20140801 = 1406851200LL * kNsPerSecond;  // date -u -d 2014-08-01 +%s

}  // namespace

TEST_CASE("The Seapath 330 log decodes completely with the logger's and the sentences' times",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const NavLog log = read_nav_log(path);
  // wc -l: 5000 lines, all stamped, all sentences pass their checksums.
  CHECK(log.lines == 5000);
  CHECK(log.stamped_lines == 5000);
  CHECK(log.entries.size() == 5000);
  CHECK(log.counters.rejected() == 0);
  CHECK(log.lexer.garbage_bytes == 0);
  // 625 of each: ZDA GGA VTG RMC HDT PSXN20 PSXN22 PSXN23.
  for (MessageType t : {MessageType::zda, MessageType::gga, MessageType::vtg, MessageType::rmc,
                        MessageType::hdt, MessageType::psxn20, MessageType::psxn22,
                        MessageType::psxn23}) {
    INFO(to_string(t));
    CHECK(ok(log, t) == 625);
  }
  CHECK(log.counters.count(ParseStatus::ok) == 5000);
  // GGA wins over RMC: one position per epoch.
  REQUIRE(log.positions.size() == 625);
  CHECK(log.attitudes.size() == 625);
  CHECK(log.headings.size() == 625);
  CHECK(log.clocks.size() == 625);

  // First GGA: 000000.16, 2200.110899 S, 01756.359432 W (-2.76 + 4.67 m).
  const auto& p0 = log.positions.front();
  CHECK(p0.t_utc_ns == k20140801 + 160'000'000);
  CHECK(p0.lat_deg == Approx(-(22.0 + 0.110899 / 60.0)).epsilon(1e-12));
  CHECK(p0.lon_deg == Approx(-(17.0 + 56.359432 / 60.0)).epsilon(1e-12));
  CHECK(p0.ellipsoid_height_m == Approx(1.91));
  CHECK(p0.raw_sentence.rfind("$INGGA,000000.16", 0) == 0);
  // Speed merged from the VTG of the previous epoch? No: the first GGA precedes the first VTG.
  CHECK(p0.sog_m_s < 0.0F);
  // Last GGA: 001024.16, 2201.377333 S, 01757.480500 W.
  const auto& p1 = log.positions.back();
  CHECK(p1.t_utc_ns == k20140801 + (10 * 60 + 24) * kNsPerSecond + 160'000'000);
  CHECK(p1.lat_deg == Approx(-(22.0 + 1.377333 / 60.0)).epsilon(1e-12));
  CHECK(p1.lon_deg == Approx(-(17.0 + 57.480500 / 60.0)).epsilon(1e-12));
  CHECK(p1.sog_m_s > 0.0F);  // merged from the preceding second's RMC/VTG

  // PSXN,23 has no time of its own: it takes the logger stamp. First one at 00:00:00.522 with
  // 0.35, -1.74, 218.26, 0.58 (down); last at 00:10:24.525 with 0.84, 3.18, 217.60, -1.49.
  const auto& a0 = log.attitudes.front();
  CHECK(a0.t_utc_ns == k20140801 + 522'000'000);
  CHECK(a0.roll_deg == Approx(0.35));
  CHECK(a0.pitch_deg == Approx(-1.74));
  CHECK(a0.heading_deg == Approx(218.26));
  CHECK(a0.heave_up_m == Approx(-0.58));
  // PSXN,20 said "1,0,0,0": horizontal reduced, roll/pitch and heading normal.
  CHECK(a0.status == 0);
  const auto& a1 = log.attitudes.back();
  CHECK(a1.t_utc_ns == k20140801 + (10 * 60 + 24) * kNsPerSecond + 525'000'000);
  CHECK(a1.roll_deg == Approx(0.84));
  CHECK(a1.heave_up_m == Approx(1.49));

  // Replay times are the logger stamps: first 00:00:00.285, last 00:10:24.525.
  CHECK(log.entries.front().t_utc_ns == k20140801 + 285'000'000);
  CHECK(log.entries.back().t_utc_ns == k20140801 + 624 * kNsPerSecond + 525'000'000);
  CHECK(log.clocks.front().t_utc_ns == k20140801 + 170'000'000);
}

TEST_CASE("The gyro log's 5000 HDT with lower-case checksums are all accepted", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_gyr1-2014-08-01");
  const NavLog log = read_nav_log(path);
  CHECK(ok(log, MessageType::hdt) == 5000);
  CHECK(log.counters.rejected() == 0);
  REQUIRE(log.headings.size() == 5000);
  // First "2014-08-01T00:00:00.183000Z $HEHDT,218.53,T*12", last "...00:16:40.076000Z
  // $HEHDT,218.26,T*10".
  CHECK(log.headings.front().t_utc_ns == k20140801 + 183'000'000);
  CHECK(log.headings.front().heading_deg == Approx(218.53));
  CHECK(log.headings.back().t_utc_ns == k20140801 + 1000 * kNsPerSecond + 76'000'000);
  CHECK(log.headings.back().heading_deg == Approx(218.26));
}

TEST_CASE("The OxTS log's PASHR before the first date get the day of the RMC after them",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/rst39.log");
  const NavLog log = read_nav_log(path);
  // 6 '#' lines; 100 PASHR, 40 GGA, 4 RMC, 4 HDT, 4 ZDA.
  CHECK(log.comment_lines == 6);
  CHECK(log.counters.rejected() == 0);
  CHECK(ok(log, MessageType::pashr) == 100);
  CHECK(ok(log, MessageType::gga) == 40);
  CHECK(intact(log, MessageType::rmc) == 4);
  CHECK(ok(log, MessageType::hdt) == 4);
  CHECK(ok(log, MessageType::zda) == 4);
  REQUIRE(log.attitudes.size() == 100);
  // 2014-02-19 = 1392768000 s; first PASHR 20:41:32.000, last 20:41:35.960.
  const UtcNs day = 1392768000LL * kNsPerSecond;
  CHECK(log.attitudes.front().t_utc_ns == day + (20 * 3600 + 41 * 60 + 32) * kNsPerSecond);
  CHECK(log.attitudes.back().t_utc_ns ==
        day + (20 * 3600 + 41 * 60 + 35) * kNsPerSecond + 960'000'000);
  CHECK(log.attitudes.back().heading_deg == Approx(74.42));
  CHECK(log.attitudes.back().roll_deg == Approx(0.29));
  CHECK(log.attitudes.back().heave_up_m == Approx(-1.00));
  // Positions: the first RMC (line 8, 204132.00 4205.733476 N 08802.041110 W) comes before any
  // GGA and gives one; then the 40 GGA (the other RMC follow a GGA within 3 s and give none).
  REQUIRE(log.positions.size() == 41);
  CHECK(log.positions.front().raw_sentence.rfind("$GPRMC,204132.00", 0) == 0);
  CHECK(log.positions.front().lat_deg == Approx(42.0 + 5.733476 / 60.0).epsilon(1e-12));
  CHECK(log.positions.front().sog_m_s == Approx(9.415 * 1852.0 / 3600.0));
  const auto& g0 = log.positions[1];
  CHECK(g0.t_utc_ns == day + (20 * 3600 + 41 * 60 + 32) * kNsPerSecond + 100'000'000);
  CHECK(g0.lat_deg == Approx(42.0 + 5.733715 / 60.0).epsilon(1e-12));
  CHECK(g0.lon_deg == Approx(-(88.0 + 2.040978 / 60.0)).epsilon(1e-12));
  CHECK(g0.ellipsoid_height_m == Approx(221.921));
  CHECK(g0.gga_quality == 2);
  CHECK(log.positions.back().lat_deg == Approx(42.0 + 5.738527 / 60.0).epsilon(1e-12));
}

TEST_CASE("The Saab R4 log: AIS and unknown types are intact but not decoded", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/saab-r4.log");
  const NavLog log = read_nav_log(path);
  // 4 '#' lines + 1 blank; 12 each of ZDA GLL GGA VTG RMC DTM HDT ROT PFEC VDO, 2 VDM.
  CHECK(log.comment_lines == 5);
  CHECK(log.counters.rejected() == 0);
  for (MessageType t : {MessageType::zda, MessageType::gga, MessageType::vtg, MessageType::rmc,
                        MessageType::hdt}) {
    INFO(to_string(t));
    CHECK(ok(log, t) == 12);
  }
  // GLL, DTM, ROT, PFEC, VDO (12 each) and VDM (2): 62 unsupported.
  CHECK(log.counters.count(MessageType::other, ParseStatus::unsupported) == 62);
  // First GGA 130711 5012.790800 N 00806.879600 W on 2011-06-01 (ZDA before it).
  REQUIRE(log.positions.size() == 12);
  CHECK(log.positions.front().t_utc_ns == (1306886400LL + 13 * 3600 + 7 * 60 + 11) * kNsPerSecond);
  CHECK(log.positions.front().lat_deg == Approx(50.0 + 12.7908 / 60.0).epsilon(1e-12));
  CHECK(log.positions.front().lon_deg == Approx(-(8.0 + 6.8796 / 60.0)).epsilon(1e-12));
  CHECK(log.positions.back().t_utc_ns == (1306886400LL + 13 * 3600 + 7 * 60 + 22) * kNsPerSecond);
  // Untimed HDT take the latest time the log stated.
  REQUIRE(log.headings.size() == 12);
  CHECK(log.headings.front().t_utc_ns != 0);
}

TEST_CASE("The PolaRx2 log: GST errors reach the positions; empty VTG courses are no data",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/polarx2.log");
  const NavLog log = read_nav_log(path);
  CHECK(log.counters.rejected() == 0);
  CHECK(ok(log, MessageType::gst) == 5);
  CHECK(ok(log, MessageType::gga) == 5);
  CHECK(ok(log, MessageType::zda) == 5);
  // grep VTG polarx2.log: 2 with a course, 3 with an empty one.
  CHECK(ok(log, MessageType::vtg) == 2);
  CHECK(log.counters.count(MessageType::vtg, ParseStatus::no_data) == 3);
  REQUIRE(log.position_errors.size() == 5);
  CHECK(log.position_errors.front().lat_sigma_m == Approx(317.563));
  // The first GGA follows its GST: fix quality = hypot(317.563, 10.659).
  REQUIRE(!log.positions.empty());
  CHECK(log.positions.front().fix_quality_m == Approx(std::hypot(317.563, 10.659)).epsilon(1e-6));
}

TEST_CASE("The B&G Zeus log: 5000 sentences, HDG converted to true", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/bundg_zeus_9.log");
  const NavLog log = read_nav_log(path);
  CHECK(log.counters.rejected() == 0);
  CHECK(log.counters.intact() == 4999);  // 5009 lines - 10 comment lines
  CHECK(ok(log, MessageType::hdg) == 1457);
  CHECK(ok(log, MessageType::gga) == 138);
  CHECK(intact(log, MessageType::rmc) == 146);
  CHECK(intact(log, MessageType::vtg) == 148);
  CHECK(ok(log, MessageType::zda) == 154);
  // First HDG "$SDHDG,229.8,,,1.3,E": 231.1 true.
  REQUIRE(!log.headings.empty());
  CHECK(log.headings.front().heading_deg == Approx(231.1));
  // GGA stop at 094959 (5250.8776 N) while RMC go on to 095003: the RMC of 095000..095002 are
  // within 3 s of that GGA and give no position, the one of 095003 (5250.8736 N) does.
  // 2018-08-20 = 1534723200 s.
  REQUIRE(log.positions.size() == 138 + 1);
  const auto& last_gga = log.positions[log.positions.size() - 2];
  CHECK(last_gga.t_utc_ns == (1534723200LL + 9 * 3600 + 49 * 60 + 59) * kNsPerSecond);
  CHECK(last_gga.lat_deg == Approx(52.0 + 50.8776 / 60.0).epsilon(1e-12));
  CHECK(log.positions.back().t_utc_ns == (1534723200LL + 9 * 3600 + 50 * 60 + 3) * kNsPerSecond);
  CHECK(log.positions.back().lat_deg == Approx(52.0 + 50.8736 / 60.0).epsilon(1e-12));
}

TEST_CASE("Replay keeps the logger's timing, scales it, and moves the track to an origin",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const NavLog log = read_nav_log(path);
  {
    NavReplay r(log, ReplayOptions{});
    std::int64_t last = -1;
    std::size_t n = 0;
    while (auto item = r.next()) {
      CHECK(item->offset_ns >= last);
      last = item->offset_ns;
      ++n;
    }
    CHECK(n == 5000);
    // 00:00:00.285 to 00:10:24.525.
    CHECK(last == 624 * kNsPerSecond + 240'000'000);
  }
  {
    ReplayOptions o;
    o.rate = 4.0;
    NavReplay r(log, o);
    std::int64_t last = 0;
    while (auto item = r.next()) last = item->offset_ns;
    CHECK(last == (624 * kNsPerSecond + 240'000'000) / 4);
  }
  {
    ReplayOptions o;
    o.rate = 0.0;
    NavReplay r(log, o);
    while (auto item = r.next()) CHECK(item->offset_ns == 0);
  }
  {
    // Move the first fix to 43.0 N 5.5 E (off Marseille); parse the replayed bytes again.
    ReplayOptions o;
    o.origin_lat_deg = 43.0;
    o.origin_lon_deg = 5.5;
    NavReplay r(log, o);
    const double dlat = 43.0 - log.positions.front().lat_deg;
    const double dlon = 5.5 - log.positions.front().lon_deg;
    CHECK(r.shift_lat_deg() == Approx(dlat));
    std::vector<double> lats, lons;
    while (auto item = r.next()) {
      NavMessage m;
      REQUIRE(nmea::parse(item->bytes, m) == ParseStatus::ok);  // new checksums are right
      if (m.type == MessageType::gga) {
        lats.push_back(m.lat_deg);
        lons.push_back(m.lon_deg);
      }
    }
    REQUIRE(lats.size() == log.positions.size());
    CHECK(lats.front() == Approx(43.0).margin(1e-8));  // 6 decimals of minutes: 2e-8 deg
    CHECK(lons.front() == Approx(5.5).margin(1e-8));
    CHECK(lats.back() == Approx(log.positions.back().lat_deg + dlat).margin(1e-8));
    CHECK(lons.back() == Approx(log.positions.back().lon_deg + dlon).margin(1e-8));
  }
}

TEST_CASE("Logger time stamps parse with any number of decimals", "[driver]") {
  std::string_view rest;
  const auto t = parse_logger_stamp("2014-08-01T00:00:00.164337Z $INZDA,...", rest);
  REQUIRE(t);
  CHECK(*t == k20140801 + 164'337'000);
  CHECK(rest == "$INZDA,...");
  CHECK(parse_logger_stamp("2014-08-01T00:00:01Z x", rest) == k20140801 + kNsPerSecond);
  CHECK_FALSE(parse_logger_stamp("$INZDA,000000.17,01,08,2014,,*7E", rest));
  CHECK_FALSE(parse_logger_stamp("2014-13-01T00:00:00Z x", rest));
}

TEST_CASE("A missing log file is a configuration error naming the file", "[driver]") {
  CHECK_THROWS_WITH(read_nav_log("/nonexistent/nav.log"), Catch::Contains("/nonexistent/nav.log"));
}

TEST_CASE("Replay moved in time rewrites sentence times and dates across midnight", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const NavLog log = read_nav_log(path);
  // The log starts at 2014-08-01T00:00:00.285 (logger); ask for 2014-07-31T23:59:30.285: -30 s,
  // so the first minute falls on the previous day.
  ReplayOptions o;
  o.rate = 0.0;
  o.start_utc_ns = k20140801 - 30 * kNsPerSecond + 285'000'000;
  NavReplay r(log, o);
  CHECK(r.time_shift_ns() == -30 * kNsPerSecond);
  std::vector<mbemu::model::PositionSample> pos;
  std::vector<mbemu::model::ClockSample> clk;
  NavHandlers h;
  h.position = [&](const mbemu::model::PositionSample& p) { pos.push_back(p); };
  h.clock = [&](const mbemu::model::ClockSample& c) { clk.push_back(c); };
  NavDecoder dec({}, h);
  bool first = true;
  while (auto item = r.next()) {
    if (first) {
      // "$INZDA,000000.17,01,08,2014,,*7E" becomes 23:59:30.17 on 31 July.
      CHECK(item->bytes.rfind("$INZDA,235930.17,31,07,2014,,*", 0) == 0);
      first = false;
    }
    const std::string line = std::string(item->bytes) + "\r\n";
    dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(line.data()), line.size()),
             ArrivalStamp{item->t_utc_ns, 0});
  }
  CHECK(dec.counters().rejected() == 0);
  REQUIRE(pos.size() == log.positions.size());
  REQUIRE(clk.size() == log.clocks.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    CHECK(pos[i].t_utc_ns == log.positions[i].t_utc_ns - 30 * kNsPerSecond);
    CHECK(pos[i].lat_deg == log.positions[i].lat_deg);
  }
  for (std::size_t i = 0; i < clk.size(); ++i)
    CHECK(clk[i].t_utc_ns == log.clocks[i].t_utc_ns - 30 * kNsPerSecond);
}

TEST_CASE("Replay started at any sub-second phase states arrival times to within 5 ms",
          "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const NavLog log = read_nav_log(path);
  // First frame at logger time 00:00:00.285; start 10.703 s later, so the shift is 10.70 s
  // (10 ms steps). A whole-second shift (11 s) would put every sentence 0.3 s in the future.
  ReplayOptions o;
  o.rate = 0.0;
  o.start_utc_ns = k20140801 + 10'988'000'000;
  NavReplay r(log, o);
  CHECK(r.time_shift_ns() == 10'700'000'000);
  const auto item = r.next();
  REQUIRE(item);
  // "$INZDA,000000.17,01,08,2014,,*7E" moved by 10.70 s.
  CHECK(item->bytes.rfind("$INZDA,000010.87,01,08,2014,,*", 0) == 0);
  CHECK(std::abs(item->t_utc_ns - *o.start_utc_ns) <= 5'000'000);
}

TEST_CASE("A looped replay moves each lap later so that times keep increasing", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/rst39.log");
  const NavLog log = read_nav_log(path);
  ReplayOptions o;
  o.rate = 1.0;
  o.loop = true;
  NavReplay r(log, o);
  // Log span: first frame 20:41:32.000 (PASHR), last 20:41:36.000 (ZDA): 4 s, so a lap is 6 s
  // (the span + 1 s, rounded up to whole seconds).
  std::vector<mbemu::model::AttitudeSample> att;
  NavHandlers h;
  h.attitude = [&](const mbemu::model::AttitudeSample& a) { att.push_back(a); };
  NavDecoder dec({}, h);
  std::int64_t last_offset = -1;
  for (std::size_t i = 0; i < 2 * log.entries.size(); ++i) {
    auto item = r.next();
    REQUIRE(item);
    CHECK(item->offset_ns >= last_offset);
    last_offset = item->offset_ns;
    const std::string line = std::string(item->bytes) + "\r\n";
    dec.feed(std::span(reinterpret_cast<const std::uint8_t*>(line.data()), line.size()),
             ArrivalStamp{item->t_utc_ns, 0});
  }
  CHECK(r.laps() == 1);
  CHECK(dec.counters().rejected() == 0);
  REQUIRE(att.size() == 2 * log.attitudes.size());
  const std::size_t n = log.attitudes.size();
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(att[i].t_utc_ns == log.attitudes[i].t_utc_ns);
    CHECK(att[n + i].t_utc_ns == log.attitudes[i].t_utc_ns + 6 * kNsPerSecond);
  }
  // Replay offsets of lap 2 start 6 s after lap 1's.
  CHECK(last_offset == 6 * kNsPerSecond + 4 * kNsPerSecond);
}

TEST_CASE("A log with times of day only needs a supplied day; with it the times are right",
          "[driver]") {
  // Two GGA from rst39.log, nothing with a date.
  const std::string content =
      "$GPGGA,204132.10,4205.733715,N,08802.040978,W,2,08,1.0,221.921,M,,,3,0138*15\r\n"
      "$GPGGA,204132.20,4205.733946,N,08802.040837,W,2,08,1.0,221.912,M,,,3,0138*14\r\n";
  const NavLog without = parse_nav_log(content, "inline");
  CHECK(without.counters.count(MessageType::gga, ParseStatus::no_time) == 2);
  CHECK(without.positions.empty());
  NavLogOptions o;
  o.time_reference_utc_ns = 1392768000LL * kNsPerSecond + 12 * 3600 * kNsPerSecond;  // 2014-02-19 noon
  const NavLog with = parse_nav_log(content, "inline", o);
  REQUIRE(with.positions.size() == 2);
  CHECK(with.positions[1].t_utc_ns ==
        1392768000LL * kNsPerSecond + (20 * 3600 + 41 * 60 + 32) * kNsPerSecond + 200'000'000);
}

TEST_CASE("A binary log of EM3000 frames reads as one stream", "[driver]") {
  std::string content;
  const std::string frame("\x90\x90\xAD\x01\x58\xFD\xF0\xFF\x42\x55", 10);
  for (int i = 0; i < 50; ++i) content += frame + (i % 7 == 0 ? std::string("\x13\x37", 2) : "");
  NavLogOptions o;
  o.binary = true;
  o.lexer.nmea = false;
  o.lexer.em3000 = true;
  o.time_reference_utc_ns = 1;
  const NavLog log = parse_nav_log(content, "inline", o);
  CHECK(ok(log, MessageType::em3000) == 50);
  REQUIRE(log.attitudes.size() == 50);
  CHECK(log.attitudes[49].roll_deg == Approx(4.29));
  CHECK(log.lexer.garbage_bytes == 2 * 8);  // 0x13 0x37 after frames 0, 7, ..., 49
}
