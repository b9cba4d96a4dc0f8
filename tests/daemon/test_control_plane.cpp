// The control plane: profiles pushed through the control model from every source (counted by
// source), recording switched off and on at run time (K-Controller 473, the Modbus coil) with
// complete files, the status log line showing the K-Controller and Modbus refusal counters, and
// the recorded .s7k 7610's water temperature.

#include "src/daemon/asio.hpp"  // first: see its comment

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see test_svp_sources
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "src/daemon/clock.hpp"
#include "src/daemon/control.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/mbemud.hpp"
#include "src/daemon/modbus_server.hpp"
#include "src/daemon/outputs.hpp"
#include "src/daemon/svp_sources.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"
#include "tests/daemon/kongsberg_samples.hpp"
#include "tests/skip.hpp"

namespace asio = boost::asio;
using asio::ip::udp;
using mbemu::daemon::ControlSource;
using mbemu::model::UtcNs;
namespace test = mbemu::test;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000LL;

struct Quiet {
  Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error); }
  ~Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::info); }
};

mbemu::model::SoundVelocityProfile two_point_svp() {
  mbemu::model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  return svp;
}

/// Loopback tests on real time: quiet log, pinging off at start.
struct RealTimeRig {
  Quiet quiet;
  asio::io_context io;
  mbemu::daemon::RealClock clock;
  mbemu::daemon::DaemonConfig cfg;
  std::unique_ptr<mbemu::daemon::Daemon> owned;
  RealTimeRig() { cfg.ping.start_pinging = false; }
  mbemu::daemon::Daemon& make();
};

/// A daemon on FlatEngine pings (0.1 s) with the two-point profile and a default installation.
std::unique_ptr<mbemu::daemon::Daemon> make_daemon(asio::io_context& io,
                                                   mbemu::daemon::Clock& clock,
                                                   const mbemu::daemon::DaemonConfig& cfg) {
  auto nav = std::make_shared<mbemu::sim::NavBuffer>();
  return std::make_unique<mbemu::daemon::Daemon>(io, clock, cfg,
                                                 std::make_unique<test::FlatEngine>(nav, 0.1),
                                                 nav, mbemu::model::Installation{},
                                                 two_point_svp());
}

mbemu::daemon::Daemon& RealTimeRig::make() {
  owned = make_daemon(io, clock, cfg);
  return *owned;
}

/// Runs `io` until done() or 3 s of real time.
template <typename Done>
void run_until(asio::io_context& io, Done done) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!done() && std::chrono::steady_clock::now() < give_up) {
    io.run_for(std::chrono::milliseconds(10));
    io.restart();
  }
}

/// Files in `dir`, sorted by name.
std::vector<std::filesystem::path> files_in(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> v;
  for (const auto& e : std::filesystem::directory_iterator(dir)) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

/// `mbemu decode FILE`'s exit status and summary text (bounded read).
std::pair<int, std::string> mbemu_decode(const std::filesystem::path& file) {
  const std::string cmd = std::string(MBEMU_TOOL) + " decode '" + file.string() + "' 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, {}};
  std::string out;
  std::array<char, 4096> buf{};
  for (int i = 0; i < 100'000; ++i) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), p);
    if (n == 0) break;
    out.append(buf.data(), n);
  }
  return {::pclose(p), out};
}

}  // namespace

TEST_CASE("A profile pushed via K-Controller and via the UDP listener goes through the control "
          "model, counted by source",
          "[daemon]") {
  RealTimeRig rig;
  asio::io_context& io = rig.io;
  const mbemu::daemon::DaemonConfig& cfg = rig.cfg;
  const mbemu::model::Installation inst;
  mbemu::daemon::Daemon& daemon = rig.make();
  auto out = std::make_shared<test::Captured>();
  daemon.add_output(std::make_unique<test::CaptureOutput>("cap", out));
  auto commands = mbemu::daemon::make_kongsberg_commands(cfg, inst, daemon);
  mbemu::daemon::SvpUdpListener listener(io, {"127.0.0.1", 0}, daemon, "cp.yaml", commands.get());
  mbemu::daemon::KControllerConfig kc;
  kc.bind = {"127.0.0.1", 0};
  mbemu::daemon::KControllerServer server(io, kc, *commands, "cp.yaml");
  daemon.start();
  udp::socket tx(io, {asio::ip::make_address("127.0.0.1"), 0});
  const auto lo = asio::ip::make_address("127.0.0.1");

  tx.send_to(asio::buffer(std::string("depth_m,speed_m_s\n0,1495.5\n30,1488\n")),
             udp::endpoint(lo, listener.port()));
  run_until(io, [&] { return out->svps.size() == 2; });
  REQUIRE(out->svps.size() == 2);
  CHECK(daemon.control().profiles_from(ControlSource::svp_udp) == 1);
  CHECK(daemon.control().profiles_from(ControlSource::kcontroller) == 0);

  tx.send_to(asio::buffer(test::kSsmS01), udp::endpoint(lo, server.port()));
  run_until(io, [&] { return out->svps.size() == 3; });
  REQUIRE(out->svps.size() == 3);
  CHECK(out->svps.back().points[1].depth_m == Approx(5.0));
  CHECK(daemon.control().profiles_from(ControlSource::kcontroller) == 1);
  CHECK(daemon.control().profiles_from(ControlSource::svp_udp) == 1);
  CHECK(daemon.counters().svp_loads == 2);
  // Direct calls go through the same entry point.
  daemon.push_svp(two_point_svp(), ControlSource::api, "test");
  CHECK(daemon.control().profiles_from(ControlSource::api) == 1);
  CHECK(out->svps.size() == 4);
  const std::string line = daemon.status_log_line();
  CHECK(line.find("profiles:") != std::string::npos);
  CHECK(line.find("svp-udp=1") != std::string::npos);
  CHECK(line.find("k-controller=1") != std::string::npos);
  CHECK(line.find("profiles rejected") == std::string::npos);
  // A datagram that is no profile is counted (debug log only) and shown in the status log line.
  tx.send_to(asio::buffer(std::string("depth_m,speed_m_s\n0,abc\n")),
             udp::endpoint(lo, listener.port()));
  run_until(io, [&] { return daemon.counters().svp_rejected == 1; });
  CHECK(daemon.counters().svp_rejected == 1);
  CHECK(out->svps.size() == 4);
  CHECK(daemon.status_log_line().find("profiles rejected 1") != std::string::npos);
  listener.stop();
  server.stop();
}

