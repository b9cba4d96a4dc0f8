// The sonar clock set from ZDA: the clock section of the configuration is checked like every
// other section, and on simulated time ZDA messages stating a time ahead of the local clock move
// ping times ahead by that much (to the ZDA's resolution), while `source: system` ignores them.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "tests/daemon/config_support.hpp"
#include "src/daemon/daemon.hpp"
#include "src/model/config_error.hpp"
#include "tests/daemon/doubles.hpp"

using mbemu::daemon::ClockSource;
using mbemu::daemon::Daemon;
using mbemu::daemon::DaemonConfig;
using mbemu::daemon::SimulatedClock;
using mbemu::model::ConfigError;
using mbemu::model::UtcNs;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr UtcNs kMs = 1'000'000;

// Line numbers matter: the tests below name them.
const char* const kClockConfig = R"(terrain:
  file: t.bag
navigation:
  inputs:
    - name: gnss
      type: udp
      listen_port: 5602
clock:
  source: zda
  zda_input: gnss
  window: 4
  max_step_s: 0.2
  slew_rate_ppm: 100
)";

std::string clock_config_with(const std::string& from, const std::string& to) {
  std::string s = kClockConfig;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  s.replace(at, from.size(), to);
  return s;
}

ConfigError reject(const std::string& text) { return mbemu::test::config_rejection(text, "clock.yaml"); }

/// Each ping with the local (base) clock's time when the daemon handed it out.
struct TimedPings {
  std::vector<std::pair<UtcNs, UtcNs>> ping_and_local_utc_ns;
};

class TimingOutput final : public mbemu::daemon::Output {
 public:
  TimingOutput(const SimulatedClock& local, std::shared_ptr<TimedPings> out)
      : local_(local), out_(std::move(out)) {}
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  void installation(const mbemu::model::Installation&) override {}
  void ping(const mbemu::model::Ping& p) override {
    out_->ping_and_local_utc_ns.emplace_back(p.t_utc_ns, local_.now_utc_ns());
  }
  void position(const mbemu::model::PositionSample&) override {}
  void attitude(std::span<const mbemu::model::AttitudeSample>) override {}
  void svp(const mbemu::model::SoundVelocityProfile&) override {}
  void count_injected_loss() noexcept override {}
  [[nodiscard]] mbemu::daemon::OutputCounters counters() const override {
    mbemu::daemon::OutputCounters oc;
    oc.sent = out_->ping_and_local_utc_ns.size();
    return oc;
  }
  void close() noexcept override {}

 private:
  std::string name_ = "timing";
  const SimulatedClock& local_;
  std::shared_ptr<TimedPings> out_;
};

/// A daemon on simulated local time. Navigation is stamped with the sonar's time (as a GNSS
/// states true time); a reference clock `reference_ahead_s` ahead of the local clock sends a ZDA
/// once per local second, its stated time truncated to 0.01 s, arriving `delay` later.
struct ClockRig {
  boost::asio::io_context io;
  SimulatedClock local{kT0};
  std::shared_ptr<mbemu::sim::NavBuffer> nav = std::make_shared<mbemu::sim::NavBuffer>(4096, 1.0);
  std::shared_ptr<TimedPings> out = std::make_shared<TimedPings>();
  std::unique_ptr<Daemon> daemon;
  UtcNs next_nav = kT0;
  UtcNs next_zda = kT0 + 1'000 * kMs;

  explicit ClockRig(DaemonConfig cfg) {
    cfg.ping.interval_s = 0.05;
    cfg.navigation.stale_after_s = 0.5;
    mbemu::model::SoundVelocityProfile svp;
    svp.points = {{0.0, 1490.0, 0, 0}, {100.0, 1480.0, 0, 0}};
    daemon = std::make_unique<Daemon>(io, local, cfg, std::make_unique<mbemu::test::FlatEngine>(nav),
                                      nav, mbemu::model::Installation{}, svp);
    daemon->add_output(std::make_unique<TimingOutput>(local, out));
  }
  void advance(UtcNs t) {
    local.advance_to(t, [&] { mbemu::test::settle(io, *daemon); });
  }
  void run_to(UtcNs t, double reference_ahead_s, const std::string& zda_from, UtcNs delay) {
    while (std::min(next_nav, next_zda) <= t) {
      if (next_nav <= next_zda) {
        advance(next_nav);
        mbemu::test::feed_fix(*daemon, daemon->sonar_clock().now_utc_ns());
        next_nav += 100 * kMs;
      } else {
        // Sent at next_zda (local), stating the reference time truncated to 10 ms.
        const UtcNs reference = next_zda + mbemu::model::seconds_to_ns(reference_ahead_s);
        advance(next_zda + delay);
        mbemu::model::ClockSample z;
        z.t_utc_ns = reference / (10 * kMs) * (10 * kMs);
        z.t_received_utc_ns = daemon->sonar_clock().now_utc_ns();  // as an input stamps it
        daemon->clock(z, zda_from);
        next_zda += 1'000 * kMs + 7 * kMs;  // the phase wanders across the 10 ms steps
      }
    }
    advance(t);
    mbemu::test::settle(io, *daemon);
  }
};

