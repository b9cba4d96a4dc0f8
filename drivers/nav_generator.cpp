#include "drivers/nav_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "drivers/nav_format.hpp"
#include "src/model/geodesy.hpp"

namespace mbemu::drivers {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using model::wrap_180_deg;
using model::wrap_360_deg;

/// SplitMix64: a small, portable, seedable generator (the same phases on every platform).
std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

double unit_random(std::uint64_t& state) noexcept {
  return static_cast<double>(splitmix64(state) >> 11U) * 0x1.0p-53;
}

}  // namespace

double NavGenerator::Channel::value(double t_s) const noexcept {
  double v = 0.0;
  for (const Term& k : terms) v += k.amplitude * std::sin(k.omega_rad_s * t_s + k.phase_rad);
  return v;
}

double NavGenerator::Channel::rate(double t_s) const noexcept {
  double v = 0.0;
  for (const Term& k : terms)
    v += k.amplitude * k.omega_rad_s * std::cos(k.omega_rad_s * t_s + k.phase_rad);
  return v;
}

NavGenerator::NavGenerator(NavGeneratorConfig config) : config_(std::move(config)) {
  if (config_.waypoints.size() < 2)
    throw std::invalid_argument("navigation generator: waypoints: at least 2 are needed");
  if (!(config_.speed_m_s > 0.0) || !std::isfinite(config_.speed_m_s))
    throw std::invalid_argument("navigation generator: speed_m_s must be > 0");
  double along_m = 0.0;
  for (std::size_t i = 0; i + 1 < config_.waypoints.size(); ++i) {
    const Waypoint& a = config_.waypoints[i];
    const Waypoint& b = config_.waypoints[i + 1];
    for (const Waypoint& w : {a, b})
      if (!(std::abs(w.lat_deg) < 90.0) || !(std::abs(w.lon_deg) <= 180.0))
        throw std::invalid_argument("navigation generator: waypoint " + std::to_string(i) +
                                    ": latitude or longitude out of range");
    const model::EarthRadii r = model::wgs84_radii(0.5 * (a.lat_deg + b.lat_deg));
    const double north_m = (b.lat_deg - a.lat_deg) * kDeg * r.meridian_m;
    const double east_m = wrap_180_deg(b.lon_deg - a.lon_deg) * kDeg * r.prime_vertical_m *
                          std::cos(0.5 * (a.lat_deg + b.lat_deg) * kDeg);
    const double len_m = std::hypot(north_m, east_m);
    if (len_m < 1.0)
      throw std::invalid_argument("navigation generator: waypoints " + std::to_string(i) + " and " +
                                  std::to_string(i + 1) + " are less than 1 m apart");
    Leg leg;
    leg.from = a;
    leg.to = b;
    leg.start_m = along_m;
    leg.end_m = along_m + len_m;
    leg.course_deg = wrap_360_deg(std::atan2(east_m, north_m) / kDeg);
    legs_.push_back(leg);
    along_m = leg.end_m;
  }
  // Motion: three terms per channel with seeded phases.
  std::uint64_t state = config_.seed;
  const auto make = [&](const MotionChannel& c) {
    if (!(c.period_s > 0.0))
      throw std::invalid_argument("navigation generator: motion period_s must be > 0");
    Channel ch;
    const double period_factor[3] = {1.0, 1.37, 0.61};
    const double amplitude_factor[3] = {1.0, 0.45, 0.30};
    for (int k = 0; k < 3; ++k) {
      ch.terms[k].amplitude = c.amplitude * amplitude_factor[k];
      ch.terms[k].omega_rad_s = 2.0 * std::numbers::pi / (c.period_s * period_factor[k]);
      ch.terms[k].phase_rad = 2.0 * std::numbers::pi * unit_random(state);
    }
    return ch;
  };
  roll_ = make(config_.motion.roll_deg);
  pitch_ = make(config_.motion.pitch_deg);
  heave_ = make(config_.motion.heave_m);
  yaw_ = make(config_.motion.yaw_deg);
}

void NavGenerator::locate(double s_m, std::size_t& leg, double& into_m,
                          bool& reverse) const noexcept {
  const double length_m = legs_.back().end_m;
  reverse = false;
  if (s_m < 0.0) s_m = 0.0;
  if (config_.loop) {
    s_m = std::fmod(s_m, 2.0 * length_m);
    if (s_m > length_m) {
      s_m = 2.0 * length_m - s_m;
      reverse = true;
    }
  } else if (s_m > length_m) {
    s_m = length_m;
  }
  leg = 0;
  while (leg + 1 < legs_.size() && s_m > legs_[leg].end_m) ++leg;
  into_m = s_m - legs_[leg].start_m;
}

