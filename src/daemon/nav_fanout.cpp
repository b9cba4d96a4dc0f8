#include "src/daemon/nav_fanout.hpp"

#include <algorithm>
#include <span>

namespace mbemu::daemon {
namespace {
std::int64_t period_ns_of(double rate_hz) noexcept {
  return std::max<std::int64_t>(model::seconds_to_ns(1.0 / rate_hz), 1);
}
}  // namespace

NavFanout::NavFanout(Clock& clock, std::unique_ptr<Timer> timer,
                     const std::vector<std::unique_ptr<Output>>& outputs, DaemonCounters& counters,
                     double position_rate_hz, double attitude_rate_hz)
    : clock_(clock), timer_(std::move(timer)), outputs_(outputs), counters_(counters),
      position_period_ns_(period_ns_of(position_rate_hz)),
      attitude_period_ns_(period_ns_of(attitude_rate_hz)), batch_(kAttitudeBatch) {}

void NavFanout::send_position(const model::PositionSample& fix, model::UtcNs now_utc_ns) {
  for (const auto& o : outputs_) o->position(fix);
  sent_any_fix_ = true;
  last_fix_out_utc_ns_ = now_utc_ns;
}

void NavFanout::position(const model::PositionSample& fix) {
  if (closed_) return;
  const model::UtcNs now = clock_.now_utc_ns();
  if (!have_held_fix_ && (!sent_any_fix_ || now - last_fix_out_utc_ns_ >= position_period_ns_)) {
    send_position(fix, now);
    return;
  }
  if (have_held_fix_) ++counters_.positions_coalesced;
  held_fix_ = fix;
  have_held_fix_ = true;
  arm();
}

void NavFanout::attitude(const model::AttitudeSample& att) {
  if (closed_) return;
  if (batch_count_ == batch_.size()) {
    // Full: the oldest gives way.
    batch_head_ = (batch_head_ + 1) % batch_.size();
    --batch_count_;
    ++counters_.attitudes_coalesced;
  }
  if (batch_count_ == 0 && last_attitude_out_utc_ns_ == 0)
    last_attitude_out_utc_ns_ = clock_.now_utc_ns();
  batch_[(batch_head_ + batch_count_) % batch_.size()] = att;
  ++batch_count_;
  arm();
}

void NavFanout::flush_attitude() {
  last_attitude_out_utc_ns_ = clock_.now_utc_ns();
  if (batch_count_ == 0) return;
  // In time order: the ring's two parts, oldest first.
  const std::size_t first = std::min(batch_count_, batch_.size() - batch_head_);
  const std::span<const model::AttitudeSample> a(batch_.data() + batch_head_, first);
  const std::span<const model::AttitudeSample> b(batch_.data(), batch_count_ - first);
  for (const auto& o : outputs_) {
    o->attitude(a);
    if (!b.empty()) o->attitude(b);
  }
  batch_head_ = 0;
  batch_count_ = 0;
}

void NavFanout::arm() {
  if (closed_) return;
  bool any = false;
  model::UtcNs at = 0;
  if (have_held_fix_) {
    at = last_fix_out_utc_ns_ + position_period_ns_;
    any = true;
  }
  if (batch_count_ > 0) {
    const model::UtcNs att_at = last_attitude_out_utc_ns_ + attitude_period_ns_;
    at = any ? std::min(at, att_at) : att_at;
    any = true;
  }
  if (!any || (armed_ && armed_utc_ns_ <= at)) return;
  armed_ = true;
  armed_utc_ns_ = at;
  timer_->wait_until(at, [this] { on_timer(); });
}

void NavFanout::rearm() {
  if (!armed_) return;
  armed_ = false;
  // Held items keep their turn relative to now on the new time.
  const model::UtcNs now = clock_.now_utc_ns();
  last_fix_out_utc_ns_ = std::min(last_fix_out_utc_ns_, now);
  last_attitude_out_utc_ns_ = std::min(last_attitude_out_utc_ns_, now);
  arm();
}

void NavFanout::on_timer() {
  armed_ = false;
  const model::UtcNs now = clock_.now_utc_ns();
  if (have_held_fix_ && now - last_fix_out_utc_ns_ >= position_period_ns_) {
    have_held_fix_ = false;
    send_position(held_fix_, now);
  }
  if (batch_count_ > 0 && now - last_attitude_out_utc_ns_ >= attitude_period_ns_) flush_attitude();
  arm();
}

void NavFanout::close() {
  if (closed_) return;
  timer_->cancel();
  armed_ = false;
  if (have_held_fix_) {
    have_held_fix_ = false;
    send_position(held_fix_, clock_.now_utc_ns());
  }
  flush_attitude();
  closed_ = true;
}

}  // namespace mbemu::daemon
