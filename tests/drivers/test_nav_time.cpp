// Times of live input: a stated time far from its arrival is rejected and does not poison the
// stream's date; a source whose time really jumps is accepted again once the jump is confirmed;
// a flood is rate limited. Replay keeps its pacing across a backward jump, refuses a log without
// times, and reads gzip-compressed logs.

#include <catch2/catch.hpp>

#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/nav_decoder.hpp"
#include "drivers/nav_log.hpp"
#include "drivers/time_gate.hpp"
#include "drivers/transports.hpp"
#include "src/model/config_error.hpp"
#include "tests/test_data.hpp"

using namespace mbemu::drivers;
using mbemu::model::kNsPerSecond;
using mbemu::model::UtcNs;

namespace {

constexpr UtcNs k20140801 = 1406851200LL * kNsPerSecond;  // date -u -d 2014-08-01 +%s
constexpr UtcNs kHour = 3600 * kNsPerSecond;

/// "$BODY*hh" with the XOR checksum of BODY (written here, independently of the drivers).
std::string nmea(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[4];
  std::snprintf(tail, sizeof tail, "*%02X", sum);
  return "$" + body + tail;
}

/// hhmmss.ss of a UTC time.
std::string hms(UtcNs t) {
  const auto c = mbemu::model::to_civil(t);
  char b[16];
  std::snprintf(b, sizeof b, "%02d%02d%02d.%02d", c.hour, c.minute, c.second,
                static_cast<int>(c.nanosecond / 10'000'000));
  return b;
}

std::string gga(UtcNs t) { return nmea("GPGGA," + hms(t) + ",6000.0000,N,00500.0000,E,1,12,0.7,10.0,M,40.0,M,,"); }
std::string rmc(UtcNs t, const std::string& ddmmyy) {
  return nmea("GPRMC," + hms(t) + ",A,6000.0000,N,00500.0000,E,9.1,215.1," + ddmmyy + ",,,A");
}

struct Fed {
  std::vector<mbemu::model::PositionSample> positions;
  std::vector<UtcNs> jumps;
};

/// The bytes of a file.
std::string slurp(const std::filesystem::path& p) {
  std::string out(static_cast<std::size_t>(std::filesystem::file_size(p)), '\0');
  std::ifstream(p, std::ios::binary).read(out.data(), static_cast<std::streamsize>(out.size()));
  return out;
}

NavDecoderOptions live_options(double max_offset_s = 5.0) {
  NavDecoderOptions o;
  o.time_gate.max_offset_s = max_offset_s;
  return o;
}

DecodeResult feed_line(NavDecoder& d, const std::string& line, UtcNs arrival, std::int64_t steady_ns = 0) {
  Frame f;
  f.kind = FrameKind::nmea;
  f.bytes = {reinterpret_cast<const std::uint8_t*>(line.data()), line.size()};
  f.arrival = ArrivalStamp{arrival, steady_ns};
  return d.decode(f);
}

NavDecoder decoder_into(Fed& fed, NavDecoderOptions o) {
  NavHandlers h;
  h.position = [&fed](const mbemu::model::PositionSample& p) { fed.positions.push_back(p); };
  h.time_jump = [&fed](UtcNs t, std::int64_t) { fed.jumps.push_back(t); };
  return NavDecoder(o, std::move(h));
}

}  // namespace

TEST_CASE("An RMC dated 2099 is implausible and later fixes keep today's date", "[driver]") {
  Fed fed;
  NavDecoder d = decoder_into(fed, live_options());
  const UtcNs t0 = k20140801 + 12 * kHour;
  CHECK(feed_line(d, rmc(t0, "010814"), t0 + 100'000'000).status == ParseStatus::ok);
  CHECK(feed_line(d, gga(t0), t0 + 100'000'000).status == ParseStatus::ok);
  // One checksummed RMC of 1 Aug 2099, then the feed goes on as before.
  CHECK(feed_line(d, rmc(t0 + kNsPerSecond, "010899"), t0 + kNsPerSecond).status ==
        ParseStatus::implausible_time);
  for (int k = 2; k < 6; ++k) {
    const UtcNs t = t0 + k * kNsPerSecond;
    CHECK(feed_line(d, gga(t), t + 100'000'000).status == ParseStatus::ok);
  }
  REQUIRE(fed.positions.size() == 6);  // RMC at t0 (no GGA yet), then the GGAs
  for (const auto& p : fed.positions) {  // all on 1 Aug 2014 (the RMC's date stayed the reference)
    CHECK(p.t_utc_ns >= t0);
    CHECK(p.t_utc_ns <= t0 + 5 * kNsPerSecond);
  }
  CHECK(fed.positions.back().t_utc_ns == t0 + 5 * kNsPerSecond);
  CHECK(fed.jumps.empty());
  CHECK(d.counters().count(ParseStatus::implausible_time) == 1);
}

