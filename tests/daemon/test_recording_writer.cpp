// The recording writer thread: a stalled writer drops (counted) without blocking the io thread,
// close() drains the ring into whole files, rotation by age happens while nothing is queued,
// rotation never splits a dual-swath ping, the s7k 7200 is completed from the writer's own
// offsets (equal to the record walk), and the s7k catalogue cap starts a new file when rotation
// is off. The outputs are driven directly on a simulated clock.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/s7k/file.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "src/daemon/recording_writer.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"

using mbemu::model::UtcNs;
namespace test = mbemu::test;
namespace test7k = mbemu::test7k;
using mbemu::protocols::Codec;
using mbemu::protocols::DecodeStatus;

namespace {

constexpr UtcNs kMs = 1'000'000;

/// A recording output of `codec` into a fresh directory, on a simulated clock.
struct Rig {
  std::filesystem::path dir = test::temp_dir("mbemud-recw");
  mbemu::daemon::SimulatedClock clock{test7k::kT0};
  std::unique_ptr<mbemu::daemon::Output> out;
  Rig(const Codec& codec, double rotate_after_s, double rotate_after_mb, std::size_t queue = 0) {
    mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::warning);
    mbemu::daemon::RecordingConfig rec;
    rec.enabled = true;
    rec.directory = dir.string();
    rec.rotate_after_s = rotate_after_s;
    rec.rotate_after_mb = rotate_after_mb;
    out = mbemu::daemon::make_recording_output(codec, rec, "TEST", clock, "test.yaml", queue);
    out->installation(test7k::make_installation());
  }
  ~Rig() {
    out->close();
    std::filesystem::remove_all(dir);
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;
  mbemu::daemon::RecordingWriter& writer() { return *mbemu::daemon::recording_writer(*out); }
  [[nodiscard]] std::vector<std::filesystem::path> files() const {
    std::vector<std::filesystem::path> f;
    for (const auto& e : std::filesystem::directory_iterator(dir)) f.push_back(e.path());
    std::sort(f.begin(), f.end());
    return f;
  }
};

/// Swath `swath` of a ping of `swaths` swaths (both swaths share the ping's time and counter).
mbemu::model::Ping swath_of(std::uint32_t counter, std::uint8_t swath, std::uint8_t swaths) {
  mbemu::model::Ping p = test7k::make_ping(counter, 32, counter);
  p.swaths_per_ping = swaths;
  p.swath_along_position = swath;
  return p;
}

/// The pings of a recording file by ping counter; every datagram must decode and the datagrams
/// must cover the file.
std::map<std::uint32_t, int> pings_in(const Codec& codec, const std::filesystem::path& file) {
  const auto bytes = test::read_file(file);
  std::map<std::uint32_t, int> pings;
  std::size_t covered = 0;
  for (const auto& d : test::decode_all(codec, bytes)) {
    CHECK(d.info.status == DecodeStatus::ok);
    covered += d.info.size;
    if (const auto* p = std::get_if<mbemu::model::Ping>(&d.record)) ++pings[p->ping_counter];
  }
  CHECK(covered == bytes.size());
  return pings;
}

/// An .s7k file is complete: its 7200 already holds what the record walk of finalize_file finds.
void check_s7k_finalized(const std::filesystem::path& file) {
  const auto bytes = test::read_file(file);
  const auto copy = file.parent_path() / "walked.tmp";
  std::filesystem::copy_file(file, copy);
  REQUIRE(mbemu::protocols::s7k::finalize_file(copy));
  CHECK(test::read_file(copy) == bytes);
  std::filesystem::remove(copy);
  const auto d = test::decode_all(mbemu::protocols::s7k_codec(), bytes);
  REQUIRE_FALSE(d.empty());
  CHECK(d.back().info.type == "7300");
  CHECK(d.front().info.detail.find("catalogue at byte " + std::to_string(d.back().info.offset)) !=
        std::string::npos);
}

}  // namespace

TEST_CASE("A stalled recording writer drops and counts while the io thread goes on, and close "
          "drains the queue into whole files", "[daemon]") {
  const Codec& codec = GENERATE(std::cref(mbemu::protocols::kmall_codec()),
                                std::cref(mbemu::protocols::s7k_codec()));
  const bool s7k = &codec == &mbemu::protocols::s7k_codec();
  Rig rig(codec, 0.0, 0.0, 8);
  rig.writer().sync();  // the installation is taken
  rig.writer().pause(true);
  // 8 slots: 8 pings fit (.s7k: each with its 7610 in its slot); 12 are dropped.
  const std::uint64_t fit = 8;
  const std::uint64_t dropped = 12;
  for (std::uint32_t k = 1; k <= 20; ++k) rig.out->ping(swath_of(k, 0, 1));
  const auto c = rig.out->counters();
  CHECK(c.dropped == dropped);
  CHECK(c.sent == 0);
  CHECK(c.detail.find("queue full " + std::to_string(dropped)) != std::string::npos);
  rig.out->close();  // while paused: drains all that was queued, completes the file
  const auto files = rig.files();
  REQUIRE(files.size() == 1);
  const auto pings = pings_in(codec, files[0]);
  CHECK(pings.size() == fit);
  CHECK(pings.begin()->first == 1);
  CHECK(pings.rbegin()->first == fit);
  if (s7k) check_s7k_finalized(files[0]);
  CHECK(rig.out->counters().dropped == dropped);
}

