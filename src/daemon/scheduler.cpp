#include "src/daemon/scheduler.hpp"

#include <algorithm>
#include <cmath>

namespace mbemu::daemon {

double choose_interval_s(const IntervalPolicy& policy, double physics_s) noexcept {
  double interval_s = policy.fixed_interval_s > 0.0 ? policy.fixed_interval_s : physics_s;
  const double floor_s = policy.max_rate_hz > 0.0 ? 1.0 / policy.max_rate_hz : 0.0;
  if (!std::isfinite(interval_s) || interval_s <= 0.0) interval_s = floor_s > 0.0 ? floor_s : 1.0;
  return std::max(interval_s, floor_s);
}

void PingScheduler::start(model::UtcNs first_utc_ns) noexcept {
  running_ = true;
  deadline_utc_ns_ = first_utc_ns;
}

namespace {
std::int64_t interval_ns_of(double interval_s) noexcept {
  return std::max<std::int64_t>(model::seconds_to_ns(interval_s), 1000);
}
}  // namespace

void PingScheduler::realign(model::UtcNs now_utc_ns, double interval_s) noexcept {
  const std::int64_t interval_ns = interval_ns_of(interval_s);
  if (deadline_utc_ns_ < now_utc_ns)
    deadline_utc_ns_ += (now_utc_ns - deadline_utc_ns_ + interval_ns - 1) / interval_ns * interval_ns;
  else
    deadline_utc_ns_ -= (deadline_utc_ns_ - now_utc_ns) / interval_ns * interval_ns;
}

ScheduleTick PingScheduler::fire(model::UtcNs now_utc_ns, double interval_s) noexcept {
  const std::int64_t interval_ns = interval_ns_of(interval_s);
  ScheduleTick tick;
  if (now_utc_ns - deadline_utc_ns_ >= interval_ns) {
    // Woken more than a whole interval late: skip to the latest deadline not after now.
    const std::int64_t k = (now_utc_ns - deadline_utc_ns_) / interval_ns;
    deadline_utc_ns_ += k * interval_ns;
    tick.missed = static_cast<std::uint64_t>(k);
    missed_total_ += tick.missed;
  }
  tick.ping_utc_ns = deadline_utc_ns_;
  tick.lateness_ns = now_utc_ns - deadline_utc_ns_;
  deadline_utc_ns_ += interval_ns;
  ++pings_;
  return tick;
}

}  // namespace mbemu::daemon
