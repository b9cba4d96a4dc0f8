// The daemon's parts working together on simulated time: navigation reaches the outputs at a
// bounded rate however fast it comes in, attitude keeps flowing while navigation is stale, the
// status log line reports the samples refused, a SIGHUP keeps what Modbus set and names the
// ping settings that need a restart, and shutdown waits for a ping still being computed.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "src/daemon/clock.hpp"
#include "src/daemon/daemon.hpp"
#include "tests/daemon/doubles.hpp"

using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::SimulatedClock;
using mbemu::model::UtcNs;
using mbemu::test::Captured;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000;

using LogLines = mbemu::test::LogCapture;

DaemonConfig base_config() {
  DaemonConfig c;
  c.ping.interval_s = 0.05;
  c.navigation.stale_after_s = 0.5;
  c.status.log_interval_s = 1.0;
  return c;
}

struct PartsRig {
  boost::asio::io_context io;
  SimulatedClock clock{kT0};
  std::shared_ptr<mbemu::sim::NavBuffer> nav = std::make_shared<mbemu::sim::NavBuffer>(8192, 1.0);
  std::shared_ptr<Captured> out = std::make_shared<Captured>();
  std::unique_ptr<Daemon> daemon;
  explicit PartsRig(const DaemonConfig& cfg,
                    std::unique_ptr<mbemu::daemon::PingEngine> engine = nullptr) {
    if (!engine) engine = std::make_unique<mbemu::test::FlatEngine>(nav);
    daemon = std::make_unique<Daemon>(io, clock, cfg, std::move(engine), nav,
                                      mbemu::model::Installation{},
                                      mbemu::model::SoundVelocityProfile{});
    daemon->add_output(std::make_unique<mbemu::test::CaptureOutput>("capture", out));
  }
  void advance(UtcNs t) { clock.advance_to(t, [&] { mbemu::test::settle(io, *daemon); }); }
};


}  // namespace

