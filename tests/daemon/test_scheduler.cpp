// The ping scheduler and the simulated clock: absolute deadlines, no drift, missed pings counted.

#include <catch2/catch.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "src/daemon/clock.hpp"
#include "src/daemon/scheduler.hpp"

using mbemu::daemon::choose_interval_s;
using mbemu::daemon::IntervalPolicy;
using mbemu::daemon::PingScheduler;
using mbemu::daemon::SimulatedClock;
using mbemu::daemon::Timer;
using mbemu::model::UtcNs;

namespace {
constexpr UtcNs kT0 = 1'600'000'000LL * 1'000'000'000LL;  // 2020-09-13T12:26:40Z
}

TEST_CASE("Ten thousand pings with late wake-ups stay on the absolute grid", "[daemon]") {
  PingScheduler s;
  s.start(kT0);
  const double interval_s = 0.02;  // 50 Hz
  const std::int64_t interval_ns = 20'000'000;
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::int64_t> late(0, interval_ns - 1);
  for (std::int64_t k = 0; k < 10'000; ++k) {
    const UtcNs wake = s.deadline_utc_ns() + late(rng);
    const auto tick = s.fire(wake, interval_s);
    // The ping time is the k-th grid point, computed here independently of the scheduler.
    REQUIRE(tick.ping_utc_ns == kT0 + k * interval_ns);
    REQUIRE(tick.missed == 0);
    REQUIRE(tick.lateness_ns == wake - tick.ping_utc_ns);
  }
  CHECK(s.deadline_utc_ns() == kT0 + 10'000 * interval_ns);
  CHECK(s.pings() == 10'000);
  CHECK(s.missed_total() == 0);
}

TEST_CASE("A varying physical interval accumulates exactly the sum of its intervals", "[daemon]") {
  PingScheduler s;
  s.start(kT0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> interval(0.01, 0.5);
  std::uniform_real_distribution<double> late_frac(0.0, 0.99);
  UtcNs expected = kT0;
  for (int k = 0; k < 10'000; ++k) {
    const double dt_s = interval(rng);
    const UtcNs wake = s.deadline_utc_ns() + static_cast<std::int64_t>(late_frac(rng) * dt_s * 1e8);
    const auto tick = s.fire(wake, dt_s);
    REQUIRE(tick.ping_utc_ns == expected);
    expected += static_cast<std::int64_t>(dt_s * 1e9 + 0.5);
  }
  CHECK(s.deadline_utc_ns() == expected);
}

TEST_CASE("A wake-up several intervals late skips and counts the missed pings", "[daemon]") {
  PingScheduler s;
  s.start(kT0);
  const std::int64_t interval_ns = 100'000'000;  // 10 Hz
  (void)s.fire(kT0, 0.1);
  // Woken 3.5 intervals after the second deadline: deadlines 1, 2, 3 are missed, 4 is pinged.
  const auto tick = s.fire(kT0 + interval_ns + 350'000'000, 0.1);
  CHECK(tick.missed == 3);
  CHECK(tick.ping_utc_ns == kT0 + 4 * interval_ns);
  CHECK(tick.lateness_ns == 50'000'000);
  CHECK(s.deadline_utc_ns() == kT0 + 5 * interval_ns);
  CHECK(s.missed_total() == 3);
}

TEST_CASE("The interval follows physics, a fixed setting, and the rate cap", "[daemon]") {
  CHECK(choose_interval_s(IntervalPolicy{0.0, 0.0}, 0.25) == Approx(0.25));
  CHECK(choose_interval_s(IntervalPolicy{0.0, 50.0}, 0.01) == Approx(0.02));
  CHECK(choose_interval_s(IntervalPolicy{0.0, 50.0}, 0.3) == Approx(0.3));
  CHECK(choose_interval_s(IntervalPolicy{0.5, 0.0}, 0.3) == Approx(0.5));
  CHECK(choose_interval_s(IntervalPolicy{0.01, 20.0}, 0.3) == Approx(0.05));
  CHECK(choose_interval_s(IntervalPolicy{0.0, 10.0}, -1.0) == Approx(0.1));
  CHECK(choose_interval_s(IntervalPolicy{0.0, 0.0}, std::numeric_limits<double>::quiet_NaN()) ==
        Approx(1.0));
}

TEST_CASE("Simulated timers fire in deadline order at their deadlines", "[daemon]") {
  boost::asio::io_context io;
  SimulatedClock clock(kT0);
  auto a = clock.make_timer(io);
  auto b = clock.make_timer(io);
  std::vector<std::pair<char, UtcNs>> fired;
  a->wait_until(kT0 + 300, [&] { fired.emplace_back('a', clock.now_utc_ns()); });
  b->wait_until(kT0 + 100, [&] {
    fired.emplace_back('b', clock.now_utc_ns());
    b->wait_until(kT0 + 200, [&] { fired.emplace_back('B', clock.now_utc_ns()); });
  });
  clock.advance_to(kT0 + 250);
  REQUIRE(fired.size() == 2);
  CHECK(fired[0] == std::make_pair('b', kT0 + 100));
  CHECK(fired[1] == std::make_pair('B', kT0 + 200));
  CHECK(clock.now_utc_ns() == kT0 + 250);
  a->cancel();
  clock.advance_to(kT0 + 1000);
  CHECK(fired.size() == 2);
}

TEST_CASE("A periodic task on the simulated clock keeps its grid over 10 000 periods", "[daemon]") {
  boost::asio::io_context io;
  SimulatedClock clock(kT0);
  auto timer = clock.make_timer(io);
  PingScheduler s;
  s.start(kT0 + 1'000'000);
  std::vector<UtcNs> stamps;
  stamps.reserve(10'000);
  std::function<void()> on_fire = [&] {
    const auto tick = s.fire(clock.now_utc_ns(), 0.02);
    stamps.push_back(tick.ping_utc_ns);
    if (stamps.size() < 10'000) timer->wait_until(s.deadline_utc_ns(), on_fire);
  };
  timer->wait_until(s.deadline_utc_ns(), on_fire);
  clock.advance_to(kT0 + 1'000LL * 1'000'000'000LL);
  REQUIRE(stamps.size() == 10'000);
  for (std::size_t k = 0; k < stamps.size(); ++k)
    REQUIRE(stamps[k] == kT0 + 1'000'000 + static_cast<std::int64_t>(k) * 20'000'000);
}

TEST_CASE("After a clock step the grid keeps its phase, forwards and back, and misses nothing",
          "[daemon]") {
  constexpr UtcNs kMs = 1'000'000;
  PingScheduler s;
  s.start(kT0 + 101 * kMs);
  (void)s.fire(kT0 + 101 * kMs, 0.05);
  REQUIRE(s.deadline_utc_ns() == kT0 + 151 * kMs);
  s.realign(kT0 + 2'620 * kMs, 0.05);  // stepped 2.5 s ahead
  CHECK(s.deadline_utc_ns() == kT0 + 2'651 * kMs);
  s.realign(kT0 + 1'000 * kMs, 0.05);  // and back
  CHECK(s.deadline_utc_ns() == kT0 + 1'001 * kMs);
  s.realign(kT0 + 1'001 * kMs, 0.05);  // on a grid point: stays
  CHECK(s.deadline_utc_ns() == kT0 + 1'001 * kMs);
  CHECK(s.missed_total() == 0);
}