TEST_CASE("Recording off then on through K-Controller 473 leaves complete files with every "
          "ping recorded while on",
          "[daemon]") {
  const Quiet quiet;
  const auto dir = test::temp_dir("mbemud-recpause");
  asio::io_context io;
  mbemu::daemon::SimulatedClock clock(kT0);
  mbemu::daemon::DaemonConfig cfg;
  cfg.ping.interval_s = 0.1;
  cfg.navigation.stale_after_s = 5.0;
  mbemu::daemon::RecordingConfig rec;
  rec.enabled = true;
  rec.directory = dir.string();
  const mbemu::model::Installation inst;
  auto owned = make_daemon(io, clock, cfg);
  mbemu::daemon::Daemon& daemon = *owned;
  daemon.add_output(mbemu::daemon::make_recording_output(mbemu::protocols::kmall_codec(), rec,
                                                         "TEST", clock, "cp.yaml",
                                                         test::kSimTimeRecordingQueue));
  auto commands = mbemu::daemon::make_kongsberg_commands(cfg, inst, daemon);
  const std::string name = commands->identity().name;
  std::string reply;
  std::uint64_t pings_at_off = 0;
  std::uint64_t pings_at_on = 0;
  for (int k = 0; k <= 60; ++k) {  // 6 s of navigation at 10 Hz
    const UtcNs t = kT0 + k * 100 * kMs;
    clock.advance_to(t, [&] { test::settle(io, daemon); });
    test::feed_fix(daemon, t);
    if (k == 1) daemon.start();
    if (k == 20) {
      pings_at_off = daemon.counters().pings_out;
      commands->handle_only("$KSSIS,473," + name + ",OFF\r\n", "udp:test", reply);
      CHECK_FALSE(daemon.controls().recording);
    }
    if (k == 40) {
      pings_at_on = daemon.counters().pings_out;
      commands->handle_only("$KSSIS,473," + name + ",ON\r\n", "udp:test", reply);
      CHECK(daemon.controls().recording);
    }
  }
  CHECK(commands->rejected(mbemu::daemon::KongsbergCommands::Reason::not_emulated) == 0);
  bool done = false;
  daemon.shutdown([&] { done = true; });
  test::settle(io, daemon);
  io.poll();
  REQUIRE(done);

  const auto files = files_in(dir);
  REQUIRE(files.size() == 2);  // paused: the first closed; resumed: a second one
  CHECK(files[0].filename().string().rfind("0000_", 0) == 0);
  CHECK(files[1].filename().string().rfind("0001_", 0) == 0);
  std::size_t pings = 0;
  for (const auto& f : files) {
    const auto bytes = test::read_file(f);
    std::size_t covered = 0;
    for (const auto& d : test::decode_all(mbemu::protocols::kmall_codec(), bytes)) {
      CHECK(d.info.status == mbemu::protocols::DecodeStatus::ok);
      covered += d.info.size;
      if (std::holds_alternative<mbemu::model::Ping>(d.record)) ++pings;
    }
    CHECK(covered == bytes.size());
    const auto [status, text] = mbemu_decode(f);
    CHECK(status == 0);
    CHECK(text.find(" 0 bad datagram(s)") != std::string::npos);
  }
  REQUIRE(pings_at_on > pings_at_off);
  CHECK(pings == daemon.counters().pings_out - (pings_at_on - pings_at_off));
  std::filesystem::remove_all(dir);
}