model::PositionSample NavGenerator::position_at(model::UtcNs t) const noexcept {
  const double t_s = model::seconds_between(config_.start_utc_ns, t);
  const double s_m = config_.speed_m_s * t_s;
  std::size_t i = 0;
  double into_m = 0.0;
  bool reverse = false;
  locate(s_m, i, into_m, reverse);
  const Leg& leg = legs_[i];
  const double f = into_m / (leg.end_m - leg.start_m);
  model::PositionSample p;
  p.t_utc_ns = t;
  p.lat_deg = leg.from.lat_deg + f * (leg.to.lat_deg - leg.from.lat_deg);
  p.lon_deg = wrap_180_deg(leg.from.lon_deg + f * wrap_180_deg(leg.to.lon_deg - leg.from.lon_deg));
  p.ellipsoid_height_m = config_.ellipsoid_height_m;
  const bool stopped = !config_.loop && s_m >= legs_.back().end_m;
  const bool before = t_s < 0.0;
  p.sog_m_s = (stopped || before) ? 0.0F : static_cast<float>(config_.speed_m_s);
  p.cog_deg = static_cast<float>(wrap_360_deg(leg.course_deg + (reverse ? 180.0 : 0.0)));
  return p;
}

model::AttitudeSample NavGenerator::attitude_at(model::UtcNs t) const noexcept {
  const double t_s = model::seconds_between(config_.start_utc_ns, t);
  const model::PositionSample p = position_at(t);
  model::AttitudeSample a;
  a.t_utc_ns = t;
  a.roll_deg = roll_.value(t_s);
  a.pitch_deg = pitch_.value(t_s);
  a.heave_up_m = heave_.value(t_s);
  a.heading_deg = wrap_360_deg(static_cast<double>(p.cog_deg) + yaw_.value(t_s));
  a.roll_rate_deg_s = roll_.rate(t_s);
  a.pitch_rate_deg_s = pitch_.rate(t_s);
  a.yaw_rate_deg_s = yaw_.rate(t_s);
  // An INS: its position with its attitude (written into KMALL #SKM samples).
  a.lat_deg = p.lat_deg;
  a.lon_deg = p.lon_deg;
  a.ellipsoid_height_m = p.ellipsoid_height_m;
  return a;
}

NavStream::NavStream(const NavGenerator& generator, NavStreamConfig config)
    : gen_(generator), config_(std::move(config)), t0_utc_ns_(generator.config().start_utc_ns) {
  const auto period = [](double hz) -> std::int64_t {
    return hz > 0.0 ? static_cast<std::int64_t>(std::llround(1e9 / hz)) : 0;
  };
  position_.period_ns = period(config_.position_rate_hz);
  attitude_.period_ns = config_.attitude == AttitudeFormat::none ? 0 : period(config_.attitude_rate_hz);
  zda_.period_ns = config_.zda ? model::kNsPerSecond : 0;
  // ZDA on whole seconds: its first epoch is the first whole second at or after the start.
  const model::UtcNs r = t0_utc_ns_ % model::kNsPerSecond;
  zda_.k = 0;
  zda_origin_shift_ns_ = r == 0 ? 0 : (r > 0 ? model::kNsPerSecond - r : -r);
  if (config_.talker.size() != 2) config_.talker = "GP";
  chunk_.bytes.reserve(512);
}

const NavChunk& NavStream::next() {
  constexpr model::UtcNs kNever = std::numeric_limits<model::UtcNs>::max();
  const model::UtcNs tz = zda_.period_ns ? zda_.at(t0_utc_ns_ + zda_origin_shift_ns_) : kNever;
  const model::UtcNs tp = position_.period_ns ? position_.at(t0_utc_ns_) : kNever;
  const model::UtcNs ta = attitude_.period_ns ? attitude_.at(t0_utc_ns_) : kNever;
  chunk_.bytes.clear();
  chunk_.binary = false;
  if (tz <= tp && tz <= ta && tz != kNever) {
    chunk_.t_utc_ns = tz;
    format::append_zda(chunk_.bytes, config_.talker, tz);
    ++zda_.k;
  } else if (tp <= ta && tp != kNever) {
    chunk_.t_utc_ns = tp;
    const model::PositionSample p = gen_.position_at(tp);
    if (config_.gga) format::append_gga(chunk_.bytes, config_.talker, p);
    if (config_.rmc) format::append_rmc(chunk_.bytes, config_.talker, p);
    if (config_.vtg)
      format::append_vtg(chunk_.bytes, config_.talker, static_cast<double>(p.cog_deg),
                         static_cast<double>(p.sog_m_s));
    if (config_.hdt) format::append_hdt(chunk_.bytes, config_.talker, gen_.attitude_at(tp).heading_deg);
    ++position_.k;
  } else if (ta != kNever) {
    chunk_.t_utc_ns = ta;
    const model::AttitudeSample a = gen_.attitude_at(ta);
    switch (config_.attitude) {
      case AttitudeFormat::psxn23: format::append_psxn23(chunk_.bytes, a); break;
      case AttitudeFormat::tss1: format::append_tss1(chunk_.bytes, a); break;
      case AttitudeFormat::em3000:
        format::append_em3000(chunk_.bytes, a);
        chunk_.binary = true;
        break;
      case AttitudeFormat::none: break;
    }
    ++attitude_.k;
  } else {
    chunk_.t_utc_ns = t0_utc_ns_;  // everything off: an empty chunk
  }
  return chunk_;
}

}  // namespace mbemu::drivers
