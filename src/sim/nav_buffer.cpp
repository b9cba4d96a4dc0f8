#include "src/sim/nav_buffer.hpp"

#include <algorithm>
#include <cmath>

#include "src/sim/frames.hpp"

namespace mbemu::sim {

template <typename S>
bool NavBuffer::Ring<S>::push(const S& s, std::int64_t retain_ns) {
  if (count < data.size()) {
    data[(head + count) % data.size()] = s;
    ++count;
    return true;
  }
  if (s.t - data[head].t < retain_ns) {
    // Every sample held is still needed: keep them, the newest becomes this one.
    data[(head + count - 1) % data.size()] = s;
    return false;
  }
  data[head] = s;
  head = (head + 1) % data.size();
  return true;
}

NavCheck nav_usability(const NavPosition& position, const NavAttitude& attitude,
                       const NavLimits& limits) noexcept {
  NavCheck c;
  if (!position.usable() || !attitude.usable()) {
    if (position.status != NavStatus::empty && attitude.status != NavStatus::empty)
      c.age_s = std::max({0.0, position.age_s, attitude.age_s});
    return c;
  }
  // A sample stated after the ping (an input clock slightly ahead) is fresh: age 0.
  c.age_s = std::max({0.0, position.age_s, attitude.age_s});
  c.usability = limits.predicts(c.age_s) ? NavUsability::usable : NavUsability::stale;
  return c;
}

NavBuffer::NavBuffer(std::size_t capacity, NavLimits limits) {
  limits.stale_after_s = std::max(0.0, limits.stale_after_s);
  limits_ = limits;
  capacity = std::max<std::size_t>(capacity, 2);
  pos_.data.resize(capacity);
  att_.data.resize(capacity);
}

NavCheck NavBuffer::check(model::UtcNs t_utc_ns) const {
  const std::lock_guard lock(mutex_);
  return nav_usability(position_locked(t_utc_ns), attitude_locked(t_utc_ns), limits_);
}

void NavBuffer::set_limits(const NavLimits& limits) {
  const std::lock_guard lock(mutex_);
  limits_ = limits;
  limits_.stale_after_s = std::max(0.0, limits.stale_after_s);
}

NavLimits NavBuffer::limits() const {
  const std::lock_guard lock(mutex_);
  return limits_;
}

double NavBuffer::max_extrapolation_s() const {
  const std::lock_guard lock(mutex_);
  return limits_.max_extrapolation_s();
}

std::uint64_t NavBuffer::replaced_newest() const {
  const std::lock_guard lock(mutex_);
  return replaced_newest_;
}

bool NavBuffer::push(const model::PositionSample& fix) {
  const std::lock_guard lock(mutex_);
  if (pos_.count > 0 && fix.t_utc_ns <= pos_.at(pos_.count - 1).t) return false;
  if (!std::isfinite(fix.lat_deg) || !std::isfinite(fix.lon_deg)) return false;
  if (!pos_.push(Pos{fix.t_utc_ns, fix.lat_deg, wrap_180_deg(fix.lon_deg), fix.ellipsoid_height_m,
                     static_cast<double>(fix.sog_m_s), static_cast<double>(fix.cog_deg)},
                 model::seconds_to_ns(limits_.retain_s)))
    ++replaced_newest_;
  return true;
}

bool NavBuffer::push(const model::AttitudeSample& att) {
  const std::lock_guard lock(mutex_);
  if (att_.count > 0 && att.t_utc_ns <= att_.at(att_.count - 1).t) return false;
  if (!std::isfinite(att.roll_deg) || !std::isfinite(att.pitch_deg) ||
      !std::isfinite(att.heading_deg) || !std::isfinite(att.heave_up_m))
    return false;
  if (!att_.push(Att{att.t_utc_ns, att.roll_deg, att.pitch_deg, wrap_360_deg(att.heading_deg),
                     att.heave_up_m},
                 model::seconds_to_ns(limits_.retain_s)))
    ++replaced_newest_;
  return true;
}

void NavBuffer::clear() {
  const std::lock_guard lock(mutex_);
  pos_.count = pos_.head = 0;
  att_.count = att_.head = 0;
}

template <typename S>
std::size_t NavBuffer::at_or_before(const Ring<S>& r, model::UtcNs t) {
  // Binary search over the ring in time order.
  std::size_t lo = 0, hi = r.count;  // at(lo).t <= t; at(hi).t > t or hi == count
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (r.at(mid).t <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

template <typename S>
bool NavBuffer::bracket(const Ring<S>& r, model::UtcNs t, const NavLimits& limits,
                        std::size_t& k0, std::size_t& k1, NavStatus& status) {
  if (r.count < 2) {  // one sample gives no rate and no interval: nothing to answer with
    status = NavStatus::empty;
    return false;
  }
  const model::UtcNs newest = r.at(r.count - 1).t;
  if (t < r.at(0).t) {
    status = NavStatus::too_old;
    return false;
  }
  if (t >= newest) {
    k1 = r.count - 1;
    if (t == newest) {
      status = NavStatus::ok;
      k0 = k1;
      return true;
    }
    const double age_s = model::seconds_between(newest, t);
    if (age_s > limits.max_extrapolation_s()) {
      status = NavStatus::too_new;
      return false;
    }
    status = limits.predicts(age_s) ? NavStatus::predicted : NavStatus::extrapolated;
    // The rate over at least the minimum baseline; without a sample that old, hold the newest.
    const model::UtcNs baseline_utc_ns =
        newest - model::seconds_to_ns(NavLimits::min_rate_baseline_s);
    k0 = r.at(0).t <= baseline_utc_ns ? at_or_before(r, baseline_utc_ns) : k1;
    return true;
  }
  k0 = at_or_before(r, t);
  k1 = k0 + 1;
  status = NavStatus::ok;
  return true;
}

namespace {

double fraction(model::UtcNs t0, model::UtcNs t1, model::UtcNs t) {
  if (t1 == t0) return 0.0;
  return static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
}

}  // namespace

NavPosition NavBuffer::position_at(model::UtcNs t_utc_ns) const {
  const std::lock_guard lock(mutex_);
  return position_locked(t_utc_ns);
}

NavPosition NavBuffer::position_locked(model::UtcNs t_utc_ns) const {
  NavPosition out;
  std::size_t k0 = 0, k1 = 0;
  if (!bracket(pos_, t_utc_ns, limits_, k0, k1, out.status)) {
    if (pos_.count > 0) out.age_s = model::seconds_between(pos_.at(pos_.count - 1).t, t_utc_ns);
    return out;
  }
  const Pos& a = pos_.at(k0);
  const Pos& b = pos_.at(k1);
  const double f = fraction(a.t, b.t, t_utc_ns);
  out.lat_deg = a.lat + f * (b.lat - a.lat);
  out.lon_deg = wrap_180_deg(a.lon + f * wrap_180_deg(b.lon - a.lon));
  out.ellipsoid_height_m = a.h + f * (b.h - a.h);
  out.age_s = model::seconds_between(pos_.at(pos_.count - 1).t, t_utc_ns);
  if (k0 != k1) {
    // Speed and course from the two fixes (local flat approximation over one interval).
    constexpr double kMetresPerDegLat = 111'320.0;
    const double dt_s = model::seconds_between(a.t, b.t);
    const double dn_m = (b.lat - a.lat) * kMetresPerDegLat;
    const double de_m = wrap_180_deg(b.lon - a.lon) * kMetresPerDegLat *
                        std::cos(deg2rad(0.5 * (a.lat + b.lat)));
    out.sog_m_s = std::hypot(dn_m, de_m) / dt_s;
    out.cog_deg = wrap_360_deg(rad2deg(std::atan2(de_m, dn_m)));
  } else {
    out.sog_m_s = b.sog;
    out.cog_deg = b.cog;
  }
  return out;
}

NavAttitude NavBuffer::attitude_at(model::UtcNs t_utc_ns) const {
  const std::lock_guard lock(mutex_);
  return attitude_locked(t_utc_ns);
}

NavAttitude NavBuffer::attitude_locked(model::UtcNs t_utc_ns) const {
  NavAttitude out;
  std::size_t k0 = 0, k1 = 0;
  if (!bracket(att_, t_utc_ns, limits_, k0, k1, out.status)) {
    if (att_.count > 0) out.age_s = model::seconds_between(att_.at(att_.count - 1).t, t_utc_ns);
    return out;
  }
  const Att& a = att_.at(k0);
  const Att& b = att_.at(k1);
  // Past the newest sample the rate holds for one baseline at most, then the angles hold: a
  // rate is never carried further than it was measured over.
  const double f = std::min(fraction(a.t, b.t, t_utc_ns), 2.0);
  out.roll_deg = a.roll + f * (b.roll - a.roll);
  out.pitch_deg = a.pitch + f * (b.pitch - a.pitch);
  out.heading_deg = wrap_360_deg(a.heading + f * wrap_180_deg(b.heading - a.heading));
  out.heave_up_m = a.heave + f * (b.heave - a.heave);
  out.age_s = model::seconds_between(att_.at(att_.count - 1).t, t_utc_ns);
  return out;
}

std::size_t NavBuffer::position_count() const {
  const std::lock_guard lock(mutex_);
  return pos_.count;
}
std::size_t NavBuffer::attitude_count() const {
  const std::lock_guard lock(mutex_);
  return att_.count;
}
model::UtcNs NavBuffer::position_newest_utc_ns() const {
  const std::lock_guard lock(mutex_);
  return pos_.count ? pos_.at(pos_.count - 1).t : 0;
}
model::UtcNs NavBuffer::attitude_newest_utc_ns() const {
  const std::lock_guard lock(mutex_);
  return att_.count ? att_.at(att_.count - 1).t : 0;
}

}  // namespace mbemu::sim