TEST_CASE("The Modbus recording coil reads and writes ControlState::recording", "[daemon]") {
  namespace reg = mbemu::daemon::reg;
  mbemu::daemon::ControlState s;
  s.recording = false;
  std::array<std::uint8_t, reg::kCoilCount> coils{};
  std::array<std::uint16_t, reg::kHoldCount> hold{};
  mbemu::daemon::encode_controls(s, coils, hold);
  CHECK(coils[reg::kCoilRecording] == 0);
  coils[reg::kCoilRecording] = 1;
  mbemu::daemon::decode_controls(coils, hold, s);
  CHECK(s.recording);
  using V = std::vector<std::uint8_t>;
  CHECK(mbemu::daemon::check_request(V{0x05, 0, 3, 0x00, 0x00}) ==
        mbemu::daemon::RequestCheck::write);
  CHECK(mbemu::daemon::control_diff(mbemu::daemon::ControlState{}, s).empty());
  s.recording = false;
  CHECK(mbemu::daemon::control_diff(mbemu::daemon::ControlState{}, s).recording == false);
}

TEST_CASE("The status log line shows the K-Controller counters and the Modbus refused reads, "
          "which count as control rejected",
          "[daemon]") {
  RealTimeRig rig;
  rig.cfg.modbus.enabled = true;
  rig.cfg.modbus.bind = {"127.0.0.1", 0};
  asio::io_context& io = rig.io;
  const mbemu::daemon::DaemonConfig& cfg = rig.cfg;
  const mbemu::model::Installation inst;
  mbemu::daemon::Daemon& daemon = rig.make();
  auto commands = mbemu::daemon::make_kongsberg_commands(cfg, inst, daemon);
  daemon.set_kongsberg(commands.get());
  daemon.start();
  std::string reply;
  commands->handle_only("$KSSIS,13," + commands->identity().name + "\r\n", "udp:test", reply);
  commands->handle_only("no kongsberg text", "udp:test", reply);

  // A read of coil 10 (outside the map): refused with exception 2.
  asio::ip::tcp::socket client(io);
  client.connect({asio::ip::make_address("127.0.0.1"), daemon.modbus()->port()});
  const std::array<std::uint8_t, 12> read_coil_10{0, 1, 0, 0, 0, 6, 1, 0x01, 0, 10, 0, 1};
  asio::write(client, asio::buffer(read_coil_10));
  run_until(io, [&] { return daemon.modbus()->counters().reads_refused == 1; });
  REQUIRE(daemon.modbus()->counters().reads_refused == 1);
  CHECK(daemon.status().control_rejected == 1);

  const std::string line = daemon.status_log_line();
  CHECK(line.find("1 reads refused") != std::string::npos);
  CHECK(line.find("address 1") != std::string::npos);
  CHECK(line.find("accept errors") != std::string::npos);
  CHECK(line.find("k-controller: 0 commands") != std::string::npos);
  CHECK(line.find("not_emulated=1") != std::string::npos);
  CHECK(line.find("not_kongsberg=1") != std::string::npos);
  daemon.set_kongsberg(nullptr);
  client.close();
}

TEST_CASE("The recorded .s7k 7610 carries the water temperature the 7k server serves",
          "[daemon]") {
  const Quiet quiet;
  const auto dir = test::temp_dir("mbemud-7610");
  mbemu::daemon::SimulatedClock clock(kT0);
  mbemu::daemon::RecordingConfig rec;
  rec.enabled = true;
  rec.directory = dir.string();
  // With a profile temperature: the point nearest the transducer (5 m for 4 m); without: the
  // configured water temperature, as the 7k server's 7610 (test_mbsystem_7k.cpp). Neither is
  // 10 °C, the decoder's value for a 7610 written without a temperature.
  const bool with_profile_temperature = GENERATE(true, false);
  const double water_c = 4.0;
  {
    auto out = mbemu::daemon::make_recording_output(mbemu::protocols::s7k_codec(), rec, "TEST",
                                                    clock, "cp.yaml", test::kSimTimeRecordingQueue,
                                                    water_c);
    out->installation(mbemu::model::Installation{});
    mbemu::model::SoundVelocityProfile svp;
    svp.t_utc_ns = kT0;
    svp.points = {{0.0, 1500.0, with_profile_temperature ? 11.0 : 0.0, 0.0},
                  {5.0, 1499.0, with_profile_temperature ? 8.5 : 0.0, 0.0},
                  {100.0, 1490.0, with_profile_temperature ? 6.0 : 0.0, 0.0}};
    out->svp(svp);
    mbemu::model::Ping p;
    p.t_utc_ns = kT0 + 100 * kMs;
    p.tx_transducer_depth_m = 4.0F;
    p.sound_speed_at_tx_m_s = 1499.2F;
    out->ping(p);
    out->close();
  }
  const auto files = files_in(dir);
  REQUIRE(files.size() == 1);
  int seen = 0;
  for (const auto& d : test::decode_all(mbemu::protocols::s7k_codec(), test::read_file(files[0]))) {
    if (const auto* ss = std::get_if<mbemu::model::SurfaceSoundSpeed>(&d.record)) {
      CHECK(ss->temperature_c == Approx(with_profile_temperature ? 8.5 : water_c).margin(1e-3));
      CHECK(ss->speed_m_s == Approx(1499.2).margin(1e-2));
      ++seen;
    }
  }
  CHECK(seen == 1);
  std::filesystem::remove_all(dir);
}