DaemonConfig zda_config() {
  DaemonConfig c;
  c.clock.source = ClockSource::zda;
  c.clock.zda_input = "gnss";
  return c;
}

}  // namespace

TEST_CASE("The clock section parses with its values, and defaults to the system clock", "[daemon]") {
  const DaemonConfig c = mbemu::daemon::parse_config(kClockConfig, "clock.yaml", "/etc/mbemu");
  CHECK(c.clock.source == ClockSource::zda);
  CHECK(c.clock.zda_input == "gnss");
  CHECK(c.clock.window == 4);
  CHECK(c.clock.max_step_s == 0.2);
  CHECK(c.clock.slew_rate_ppm == 100.0);
  const std::string no_clock(kClockConfig, std::string(kClockConfig).find("clock:"));
  const DaemonConfig d = mbemu::daemon::parse_config(no_clock, "clock.yaml", "/etc/mbemu");
  CHECK(d.clock.source == ClockSource::system);
  CHECK(d.clock.zda_input.empty());
}

TEST_CASE("Bad clock keys are errors naming the file, line and key", "[daemon]") {
  const auto unknown = reject(std::string(kClockConfig) + "  smoothing: 3\n");
  CHECK(unknown.file() == "clock.yaml");
  CHECK(unknown.key() == "clock.smoothing");
  CHECK(unknown.line() == 14);
  const auto source = reject(clock_config_with("source: zda", "source: gps"));
  CHECK(source.key() == "clock.source");
  CHECK(source.line() == 9);
  CHECK(std::string(source.what()).find("gps") != std::string::npos);
  const auto input = reject(clock_config_with("zda_input: gnss", "zda_input: gyro"));
  CHECK(input.key() == "clock.zda_input");
  CHECK(input.line() == 10);
  CHECK(std::string(input.what()).find("gyro") != std::string::npos);
  const auto window = reject(clock_config_with("window: 4", "window: 0"));
  CHECK(window.key() == "clock.window");
  CHECK(window.line() == 11);
  const auto step = reject(clock_config_with("max_step_s: 0.2", "max_step_s: soon"));
  CHECK(step.key() == "clock.max_step_s");
  CHECK(step.line() == 12);
  const auto slew = reject(clock_config_with("slew_rate_ppm: 100", "slew_rate_ppm: -5"));
  CHECK(slew.key() == "clock.slew_rate_ppm");
  CHECK(slew.line() == 13);
}