TEST_CASE("A source whose time jumps back is accepted again once the jump is confirmed",
          "[driver]") {
  Fed fed;
  NavDecoder d = decoder_into(fed, live_options());
  const UtcNs t0 = k20140801 + 12 * kHour;
  for (int k = 0; k < 3; ++k) {
    const UtcNs t = t0 + k * kNsPerSecond;
    REQUIRE(feed_line(d, gga(t), t).status == ParseStatus::ok);
  }
  // The source's clock goes back by an hour (a log started again); arrivals go on.
  std::vector<ParseStatus> after;
  for (int k = 3; k < 10; ++k) {
    const UtcNs arrival = t0 + k * kNsPerSecond;
    after.push_back(feed_line(d, gga(arrival - kHour), arrival).status);
  }
  // Four in a row agreeing with each other, the fifth confirms: accepted from there on.
  const std::vector<ParseStatus> expected{
      ParseStatus::implausible_time, ParseStatus::implausible_time, ParseStatus::implausible_time,
      ParseStatus::implausible_time, ParseStatus::ok, ParseStatus::ok, ParseStatus::ok};
  CHECK(after == expected);
  REQUIRE(fed.jumps.size() == 1);
  CHECK(fed.jumps[0] == t0 + 7 * kNsPerSecond - kHour);
  CHECK(fed.positions.back().t_utc_ns == t0 + 9 * kNsPerSecond - kHour);
  // Back on the sonar clock later (forward in time): accepted at once, nothing to restart.
  CHECK(feed_line(d, gga(t0 + 10 * kNsPerSecond), t0 + 10 * kNsPerSecond).status == ParseStatus::ok);
  CHECK(fed.jumps.size() == 1);
}

TEST_CASE("Glitches that disagree with each other never confirm a jump", "[driver]") {
  TimeGate gate(TimeGateOptions{5.0, 3});
  const UtcNs t0 = k20140801;
  for (int k = 0; k < 20; ++k) {
    const UtcNs arrival = t0 + k * kNsPerSecond;
    // Every other sample is off by a different large amount.
    const UtcNs stated = k % 2 == 0 ? arrival : arrival + (k + 1) * kHour;
    CHECK(gate.check(stated, arrival) ==
          (k % 2 == 0 ? TimeVerdict::plausible : TimeVerdict::implausible));
  }
  CHECK(gate.accepted_offset_ns() == 0);
  // Without an arrival time (a log) or with the check off, everything passes.
  CHECK(gate.check(t0 + 100 * kHour, 0) == TimeVerdict::plausible);
  CHECK(TimeGate{}.check(t0 + 100 * kHour, t0) == TimeVerdict::plausible);
}

