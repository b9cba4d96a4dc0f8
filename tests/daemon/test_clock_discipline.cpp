// The clock discipline alone (pure: offset samples in, decisions out): a single ZDA never sets the
// clock, an outlier never steps it, a real jump of the source is stepped to once it persists, and
// small differences are slewed at the configured rate.

#include <catch2/catch.hpp>

#include <cstdint>

#include "src/daemon/clock_discipline.hpp"

using mbemu::daemon::ClockAction;
using mbemu::daemon::ClockConfig;
using mbemu::daemon::ClockDecision;
using mbemu::daemon::ClockDiscipline;
using mbemu::daemon::OffsetKind;
using mbemu::model::UtcNs;

namespace {

constexpr UtcNs kT0 = 1'700'000'000LL * 1'000'000'000LL;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000 * kMs;

ClockConfig config(int window) {
  ClockConfig c;
  c.source = mbemu::daemon::ClockSource::zda;
  c.window = window;
  c.max_step_s = 0.5;
  c.slew_rate_ppm = 1000.0;  // 1 ms per second
  return c;
}

/// Feeds ZDA-kind samples one per second from local time t, applying each decision to offset_ns.
struct Feeder {
  ClockDiscipline d;
  std::int64_t offset_ns = 0;
  UtcNs t_local_ns = kT0;
  explicit Feeder(int window) : d(config(window), "") {}
  ClockDecision feed(std::int64_t sample_ns) {
    t_local_ns += kSecond;
    const ClockDecision decision = d.sample(sample_ns, t_local_ns, OffsetKind::zda, offset_ns);
    if (decision.action != ClockAction::none) offset_ns = decision.offset_ns;
    return decision;
  }
};

}  // namespace

TEST_CASE("A single ZDA does not set the clock; three consistent ones do", "[daemon]") {
  Feeder f(8);
  CHECK(f.feed(2'500 * kMs).action == ClockAction::none);
  CHECK(f.feed(2'493 * kMs).action == ClockAction::none);
  CHECK_FALSE(f.d.clock_set());
  const ClockDecision third = f.feed(2'496 * kMs);
  CHECK(third.action == ClockAction::step);
  // The largest consistent offset: delay and truncation only make an offset smaller.
  CHECK(third.offset_ns == 2'500 * kMs);
  CHECK(f.d.clock_set());
  CHECK(f.d.counters().steps == 1);
}

TEST_CASE("An outlier does not step the clock, nor become the estimate", "[daemon]") {
  Feeder f(8);
  for (int k = 0; k < 4; ++k) (void)f.feed(2'500 * kMs);
  REQUIRE(f.offset_ns == 2'500 * kMs);
  // One message 5 s off (a wrong ZDA, a reference glitch): above max_step_s, but alone.
  const ClockDecision glitch = f.feed(7'500 * kMs);
  CHECK(glitch.action != ClockAction::step);
  CHECK(f.offset_ns == 2'500 * kMs);
  CHECK(f.d.estimate_ns() == 2'500 * kMs);
  CHECK(f.d.counters().outliers == 1);
  CHECK(f.d.counters().steps == 1);
  // Nor does a single one slightly too far to slew (0.7 s).
  (void)f.feed(3'200 * kMs);
  CHECK(f.offset_ns == 2'500 * kMs);
  CHECK(f.d.counters().steps == 1);
}

TEST_CASE("A real jump of the source is stepped to once it persists", "[daemon]") {
  Feeder f(4);
  for (int k = 0; k < 3; ++k) (void)f.feed(2'500 * kMs);
  REQUIRE(f.offset_ns == 2'500 * kMs);
  CHECK(f.feed(5'600 * kMs).action != ClockAction::step);
  CHECK(f.feed(5'600 * kMs).action != ClockAction::step);  // half the window: no majority yet
  CHECK(f.offset_ns == 2'500 * kMs);
  const ClockDecision d = f.feed(5'600 * kMs);
  CHECK(d.action == ClockAction::step);
  CHECK(d.offset_ns == 5'600 * kMs);
  CHECK(f.d.counters().steps == 2);
}

TEST_CASE("A small difference is slewed at slew_rate_ppm, never stepped", "[daemon]") {
  Feeder f(4);
  for (int k = 0; k < 3; ++k) (void)f.feed(2'500 * kMs);
  // The source moves 5 ms (inside the ZDA floor: no outlier): 1 ms per second towards it.
  std::int64_t previous_ns = f.offset_ns;
  for (int k = 0; k < 5; ++k) {
    const ClockDecision d = f.feed(2'505 * kMs);
    REQUIRE(d.action == ClockAction::slew);
    CHECK(f.offset_ns - previous_ns == 1 * kMs);
    previous_ns = f.offset_ns;
  }
  CHECK(f.offset_ns == 2'505 * kMs);
  CHECK(f.feed(2'505 * kMs).offset_ns == 2'505 * kMs);  // arrived: stays
  CHECK(f.d.counters().steps == 1);
}

TEST_CASE("1PPS: edges on the 1 s grid pair with their ZDA; a stray edge does not", "[daemon]") {
  ClockDiscipline d(config(8), "gnss");
  std::int64_t offset_ns = 0;
  constexpr std::int64_t kAheadNs = 2'500 * kMs;
  for (int k = 0; k < 6; ++k) {
    const UtcNs second = kT0 + 10 * kSecond + k * kSecond;  // reference time
    d.edge(second - kAheadNs);
    if (k == 2) d.edge(second - kAheadNs + 300 * kMs);  // a glitch on the line
    const ClockDecision z = d.zda(second, second - kAheadNs + 150 * kMs, offset_ns);
    if (z.action != ClockAction::none) offset_ns = z.offset_ns;
  }
  CHECK(d.pps_in_use());
  CHECK(offset_ns == kAheadNs);  // exact: from the edges, not the 150 ms late arrival
  CHECK(d.counters().pps_edges == 7);
  CHECK(d.counters().pps_off_grid == 2);  // the first (nothing before it) and the glitch
  CHECK(d.counters().pps_used == 5);
}
