// The daemon's water-column path, driven with a synthetic fan (tests/protocols/water_column/):
// recordings put each fan into a .kmwcd beside the .kmall and a .wcd beside the .all (same name,
// as SIS 5 and SIS 4 do) or into the .s7k itself as 7018; a stalled writer drops water columns
// beyond its pool and counts them; Daemon::send_water_column reaches the KMALL UDP output, whose
// #MWC above 64 000 bytes goes out partitioned and re-joins at the receiver (loopback only).

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"
#include "src/daemon/recording_writer.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/protocols/s7k/s7k_test_util.hpp"
#include "tests/protocols/water_column/water_column_fixture.hpp"

namespace {

using namespace mbemu;
namespace fs = std::filesystem;
namespace test7k = mbemu::test7k;

model::WaterColumn fan_of(const model::Ping& p) {
  test::WaterColumnShape shape;
  shape.beams = 32;
  shape.ping_counter = p.ping_counter;
  shape.phase = model::WaterColumnPhase::bits8;
  model::WaterColumn wc = test::synthetic_water_column(shape);
  wc.t_utc_ns = p.t_utc_ns;
  return wc;
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> f;
  for (const auto& e : fs::directory_iterator(dir)) f.push_back(e.path());
  std::sort(f.begin(), f.end());
  return f;
}

/// Ping counters of the water columns in a file; every datagram must decode.
std::vector<std::uint32_t> fans_in(const protocols::Codec& codec, const fs::path& file) {
  std::vector<std::uint32_t> fans;
  for (const auto& d : test::decode_all(codec, test::read_file(file))) {
    CHECK(d.info.status == protocols::DecodeStatus::ok);
    if (const auto* wc = std::get_if<model::WaterColumn>(&d.record)) {
      fans.push_back(wc->ping_counter);
      CHECK(wc->beams.size() == 32);
    }
  }
  return fans;
}

}  // namespace

TEST_CASE("Recordings put the water column beside the .kmall and .all, and into the .s7k",
          "[daemon]") {
  const protocols::Codec* codec = GENERATE(&protocols::kmall_codec(), &protocols::all_codec(),
                                           &protocols::s7k_codec());
  daemon::set_log_level(daemon::LogLevel::warning);
  const fs::path dir = test::temp_dir("mbemud-wc-rec");
  {
    daemon::SimulatedClock clock{test7k::kT0};
    daemon::RecordingConfig rec;
    rec.enabled = true;
    rec.directory = dir.string();
    auto out = daemon::make_recording_output(*codec, rec, "TEST", clock, "test.yaml");
    out->installation(test7k::make_installation());
    for (std::uint32_t k = 1; k <= 3; ++k) {
      const model::Ping p = test7k::make_ping(k, 32, k);
      out->ping(p);
      out->water_column(fan_of(p));
    }
    out->close();
  }
  const std::vector<fs::path> files = files_in(dir);
  const std::string wc_ext(codec->water_column_extension);
  if (wc_ext.empty()) {
    REQUIRE(files.size() == 1);
    CHECK(fans_in(*codec, files[0]) == std::vector<std::uint32_t>{1, 2, 3});
  } else {
    REQUIRE(files.size() == 2);
    const fs::path main = files[0].extension() == codec->extension ? files[0] : files[1];
    const fs::path wcd = files[0].extension() == codec->extension ? files[1] : files[0];
    CHECK(main.extension() == std::string(codec->extension));
    CHECK(wcd.extension() == wc_ext);
    CHECK(fs::path(main).replace_extension().filename() == fs::path(wcd).replace_extension().filename());
    CHECK(fans_in(*codec, main).empty());
    CHECK(fans_in(*codec, wcd) == std::vector<std::uint32_t>{1, 2, 3});
  }
  fs::remove_all(dir);
}

TEST_CASE("A stalled recording drops water columns beyond its pool and counts them", "[daemon]") {
  daemon::set_log_level(daemon::LogLevel::error);
  const fs::path dir = test::temp_dir("mbemud-wc-stall");
  {
    daemon::SimulatedClock clock{test7k::kT0};
    daemon::RecordingConfig rec;
    rec.enabled = true;
    rec.directory = dir.string();
    auto out = daemon::make_recording_output(protocols::kmall_codec(), rec, "TEST", clock, "test.yaml");
    out->installation(test7k::make_installation());
    daemon::RecordingWriter& w = *daemon::recording_writer(*out);
    w.pause(true);
    const std::size_t extra = 3;
    for (std::uint32_t k = 1; k <= daemon::RecordingWriter::kWaterColumnSlots + extra; ++k)
      out->water_column(fan_of(test7k::make_ping(k, 32, k)));
    CHECK(w.counters().dropped_water_column == extra);
    CHECK(out->counters().detail.find("water column dropped 3") != std::string::npos);
    w.pause(false);
    out->close();
    CHECK(w.counters().write_errors == 0);
  }
  fs::remove_all(dir);
}

TEST_CASE("send_water_column reaches the KMALL UDP output, partitioned above 64000 bytes",
          "[daemon]") {
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::udp::socket rx(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  rx.set_option(asio::socket_base::receive_buffer_size(8 << 20));
  const std::uint16_t port = rx.local_endpoint().port();

  constexpr model::UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
  daemon::SimulatedClock clock(kT0);
  daemon::DaemonConfig cfg;
  cfg.outputs.kmall_udp.enabled = false;
  daemon::UdpOutputConfig out;
  out.enabled = true;
  out.destination = {"127.0.0.1", port};
  out.installation_interval_s = 0.0;
  auto nav = std::make_shared<sim::NavBuffer>();
  model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  daemon::Daemon d(io, clock, cfg, std::make_unique<test::FlatEngine>(nav, 0.1), nav,
                   model::Installation{}, svp);
  d.add_output(daemon::make_kmall_udp_output(io, out, clock, "wc.yaml"));

  test::WaterColumnShape shape;
  shape.beams = 400;
  shape.seabed_samples = 500;
  shape.max_samples = 1200;
  shape.phase = model::WaterColumnPhase::bits16;
  const model::WaterColumn wc = test::synthetic_water_column(shape);
  d.send_water_column(wc);
  CHECK(d.counters().water_column_out == 1);

  std::vector<std::uint8_t> capture;
  std::size_t packets = 0;
  std::array<std::uint8_t, 65536> buf{};
  rx.non_blocking(true);
  for (int i = 0; i < 10'000; ++i) {  // bounded: the kernel has them all already
    boost::system::error_code ec;
    const std::size_t n = rx.receive(asio::buffer(buf), 0, ec);
    if (ec) break;
    ++packets;
    CHECK(n <= protocols::kmall::kMaxUdpDatagramBytes);
    capture.insert(capture.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  CHECK(packets > 2);  // #IIP, then the #MWC in parts
  std::size_t fans = 0;
  for (const auto& dec : test::decode_all(protocols::kmall_codec(), capture)) {
    CHECK(dec.info.status == protocols::DecodeStatus::ok);
    if (const auto* got = std::get_if<model::WaterColumn>(&dec.record)) {
      ++fans;
      CHECK(got->beams.size() == 400);
      CHECK(got->total_samples() == wc.total_samples());
    }
  }
  CHECK(fans == 1);
  d.shutdown({});
  test::settle(io, d);
}
