// Recording on simulated time: files named as the vendors name them, rotated by age with the
// line number counting up, each one complete and decodable by its codec, no ping lost between
// files.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"

using mbemu::model::UtcNs;
namespace test = mbemu::test;

TEST_CASE("Recording file names follow the vendor pattern", "[daemon]") {
  // 1 700 000 000 s after the epoch is 2023-11-14T22:13:20Z.
  const UtcNs t = 1'700'000'000LL * 1'000'000'000LL;
  CHECK(mbemu::daemon::recording_file_name(0, t, "MBEMU", ".kmall") ==
        "0000_20231114_221320_MBEMU.kmall");
  CHECK(mbemu::daemon::recording_file_name(12, t + 999'999'999, "RV_X", ".s7k") ==
        "0012_20231114_221320_RV_X.s7k");
}

TEST_CASE("Recordings rotate by age into complete files without losing a ping", "[daemon]") {
  mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::warning);
  constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
  constexpr UtcNs kMs = 1'000'000;
  const auto dir = test::temp_dir("mbemud-rec");
  boost::asio::io_context io;
  mbemu::daemon::SimulatedClock clock(kT0);
  mbemu::daemon::DaemonConfig cfg;
  cfg.ping.interval_s = 0.1;
  cfg.navigation.stale_after_s = 5.0;
  mbemu::daemon::RecordingConfig rec;
  rec.enabled = true;
  rec.directory = dir.string();
  rec.rotate_after_s = 2.0;
  auto nav = std::make_shared<mbemu::sim::NavBuffer>();
  mbemu::model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  mbemu::daemon::Daemon daemon(io, clock, cfg, std::make_unique<test::FlatEngine>(nav, 0.1), nav,
                               mbemu::model::Installation{}, svp);
  daemon.add_output(mbemu::daemon::make_recording_output(mbemu::protocols::kmall_codec(), rec,
                                                         "TEST", clock, "test.yaml",
                                                         test::kSimTimeRecordingQueue));
  for (int k = 0; k <= 60; ++k) {  // 6 s of navigation at 10 Hz
    const UtcNs t = kT0 + k * 100 * kMs;
    clock.advance_to(t, [&] { test::settle(io, daemon); });
    mbemu::test::feed_fix(daemon, t);
    if (k == 1) daemon.start();
  }
  bool done = false;
  daemon.shutdown([&] { done = true; });
  test::settle(io, daemon);
  io.poll();
  REQUIRE(done);

  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  // Pings from 0.101 s to 5.901 s; a new file at the first ping 2 s after a file opened.
  REQUIRE(names.size() == 3);
  CHECK(names[0] == "0000_20231114_221320_TEST.kmall");
  CHECK(names[1] == "0001_20231114_221322_TEST.kmall");
  CHECK(names[2] == "0002_20231114_221324_TEST.kmall");
  std::size_t pings = 0;
  for (const auto& n : names) {
    const auto bytes = test::read_file(dir / n);
    std::size_t covered = 0;
    std::size_t in_file = 0;
    for (const auto& d : test::decode_all(mbemu::protocols::kmall_codec(), bytes)) {
      CHECK(d.info.status == mbemu::protocols::DecodeStatus::ok);
      covered += d.info.size;
      if (std::holds_alternative<mbemu::model::Ping>(d.record)) ++in_file;
    }
    CHECK(covered == bytes.size());
    CHECK(in_file >= 19);
    pings += in_file;
  }
  CHECK(pings == daemon.counters().pings_out);
  CHECK(pings == 59);
  std::filesystem::remove_all(dir);
}