TEST_CASE("ZDA 2.5 s ahead of the local clock makes ping times 2.5 s ahead", "[daemon]") {
  ClockRig rig(zda_config());
  rig.run_to(kT0 + 100 * kMs, 2.5, "gnss", kMs);
  rig.daemon->start();
  CHECK(rig.daemon->status_line().find("clock zda (none yet)") != std::string::npos);
  rig.run_to(kT0 + 2'900 * kMs, 2.5, "gnss", kMs);
  // Two ZDA (local 1.001 and 2.008 s) are not enough to set the clock.
  CHECK(rig.daemon->status_line().find("clock zda (none yet)") != std::string::npos);
  const std::uint64_t stale_before = rig.daemon->counters().skipped_stale;
  rig.run_to(kT0 + 8'000 * kMs, 2.5, "gnss", kMs);
  // The third consistent ZDA arrives at local 3.015 s (after that deadline fired): the sonar
  // runs on the local clock until then.
  constexpr UtcNs kFirstStep = kT0 + 3'015 * kMs;
  const auto& timed = rig.out->ping_and_local_utc_ns;
  std::size_t first_after = 0;
  while (first_after < timed.size() && timed[first_after].second <= kFirstStep) {
    CHECK(timed[first_after].first == timed[first_after].second);
    ++first_after;
  }
  REQUIRE(first_after > 10);
  REQUIRE(timed.size() > first_after + 80);  // 20 Hz for about 5 s
  // Every later ping: 2.5 s ahead, less at most the 10 ms truncation and the 1 ms delay.
  for (std::size_t k = first_after; k < timed.size(); ++k) {
    const double ahead_s = mbemu::model::seconds_between(timed[k].second, timed[k].first);
    CHECK(ahead_s <= 2.5);
    CHECK(ahead_s >= 2.5 - 0.011);
  }
  // The grid is kept across the step (not restarted): every ping, before and after, on the
  // 50 ms grid that began at 0.101 s, and nothing counted as missed.
  for (const auto& [ping, local] : timed) CHECK((ping - (kT0 + 101 * kMs)) % (50 * kMs) == 0);
  for (std::size_t k = first_after + 1; k < timed.size(); ++k)
    CHECK(timed[k].first - timed[k - 1].first == 50 * kMs);
  CHECK(rig.daemon->counters().missed == 0);
  // Only the deadlines before the next navigation sample (100 ms, two deadlines) find the
  // navigation stamped before the step stale.
  CHECK(rig.daemon->counters().skipped_stale - stale_before <= 2);
  CHECK(rig.daemon->clock_offset_s() == Approx(2.5).margin(0.011));
  CHECK(rig.daemon->clock_discipline()->counters().steps == 1);
  CHECK(rig.daemon->clock_discipline()->counters().zda_used == 7);
  CHECK(rig.daemon->status_line().find("clock zda +2.49") != std::string::npos);
}

TEST_CASE("A small ZDA change is slewed, a large one stepped once it persists", "[daemon]") {
  DaemonConfig cfg = zda_config();
  cfg.clock.window = 4;
  cfg.clock.max_step_s = 0.5;
  cfg.clock.slew_rate_ppm = 1000.0;  // 1 ms per second
  ClockRig rig(cfg);
  rig.daemon->start();
  rig.run_to(kT0 + 3'500 * kMs, 2.5, "gnss", 0);  // three ZDA: set
  const double first_s = rig.daemon->clock_offset_s();
  CHECK(first_s == Approx(2.5).margin(0.01));
  // The reference moves 0.1 s: below max_step_s, so (once it persists) about 1 ms per second
  // of local time since the setting towards it.
  rig.run_to(kT0 + 13'500 * kMs, 2.6, "gnss", 0);
  CHECK(rig.daemon->clock_discipline()->counters().steps == 1);
  const double slewed_s = rig.daemon->clock_offset_s() - first_s;
  CHECK(slewed_s > 0.008);
  CHECK(slewed_s < 0.0102);
  // 3 s more: not on the first two messages (a glitch would look the same) ...
  rig.run_to(kT0 + 15'500 * kMs, 5.6, "gnss", 0);
  CHECK(rig.daemon->clock_discipline()->counters().steps == 1);
  CHECK(rig.daemon->clock_offset_s() < 2.62);
  // ... but stepped at once on the third.
  rig.run_to(kT0 + 16'500 * kMs, 5.6, "gnss", 0);
  CHECK(rig.daemon->clock_discipline()->counters().steps == 2);
  CHECK(rig.daemon->clock_offset_s() == Approx(5.6).margin(0.01));
}

TEST_CASE("A single wrong ZDA neither sets nor steps the sonar clock", "[daemon]") {
  ClockRig rig(zda_config());
  rig.daemon->start();
  rig.run_to(kT0 + 1'500 * kMs, 2.5, "gnss", kMs);  // one ZDA
  CHECK(rig.daemon->clock_offset_s() == 0.0);
  rig.run_to(kT0 + 5'500 * kMs, 2.5, "gnss", kMs);  // five: set
  REQUIRE(rig.daemon->clock_offset_s() == Approx(2.5).margin(0.011));
  rig.run_to(kT0 + 6'500 * kMs, 9.0, "gnss", kMs);  // one 6.5 s off
  CHECK(rig.daemon->clock_offset_s() == Approx(2.5).margin(0.011));
  rig.run_to(kT0 + 9'500 * kMs, 2.5, "gnss", kMs);
  CHECK(rig.daemon->clock_offset_s() == Approx(2.5).margin(0.011));
}

TEST_CASE("With source system, or from another input, ZDA is ignored", "[daemon]") {
  SECTION("source system") {
    DaemonConfig cfg;
    cfg.clock.source = ClockSource::system;
    ClockRig rig(cfg);
    rig.daemon->start();
    rig.run_to(kT0 + 5'000 * kMs, 2.5, "gnss", kMs);
    CHECK(rig.daemon->counters().zda_ignored == 4);
    CHECK(rig.daemon->status_line().find("clock system") != std::string::npos);
    CHECK(rig.daemon->clock_offset_s() == 0.0);
    REQUIRE(rig.out->ping_and_local_utc_ns.size() > 90);
    for (const auto& [ping, local] : rig.out->ping_and_local_utc_ns) CHECK(ping == local);
  }
  SECTION("zda from an input other than zda_input") {
    ClockRig rig(zda_config());
    rig.daemon->start();
    rig.run_to(kT0 + 5'000 * kMs, 2.5, "gyro", kMs);
    CHECK(rig.daemon->counters().zda_ignored == 4);
    CHECK(rig.daemon->clock_discipline()->counters().zda_used == 0);
    CHECK(rig.daemon->clock_offset_s() == 0.0);
    for (const auto& [ping, local] : rig.out->ping_and_local_utc_ns) CHECK(ping == local);
  }
}