TEST_CASE("A flood over the frame rate limit is dropped and counted as rate_limited", "[driver]") {
  Fed fed;
  NavDecoderOptions o;
  o.max_frames_per_s = 50.0;
  NavDecoder d = decoder_into(fed, o);
  const UtcNs t0 = k20140801 + 12 * kHour;
  REQUIRE(feed_line(d, rmc(t0, "010814"), t0, 1).status == ParseStatus::ok);
  // 200 sentences within 100 ms (steady clock): a burst of one second's worth passes.
  for (int k = 0; k < 200; ++k)
    (void)feed_line(d, gga(t0), t0, 1 + k * 500'000);
  const std::uint64_t passed = d.counters().count(ParseStatus::ok);
  const std::uint64_t limited = d.counters().count(ParseStatus::rate_limited);
  CHECK(passed + limited == 201);
  CHECK(passed >= 50);
  CHECK(passed <= 56);  // 50 of the bucket plus 5 refilled in 0.1 s
  // A second later the input flows again.
  CHECK(feed_line(d, gga(t0), t0, 2 * kNsPerSecond).status == ParseStatus::ok);
}

TEST_CASE("Replay keeps its pacing after the log's time jumps back", "[driver]") {
  // A logger-stamped log: 5 lines 1 s apart, then the stamps go back 60 s and go on.
  std::string text;
  const UtcNs t0 = k20140801;
  std::vector<UtcNs> stamps;
  for (int k = 0; k < 5; ++k) stamps.push_back(t0 + k * kNsPerSecond);
  for (int k = 0; k < 5; ++k) stamps.push_back(t0 - 60 * kNsPerSecond + k * kNsPerSecond);
  for (UtcNs s : stamps) text += mbemu::model::to_iso8601(s) + " " + nmea("HEHDT,10.0,T") + "\n";
  const NavLog log = parse_nav_log(text, "jump.log");
  REQUIRE(log.entries.size() == 10);
  NavReplay replay(log, ReplayOptions{});
  std::vector<std::int64_t> offsets;
  for (int guard = 0; guard < 20; ++guard) {
    auto item = replay.next();
    if (!item) break;
    offsets.push_back(item->offset_ns);
  }
  REQUIRE(offsets.size() == 10);
  // 0..4 s, then the first frame after the jump goes on at 4 s and the rest 1 s apart.
  const std::vector<std::int64_t> expected{0, 1, 2, 3, 4, 4, 5, 6, 7, 8};
  for (std::size_t k = 0; k < offsets.size(); ++k)
    CHECK(offsets[k] == expected[k] * kNsPerSecond);
}

TEST_CASE("A log without usable times is refused for a timed replay", "[driver]") {
  // HDT carries no time and the lines no logger stamp.
  const NavLog log = parse_nav_log(nmea("HEHDT,10.0,T") + "\n" + nmea("HEHDT,11.0,T") + "\n", "untimed.log");
  REQUIRE(log.entries.size() == 2);
  ReplayOptions timed;
  CHECK_THROWS_AS(require_replayable(log, timed), mbemu::model::ConfigError);
  CHECK_THROWS_WITH(require_replayable(log, timed), Catch::Contains("untimed.log") &&
                                                         Catch::Contains("no usable times"));
  ReplayOptions fast;
  fast.rate = 0.0;
  CHECK_NOTHROW(require_replayable(log, fast));
  fast.start_utc_ns = k20140801;  // nothing to move by
  CHECK_THROWS_AS(require_replayable(log, fast), mbemu::model::ConfigError);
  // Bytes that are no navigation at all: nothing to send.
  const NavLog junk = parse_nav_log(std::string("\x1f\x8b\x08\x00 binary junk\n", 17), "junk.log");
  fast.start_utc_ns.reset();
  CHECK_THROWS_WITH(require_replayable(junk, fast), Catch::Contains("no frame to replay"));
}

TEST_CASE("A gzip-compressed log reads like the plain one", "[driver]") {
  MBEMU_REQUIRE_DATA(path, "navlogs/NBP1406_s330-2014-08-01");
  const std::string plain = slurp(path);
  const auto gz_path = std::filesystem::temp_directory_path() / "mbemu-test-s330.log.gz";
  {
    gzFile gz = gzopen(gz_path.c_str(), "wb");
    REQUIRE(gz != nullptr);
    REQUIRE(gzwrite(gz, plain.data(), static_cast<unsigned>(plain.size())) ==
            static_cast<int>(plain.size()));
    REQUIRE(gzclose(gz) == Z_OK);
  }
  const NavLog a = read_nav_log(path);
  const NavLog b = read_nav_log(gz_path);
  CHECK(b.entries.size() == a.entries.size());
  CHECK(b.positions.size() == a.positions.size());
  CHECK(b.counters.rejected() == 0);
  REQUIRE_FALSE(b.positions.empty());
  CHECK(b.positions.back().t_utc_ns == a.positions.back().t_utc_ns);
  // A truncated gzip file is an error, not an empty log.
  const std::string packed = slurp(gz_path);
  std::ofstream(gz_path, std::ios::binary | std::ios::trunc) << packed.substr(0, packed.size() / 2);
  CHECK_THROWS_AS(read_nav_log(gz_path), mbemu::model::ConfigError);
  std::filesystem::remove(gz_path);
}

TEST_CASE("A UDP input listens on loopback unless told otherwise", "[driver]") {
  CHECK(UdpInputOptions{}.bind_address == "127.0.0.1");
}
