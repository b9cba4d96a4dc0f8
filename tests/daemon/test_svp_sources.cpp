// Pushing a sound velocity profile while running: the watched file (on simulated time) and UDP
// datagrams (on loopback) replace the sonar's profile; a bad profile is refused and counted;
// SIGHUP-style reloads apply the run-time settings.

#include "src/daemon/asio.hpp"  // first: see its comment

// GCC 12 at -O3 reports a false -Wmaybe-uninitialized inside std::string when the default
// DaemonConfig (nested aggregate initialisers) is copied into the Daemon below.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <memory>

#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/svp_sources.hpp"
#include "tests/daemon/doubles.hpp"
#include "tests/daemon/e2e_support.hpp"

using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::SimulatedClock;
using mbemu::model::UtcNs;
namespace test = mbemu::test;

namespace {

constexpr UtcNs kT0 = 1'650'000'000LL * 1'000'000'000LL;
constexpr UtcNs kS = 1'000'000'000LL;

struct Quiet {
  Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::error); }
  ~Quiet() { mbemu::daemon::set_log_level(mbemu::daemon::LogLevel::info); }
};

std::unique_ptr<Daemon> make_daemon(boost::asio::io_context& io, mbemu::daemon::Clock& clock,
                                    const std::shared_ptr<test::Captured>& out) {
  DaemonConfig cfg;
  cfg.ping.start_pinging = false;
  auto nav = std::make_shared<mbemu::sim::NavBuffer>();
  mbemu::model::SoundVelocityProfile svp;
  svp.points = {{0.0, 1480.0, 0, 0}, {100.0, 1470.0, 0, 0}};
  auto d = std::make_unique<Daemon>(io, clock, cfg, std::make_unique<test::FlatEngine>(nav), nav,
                                    mbemu::model::Installation{}, svp);
  d->add_output(std::make_unique<test::CaptureOutput>("capture", out));
  return d;
}

}  // namespace

TEST_CASE("A changed profile file replaces the sonar's profile once it is stable", "[daemon]") {
  const Quiet quiet;
  boost::asio::io_context io;
  SimulatedClock clock(kT0);
  auto out = std::make_shared<test::Captured>();
  auto daemon = make_daemon(io, clock, out);
  const auto dir = test::temp_dir("mbemud-svp");
  const auto path = dir / "push.csv";
  test::write_file(path, "depth_m,speed_m_s\n0,1480\n100,1470\n");
  mbemu::daemon::SvpFileWatch watch(io, clock, path.string(), 1.0, *daemon);
  daemon->start();
  REQUIRE(out->svps.size() == 1);  // the initial profile, announced at start
  clock.advance_to(kT0 + 3 * kS);
  CHECK(out->svps.size() == 1);     // the file present at start is not a push

  test::write_file(path, "depth_m,speed_m_s\n0,1512.5\n20,1505\n60,1490\n");
  clock.advance_to(kT0 + 4 * kS);   // change seen, waiting one interval
  CHECK(out->svps.size() == 1);
  clock.advance_to(kT0 + 5 * kS);   // stable for an interval: loaded
  REQUIRE(out->svps.size() == 2);
  REQUIRE(out->svps.back().points.size() == 3);
  CHECK(out->svps.back().points[0].speed_m_s == 1512.5);
  CHECK(out->svps.back().points[2].depth_m == 60.0);
  CHECK(daemon->counters().svp_loads == 1);

  test::write_file(path, "depth_m,speed_m_s\n0,1500\n10,9999\n");  // speed out of range
  clock.advance_to(kT0 + 7 * kS);
  CHECK(out->svps.size() == 2);
  CHECK(daemon->counters().svp_rejected == 1);
  watch.stop();
  std::filesystem::remove_all(dir);
}

TEST_CASE("A profile sent as a UDP datagram replaces the sonar's profile", "[daemon]") {
  const Quiet quiet;
  boost::asio::io_context io;
  mbemu::daemon::RealClock clock;
  auto out = std::make_shared<test::Captured>();
  auto daemon = make_daemon(io, clock, out);
  mbemu::daemon::SvpUdpListener listener(io, {"127.0.0.1", 0}, *daemon, "test.yaml");
  daemon->start();
  boost::asio::ip::udp::socket tx(io, boost::asio::ip::udp::v4());
  const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"),
                                          listener.port());
  const auto run_until = [&](auto done) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (!done() && std::chrono::steady_clock::now() < give_up) {
      io.run_for(std::chrono::milliseconds(10));
      io.restart();
    }
  };
  tx.send_to(boost::asio::buffer(std::string("garbage that is no profile\n")), to);
  run_until([&] { return daemon->counters().svp_rejected == 1; });
  CHECK(daemon->counters().svp_rejected == 1);
  tx.send_to(boost::asio::buffer(std::string("depth_m,speed_m_s\n0,1495.5\n30,1488\n")), to);
  run_until([&] { return out->svps.size() == 2; });
  REQUIRE(out->svps.size() == 2);
  CHECK(out->svps.back().points[0].speed_m_s == 1495.5);
  CHECK(out->svps.back().points[1].depth_m == 30.0);
  listener.stop();
}

TEST_CASE("A reload applies the run-time settings and keeps pinging state", "[daemon]") {
  const Quiet quiet;
  boost::asio::io_context io;
  SimulatedClock clock(kT0);
  auto out = std::make_shared<test::Captured>();
  auto daemon = make_daemon(io, clock, out);
  daemon->start();
  DaemonConfig fresh = daemon->config();
  fresh.ping.max_rate_hz = 12.5;
  fresh.faults.datagram_loss_percent = 5.0;
  fresh.navigation.stale_after_s = 3.0;
  fresh.terrain.file = "elsewhere.tif";  // needs a restart: reported, not applied
  daemon->reload(fresh);
  CHECK(daemon->controls().max_rate_hz == 12.5);
  CHECK(daemon->controls().faults.datagram_loss_percent == 5.0);
  CHECK_FALSE(daemon->controls().pinging);
  CHECK(daemon->config().navigation.stale_after_s == 3.0);
  CHECK(daemon->config().terrain.file.empty());
  CHECK(daemon->counters().reloads == 1);
}

TEST_CASE("The demo configuration is valid", "[daemon]") {
  const auto c = mbemu::daemon::load_config(std::string(MBEMU_REPO_DATA_DIR) + "/../config/mbemud-demo.yaml");
  CHECK(c.outputs.kmall_udp.destination.port == 6020);
  CHECK(c.outputs.s7k_server.enabled);
  CHECK(c.outputs.s7k_server.bind.port == 7000);
  CHECK(c.outputs.recording.enabled);
  REQUIRE(c.navigation.inputs.size() == 1);
  CHECK(c.navigation.inputs[0].type == mbemu::daemon::InputType::builtin);
  CHECK(std::filesystem::exists(c.terrain.file));
  CHECK(std::filesystem::exists(c.sonar.simulation_file));
}