TEST_CASE("Recordings rotate by age while pinging is stopped", "[daemon]") {
  const Codec& codec = GENERATE(std::cref(mbemu::protocols::kmall_codec()),
                                std::cref(mbemu::protocols::s7k_codec()));
  Rig rig(codec, 2.0, 0.0);
  for (std::uint32_t k = 1; k <= 5; ++k) {
    rig.clock.advance_to(test7k::kT0 + k * 100 * kMs);
    rig.out->ping(swath_of(k, 0, 1));
  }
  rig.writer().sync();
  CHECK_FALSE(rig.writer().current_file().empty());
  // Pinging stops; 2.5 s later the file is complete and closed without another record.
  rig.clock.advance_to(test7k::kT0 + 2600 * kMs);
  rig.writer().sync();
  CHECK(rig.writer().current_file().empty());
  CHECK(rig.writer().counters().files_closed == 1);
  auto files = rig.files();
  REQUIRE(files.size() == 1);
  CHECK(pings_in(codec, files[0]).size() == 5);
  if (&codec == &mbemu::protocols::s7k_codec()) check_s7k_finalized(files[0]);
  // The next record opens the next line.
  rig.out->position(test7k::make_position(test7k::kT0 + 2700 * kMs));
  rig.writer().sync();
  CHECK(rig.writer().current_file().find("0001_") != std::string::npos);
}

TEST_CASE("Rotation never splits a dual-swath ping across two files", "[daemon]") {
  const Codec& codec = GENERATE(std::cref(mbemu::protocols::kmall_codec()),
                                std::cref(mbemu::protocols::s7k_codec()));
  // 1 byte: every boundary is due for rotation.
  Rig rig(codec, 0.0, 1e-6);
  for (std::uint32_t k = 1; k <= 6; ++k) {
    rig.clock.advance_to(test7k::kT0 + k * 200 * kMs);
    rig.out->ping(swath_of(k, 0, 2));
    rig.out->position(test7k::make_position(test7k::kT0 + k * 200 * kMs + kMs));  // between swaths
    rig.out->ping(swath_of(k, 1, 2));
  }
  rig.out->close();
  std::map<std::uint32_t, int> files_of_ping;
  int swaths = 0;
  const auto files = rig.files();
  CHECK(files.size() == 6);
  for (const auto& f : files) {
    for (const auto& [counter, n] : pings_in(codec, f)) {
      CHECK(n == 2);  // both swaths of the ping in this file
      ++files_of_ping[counter];
      swaths += n;
    }
    if (&codec == &mbemu::protocols::s7k_codec()) check_s7k_finalized(f);
  }
  CHECK(swaths == 12);
  for (const auto& [counter, n] : files_of_ping) CHECK(n == 1);
}

namespace {
/// An s7k codec whose writers ask for a new file after 12 catalogue entries.
std::unique_ptr<mbemu::protocols::RecordSink> capped_s7k_writer(
    std::function<void(std::span<const std::uint8_t>)> out, const mbemu::model::Installation& inst) {
  mbemu::protocols::s7k::FileWriterOptions o;
  o.max_catalog_entries = 12;
  return std::make_unique<mbemu::protocols::s7k::FileWriter>(std::move(out), inst, o);
}
}  // namespace

TEST_CASE("With rotation off the s7k catalogue cap starts a new file at a ping boundary",
          "[daemon]") {
  Codec capped = mbemu::protocols::s7k_codec();
  capped.make_writer = &capped_s7k_writer;
  Rig rig(capped, 0.0, 0.0);
  for (std::uint32_t k = 1; k <= 8; ++k) {
    rig.clock.advance_to(test7k::kT0 + k * 200 * kMs);
    rig.out->ping(swath_of(k, 0, 2));
    rig.out->ping(swath_of(k, 1, 2));
  }
  rig.out->close();
  // 7200, 7001, 7030; swath 0: 7610, 7000, 7004, 7027; swath 1: 1003, 1015, 7610, 7000, 7004,
  // 7027: 13 entries, past the cap of 12 only with the ping complete: one ping a file.
  const auto files = rig.files();
  CHECK(files.size() == 8);
  std::size_t pings = 0;
  for (const auto& f : files) {
    for (const auto& [counter, n] : pings_in(capped, f)) {
      CHECK(n == 2);
      ++pings;
    }
    check_s7k_finalized(f);
  }
  CHECK(pings == 8);
}

TEST_CASE("An .s7k recording holds a 7610 per swath and a position between the swaths of a ping",
          "[daemon]") {
  Rig rig(mbemu::protocols::s7k_codec(), 0.0, 0.0);
  for (std::uint32_t k = 1; k <= 3; ++k) {
    rig.out->ping(swath_of(k, 0, 2));
    rig.out->ping(swath_of(k, 1, 2));  // no position from the navigation in between
  }
  rig.out->close();
  const auto files = rig.files();
  REQUIRE(files.size() == 1);
  const auto bytes = test::read_file(files[0]);
  std::vector<std::string> types;
  for (const auto& d : test::decode_all(mbemu::protocols::s7k_codec(), bytes))
    if (d.info.type != "7200" && d.info.type != "7001" && d.info.type != "7030" &&
        d.info.type != "7300")
      types.push_back(d.info.type);
  // MB-System keeps both swaths of a ping number only with navigation between them.
  const std::vector<std::string> swath0 = {"7610", "7000", "7004", "7027"};
  const std::vector<std::string> swath1 = {"1003", "1015", "7610", "7000", "7004", "7027"};
  std::vector<std::string> want;
  for (int k = 0; k < 3; ++k) {
    want.insert(want.end(), swath0.begin(), swath0.end());
    want.insert(want.end(), swath1.begin(), swath1.end());
  }
  CHECK(types == want);
}
