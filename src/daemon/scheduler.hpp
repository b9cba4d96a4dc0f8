#pragma once
// The ping scheduler: absolute deadlines, no drift. Each deadline is the previous deadline plus
// the interval in integer nanoseconds, never "wake-up time plus interval", so late wake-ups do not
// accumulate. A wake-up later than a whole interval skips the deadlines it missed (counted) and
// keeps the grid. Ping time stamps are the deadlines themselves.
// Units: UTC ns (model::UtcNs) and seconds. Not thread safe (owned by the io thread).

#include <cstdint>

#include "src/model/time.hpp"

namespace mbemu::daemon {

/// How the ping interval is chosen.
struct IntervalPolicy {
  double fixed_interval_s = 0.0;  ///< > 0: fixed interval; 0: from the sonar's physics
  double max_rate_hz = 0.0;       ///< > 0: the interval is at least 1 / max_rate_hz; 0: no cap
};

/// The interval (s) to use given the sonar's physical interval (two-way travel time of the longest
/// beam plus overhead, capped by the model's maximum rate). Non-finite or non-positive physics
/// (e.g. no bottom yet) fall back to the cap, or 1 s without one.
[[nodiscard]] double choose_interval_s(const IntervalPolicy& policy, double physics_s) noexcept;

struct ScheduleTick {
  model::UtcNs ping_utc_ns = 0;  ///< the deadline this ping belongs to (its transmit time)
  std::int64_t lateness_ns = 0;  ///< wake-up time minus that deadline (>= 0 when woken by a timer)
  std::uint64_t missed = 0;      ///< deadlines skipped just before this one
};

class PingScheduler {
 public:
  /// Starts (or restarts after a stop) a grid whose first deadline is first_utc_ns.
  void start(model::UtcNs first_utc_ns) noexcept;
  [[nodiscard]] bool running() const noexcept { return running_; }
  void stop() noexcept { running_ = false; }
  /// The next deadline (meaningful while running).
  [[nodiscard]] model::UtcNs deadline_utc_ns() const noexcept { return deadline_utc_ns_; }
  /// Called when woken at now_utc_ns (>= deadline): returns the tick of the latest deadline not
  /// after now (skipping and counting whole missed intervals of interval_s), and moves the next
  /// deadline to that tick plus interval_s. interval_s must be > 0 (clamped to 1 us).
  ScheduleTick fire(model::UtcNs now_utc_ns, double interval_s) noexcept;
  /// After the clock was stepped: keeps the grid (its phase) and moves the next deadline to its
  /// first point not before now_utc_ns, forwards or back, counting nothing as missed.
  void realign(model::UtcNs now_utc_ns, double interval_s) noexcept;

  [[nodiscard]] std::uint64_t pings() const noexcept { return pings_; }
  [[nodiscard]] std::uint64_t missed_total() const noexcept { return missed_total_; }

 private:
  bool running_ = false;
  model::UtcNs deadline_utc_ns_ = 0;
  std::uint64_t pings_ = 0;
  std::uint64_t missed_total_ = 0;
};

}  // namespace mbemu::daemon