TEST_CASE("A flood of navigation reaches the outputs at the configured position rate, newest last",
          "[daemon]") {
  DaemonConfig cfg = base_config();
  cfg.outputs.position_rate_hz = 10.0;
  PartsRig rig(cfg);
  rig.daemon->start();
  // 1 kHz of fixes for 2 s (a UDP flood), each the newest.
  for (int k = 1; k <= 2000; ++k) {
    rig.advance(kT0 + k * kMs);
    mbemu::test::feed_fix(*rig.daemon, rig.clock.now_utc_ns());
  }
  rig.advance(kT0 + 2'200 * kMs);
  const auto& sent = rig.out->positions;
  CHECK(rig.daemon->counters().positions == 2000);  // every fix reached the navigation buffer
  CHECK(sent.size() >= 20);
  CHECK(sent.size() <= 21);
  REQUIRE_FALSE(sent.empty());
  CHECK(sent.back().t_utc_ns == kT0 + 2'000 * kMs);  // the newest went out in the end
  for (std::size_t k = 1; k < sent.size(); ++k) CHECK(sent[k].t_utc_ns > sent[k - 1].t_utc_ns);
  // Pings read the buffer, not the outputs: they kept pinging at 20 Hz through the flood.
  CHECK(rig.out->pings.size() >= 40);
}

TEST_CASE("With navigation stale, attitude still goes out at the attitude rate", "[daemon]") {
  PartsRig rig(base_config());  // on_stale stop: no position, so no ping
  rig.daemon->start();
  for (int k = 1; k <= 200; ++k) {  // 100 Hz attitude for 2 s
    rig.advance(kT0 + k * 10 * kMs);
    mbemu::model::AttitudeSample a;
    a.t_utc_ns = rig.clock.now_utc_ns();
    rig.daemon->attitude(a);
  }
  rig.advance(kT0 + 2'200 * kMs);
  CHECK(rig.out->pings.empty());
  CHECK(rig.daemon->status().nav_stale);
  CHECK(rig.out->attitudes == 200);  // not held back until 1024 samples gather
}

TEST_CASE("The status log line reports navigation out of order and dropped by the fault",
          "[daemon]") {
  LogLines log;
  PartsRig rig(base_config());
  rig.daemon->start();
  mbemu::test::feed_fix(*rig.daemon, kT0 + 10 * kMs);
  mbemu::test::feed_fix(*rig.daemon, kT0 + 5 * kMs);  // older than the newest: 2 out of order
  auto c = rig.daemon->controls();
  c.faults.nav_dropout = true;
  mbemu::test::set_controls(*rig.daemon, c);
  mbemu::test::feed_fix(*rig.daemon, kT0 + 20 * kMs);  // 2 dropped by the fault
  rig.advance(kT0 + 1'100 * kMs);
  const std::string line = log.last_with("status:");
  INFO(line);
  CHECK(line.find("2 out_of_order") != std::string::npos);
  CHECK(line.find("2 fault_dropped") != std::string::npos);
}

TEST_CASE("A SIGHUP keeps what Modbus set and names the ping settings that need a restart",
          "[daemon]") {
  LogLines log;
  DaemonConfig cfg = base_config();
  cfg.ping.max_rate_hz = 10.0;
  PartsRig rig(cfg);
  rig.daemon->start();
  auto c = rig.daemon->controls();
  c.max_rate_hz = 2.0;
  mbemu::test::set_controls(*rig.daemon, c, mbemu::daemon::ControlSource::modbus);
  DaemonConfig fresh = cfg;
  fresh.faults.pitch_bias_deg = 0.2;
  fresh.ping.job_slots = 8;
  fresh.ping.realtime_priority = 10;
  rig.daemon->reload(fresh);
  CHECK(rig.daemon->controls().max_rate_hz == 2.0);
  CHECK(rig.daemon->controls().faults.pitch_bias_deg == 0.2);
  const std::string line = log.last_with("reload:");
  INFO(line);
  CHECK(line.find("need a restart: ping.job_slots ping.realtime_priority") != std::string::npos);
}

TEST_CASE("A SIGHUP that changes the web section names it as needing a restart", "[daemon]") {
  LogLines log;
  DaemonConfig cfg = base_config();
  PartsRig rig(cfg);
  rig.daemon->start();
  DaemonConfig fresh = cfg;
  fresh.web.enabled = true;
  fresh.web.line = 42;  // where the key sits in the file is not a change
  rig.daemon->reload(fresh);
  const std::string line = log.last_with("reload:");
  INFO(line);
  CHECK(line.find("need a restart: web") != std::string::npos);
}

TEST_CASE("Shutdown waits for a ping still being computed, then sends it and closes", "[daemon]") {
  auto nav = std::make_shared<mbemu::sim::NavBuffer>(8192, 1.0);
  auto engine = std::make_unique<mbemu::test::GateEngine>(nav);
  mbemu::test::GateEngine& gate = *engine;
  DaemonConfig cfg = base_config();
  cfg.navigation.on_stale = mbemu::daemon::OnStale::flag;  // ping without navigation
  PartsRig rig(cfg, std::move(engine));
  rig.daemon->start();
  rig.advance(kT0 + 200 * kMs);
  const std::size_t before = rig.out->pings.size();
  REQUIRE(before > 0);
  // The next deadline's job stays in the worker until the gate opens.
  gate.open.store(false);
  gate.started.store(false);
  rig.clock.advance_to(kT0 + 220 * kMs);  // one deadline (0.201 s), no settling: in flight
  for (int i = 0; i < 10'000 && !gate.started.load(); ++i)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  REQUIRE(gate.started.load());
  REQUIRE_FALSE(rig.daemon->idle());
  bool done = false;
  rig.daemon->shutdown([&] { done = true; });
  rig.io.poll();
  rig.io.restart();
  CHECK_FALSE(done);  // waiting: the ping is still being computed
  CHECK_FALSE(rig.out->closed);
  gate.open.store(true);
  mbemu::test::settle(rig.io, *rig.daemon);
  rig.io.poll();
  CHECK(done);
  CHECK(rig.out->closed);
  CHECK(rig.out->pings.size() == before + 1);  // the ping in flight went out before the close
}
