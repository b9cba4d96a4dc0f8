// The water column's run-time switch in the daemon: K-Controller 461 / 460 and Modbus coil 4 go
// through the control model and take effect on the next ping; a late ping's water column is
// dropped and counted while its bathymetry goes out. Simulated time, test doubles at the edges.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "src/daemon/clock.hpp"
#include "src/daemon/control.hpp"
#include "src/daemon/daemon.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/mbemud.hpp"
#include "tests/daemon/doubles.hpp"

using mbemu::daemon::ControlSource;
using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::SimulatedClock;
using mbemu::model::UtcNs;
using mbemu::test::Captured;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000;

struct Rig {
  boost::asio::io_context io;
  SimulatedClock clock{kT0};
  std::shared_ptr<mbemu::sim::NavBuffer> nav = std::make_shared<mbemu::sim::NavBuffer>(8192, 1.0);
  std::shared_ptr<Captured> out = std::make_shared<Captured>();
  mbemu::test::GateEngine* engine = nullptr;
  std::unique_ptr<Daemon> daemon;
  explicit Rig(const DaemonConfig& cfg) {
    auto e = std::make_unique<mbemu::test::GateEngine>(nav);
    engine = e.get();
    daemon = std::make_unique<Daemon>(io, clock, cfg, std::move(e), nav,
                                      mbemu::model::Installation{},
                                      mbemu::model::SoundVelocityProfile{});
    daemon->add_output(std::make_unique<mbemu::test::CaptureOutput>("capture", out));
  }
  /// Advances in 10 ms steps to t, feeding navigation.
  void run_to(UtcNs t) {
    for (UtcNs now = clock.now_utc_ns() + 10 * kMs; now <= t; now += 10 * kMs) {
      clock.advance_to(now, [&] { mbemu::test::settle(io, *daemon); });
      mbemu::test::feed_fix(*daemon, now);
    }
    mbemu::test::settle(io, *daemon);
  }
};

DaemonConfig base_config() {
  DaemonConfig c;
  c.ping.interval_s = 0.05;
  c.navigation.on_stale = mbemu::daemon::OnStale::flag;
  return c;
}

}  // namespace

TEST_CASE("K-Controller 461 turns the water column on from the next ping, 460 off", "[daemon]") {
  DaemonConfig cfg = base_config();
  Rig rig(cfg);
  auto commands = mbemu::daemon::make_kongsberg_commands(cfg, mbemu::model::Installation{}, *rig.daemon);
  rig.daemon->start();
  rig.run_to(kT0 + 300 * kMs);
  const std::size_t pings_before = rig.out->pings.size();
  REQUIRE(pings_before > 0);
  CHECK(rig.out->water_columns.empty());  // off by default
  std::string reply;
  REQUIRE(commands->handle("$KSSIS,461,EM2040_1", "test", reply));
  CHECK(rig.daemon->controls().water_column);
  const std::size_t on_at = rig.out->pings.size();  // the next ping is the first with it
  rig.run_to(kT0 + 600 * kMs);
  REQUIRE(rig.out->pings.size() > on_at);
  // Every ping after the switch carries its water column, paired by its counter.
  CHECK(rig.out->water_columns.size() == rig.out->pings.size() - on_at);
  REQUIRE_FALSE(rig.out->water_columns.empty());
  CHECK(rig.out->water_columns.front().ping_counter == rig.out->pings[on_at].ping_counter);
  CHECK(rig.daemon->counters().water_column_out == rig.out->water_columns.size());
  REQUIRE(commands->handle("$KSSIS,460,EM2040_1", "test", reply));
  CHECK_FALSE(rig.daemon->controls().water_column);
  const std::size_t fans = rig.out->water_columns.size();
  rig.run_to(kT0 + 900 * kMs);
  CHECK(rig.out->water_columns.size() == fans);
  CHECK(commands->counters().rejected == 0);
}

TEST_CASE("Modbus coil 4 switches the water column through the control model", "[daemon]") {
  // The coil decodes to ControlState::water_column and reads back what is in force.
  std::array<std::uint8_t, mbemu::daemon::reg::kCoilCount> coils{};
  std::array<std::uint16_t, mbemu::daemon::reg::kHoldCount> hold{};
  mbemu::daemon::ControlState s;
  mbemu::daemon::encode_controls(s, coils, hold);
  CHECK(coils[mbemu::daemon::reg::kCoilWaterColumn] == 0);
  coils[mbemu::daemon::reg::kCoilWaterColumn] = 1;
  mbemu::daemon::ControlState next = s;
  mbemu::daemon::decode_controls(coils, hold, next);
  CHECK(next.water_column);
  // Applied as the Modbus server applies a write: the next ping carries water column.
  Rig rig(base_config());
  rig.daemon->start();
  rig.run_to(kT0 + 200 * kMs);
  CHECK(rig.out->water_columns.empty());
  rig.daemon->control().apply(mbemu::daemon::control_diff(rig.daemon->controls(), next),
                              ControlSource::modbus);
  const std::size_t on_at = rig.out->pings.size();
  rig.run_to(kT0 + 400 * kMs);
  CHECK(rig.out->water_columns.size() == rig.out->pings.size() - on_at);
  CHECK_FALSE(rig.out->water_columns.empty());
}

TEST_CASE("The water column of a late ping is dropped and counted, its bathymetry sent", "[daemon]") {
  DaemonConfig cfg = base_config();
  cfg.water_column.enabled = true;  // on from the configuration
  Rig rig(cfg);
  rig.daemon->start();
  rig.run_to(kT0 + 200 * kMs);
  REQUIRE_FALSE(rig.out->water_columns.empty());
  CHECK(rig.out->water_columns.size() == rig.out->pings.size());
  const std::size_t pings = rig.out->pings.size();
  const std::size_t fans = rig.out->water_columns.size();
  // The next job stays in the worker while simulated time passes three intervals.
  rig.engine->open.store(false);
  rig.engine->started.store(false);
  rig.clock.advance_to(kT0 + 260 * kMs);
  for (int i = 0; i < 10'000 && !rig.engine->started.load(); ++i)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  REQUIRE(rig.engine->started.load());
  rig.clock.advance_to(kT0 + 400 * kMs);
  rig.engine->open.store(true);
  mbemu::test::settle(rig.io, *rig.daemon);
  CHECK(rig.out->pings.size() > pings);        // the late ping's bathymetry went out
  CHECK(rig.daemon->counters().water_column_late >= 1);
  CHECK(rig.out->water_columns.size() + rig.daemon->counters().water_column_late ==
        rig.out->pings.size());
  CHECK(rig.out->water_columns.size() >= fans);
}
