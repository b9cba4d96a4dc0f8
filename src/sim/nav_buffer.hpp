#pragma once
// sim::NavBuffer: the vessel's recent motion, time-indexed, for the sonar to query at any time
// (transmit, each beam's receive). It keeps the last `capacity` position fixes and attitude
// samples (ring buffers preallocated at construction: pushing and querying never allocate) and
// interpolates linearly between them: latitude/longitude (longitude across the antimeridian),
// heading across 0/360, roll, pitch, heave. Past the newest sample it extrapolates for at most
// NavLimits::max_extrapolation_s() with the rate over a baseline of at least
// NavLimits::min_rate_baseline_s (the newest sample and the newest one that much older: a rate
// from two samples a few ms apart is noise); with no sample that old it holds the newest values.
// Attitude is extrapolated at most one baseline past the newest sample, then held (clamped).
// Within the prediction horizon (NavLimits::predicts: stale_after_s past the newest sample) an
// extrapolated answer is `predicted`, as a processing unit predicts over its input interval, and
// is not degraded; beyond it, `extrapolated`. Before the oldest it does not extrapolate; with
// fewer than two samples it answers nothing. Queries report the staleness age (query time minus
// the newest sample time).
// Usable navigation (one rule, for the daemon's scheduler and the sonar): nav_usability() below.
// A full ring overwrites its oldest sample only when that sample is older than
// NavLimits::retain_s before the newest; otherwise (a flood) the newest sample is replaced, so
// the samples pings in flight still need stay (counted: replaced_newest()).
// Times: model::UtcNs. Angles degrees (model::AttitudeSample conventions), heave metres up.
// Thread safety: push and queries lock an internal mutex, so the daemon's I/O thread may push
// while a worker thread queries.

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "src/model/nav.hpp"
#include "src/model/time.hpp"

namespace mbemu::sim {

enum class NavStatus : std::uint8_t {
  ok = 0,         ///< interpolated between two samples (or exactly at one)
  predicted,      ///< past the newest sample, within the prediction horizon: not degraded
  extrapolated,   ///< past the prediction horizon, within max_extrapolation_s: degraded
  too_old,        ///< before the oldest sample held
  too_new,        ///< past the newest sample by more than max_extrapolation_s
  empty,          ///< fewer than two samples yet
};

/// The limits of usable navigation, from config `navigation.stale_after_s`.
struct NavLimits {
  /// Navigation older than this (s) at a ping is stale (0.01 .. 3600).
  double stale_after_s = 0.5;
  /// Samples younger than this (s) before the newest are never overwritten by a full ring:
  /// pings in flight look back at most their latency plus the queue of jobs.
  double retain_s = 10.0;
  /// How far past the newest sample (s) the buffer extrapolates: twice stale_after_s, so a
  /// stale ping (on_stale: flag) and each beam's receive time up to it still have motion.
  [[nodiscard]] double max_extrapolation_s() const noexcept { return 2.0 * stale_after_s; }
  /// The prediction horizon: navigation age_s (s past the newest sample; negative inside) up to
  /// stale_after_s is predicted, as a processing unit does over its input interval, not degraded.
  [[nodiscard]] bool predicts(double age_s) const noexcept { return age_s <= stale_after_s; }
  /// The shortest baseline (s) a rate for extrapolation is estimated over.
  static constexpr double min_rate_baseline_s = 0.05;
};

/// What navigation a ping has at its time.
enum class NavUsability : std::uint8_t {
  usable = 0,  ///< position and attitude, neither older than stale_after_s
  stale,       ///< both extrapolable, but one is older than stale_after_s
  none,        ///< no position or no attitude (empty, before the oldest, past extrapolation)
};

/// Position of the reference point at a time.
struct NavPosition {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double ellipsoid_height_m = 0.0;
  double sog_m_s = 0.0;    ///< speed over ground from the samples (m/s)
  double cog_deg = 0.0;    ///< course over ground (degrees true)
  double age_s = 0.0;      ///< query time minus the newest sample's time (negative inside)
  NavStatus status = NavStatus::empty;
  [[nodiscard]] bool usable() const noexcept {
    return status == NavStatus::ok || status == NavStatus::predicted ||
           status == NavStatus::extrapolated;
  }
  /// Interpolated or predicted: what a ping reports as valid (status 0).
  [[nodiscard]] bool within_horizon() const noexcept {
    return status == NavStatus::ok || status == NavStatus::predicted;
  }
};

/// Attitude at a time (conventions of model::AttitudeSample).
struct NavAttitude {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double heading_deg = 0.0;  ///< 0..360
  double heave_up_m = 0.0;
  double age_s = 0.0;
  NavStatus status = NavStatus::empty;
  [[nodiscard]] bool usable() const noexcept {
    return status == NavStatus::ok || status == NavStatus::predicted ||
           status == NavStatus::extrapolated;
  }
  /// Interpolated or predicted: what a ping reports as valid (status 0).
  [[nodiscard]] bool within_horizon() const noexcept {
    return status == NavStatus::ok || status == NavStatus::predicted;
  }
};

/// The navigation a ping has: usability and age (s; the older of position and attitude, 0 when
/// the newest samples are after the ping, -1 when there is none).
struct NavCheck {
  NavUsability usability = NavUsability::none;
  double age_s = -1.0;
};

/// The one rule of usable navigation: position and attitude queried at the same time.
[[nodiscard]] NavCheck nav_usability(const NavPosition& position, const NavAttitude& attitude,
                                     const NavLimits& limits) noexcept;

class NavBuffer {
 public:
  /// capacity >= 2 samples per ring; limits.stale_after_s >= 0.
  explicit NavBuffer(std::size_t capacity = 4096, NavLimits limits = {});
  /// Limits of this stale_after_s (s), retain_s the default.
  NavBuffer(std::size_t capacity, double stale_after_s)
      : NavBuffer(capacity, NavLimits{stale_after_s}) {}

  /// Appends a fix. Samples must come in time order: one not newer than the newest is dropped
  /// (returns false). A full ring overwrites its oldest sample, or, when that one is younger
  /// than retain_s before the newest, replaces the newest.
  bool push(const model::PositionSample& fix);
  bool push(const model::AttitudeSample& att);
  void clear();

  /// nav_usability() of the position and attitude at t.
  [[nodiscard]] NavCheck check(model::UtcNs t_utc_ns) const;
  /// New limits (a configuration reload); thread safe like push.
  void set_limits(const NavLimits& limits);
  [[nodiscard]] NavLimits limits() const;
  /// Samples that replaced the newest because the ring was full of needed ones (a flood).
  [[nodiscard]] std::uint64_t replaced_newest() const;

  [[nodiscard]] NavPosition position_at(model::UtcNs t_utc_ns) const;
  [[nodiscard]] NavAttitude attitude_at(model::UtcNs t_utc_ns) const;
  [[nodiscard]] std::size_t position_count() const;
  [[nodiscard]] std::size_t attitude_count() const;
  /// Time of the newest sample held (0 when empty).
  [[nodiscard]] model::UtcNs position_newest_utc_ns() const;
  [[nodiscard]] model::UtcNs attitude_newest_utc_ns() const;
  [[nodiscard]] double max_extrapolation_s() const;

 private:
  struct Pos {
    model::UtcNs t = 0;
    double lat = 0, lon = 0, h = 0, sog = 0, cog = 0;
  };
  struct Att {
    model::UtcNs t = 0;
    double roll = 0, pitch = 0, heading = 0, heave = 0;
  };
  template <typename S>
  struct Ring {
    std::vector<S> data;
    std::size_t head = 0;   // index of the oldest
    std::size_t count = 0;
    [[nodiscard]] const S& at(std::size_t k) const { return data[(head + k) % data.size()]; }
    /// Appends s; a full ring drops its oldest unless that is within retain_ns of s (then s
    /// replaces the newest; returns false).
    bool push(const S& s, std::int64_t retain_ns);
  };
  /// Finds the samples around t: index k with at(k).t <= t < at(k+1).t; past the newest, the
  /// newest and the baseline sample (min_rate_baseline_s older; k0 == k1 without one); fills
  /// status.
  template <typename S>
  static bool bracket(const Ring<S>& r, model::UtcNs t, const NavLimits& limits, std::size_t& k0,
                      std::size_t& k1, NavStatus& status);
  /// Index of the newest sample at or before t (at(0).t <= t).
  template <typename S>
  static std::size_t at_or_before(const Ring<S>& r, model::UtcNs t);
  [[nodiscard]] NavPosition position_locked(model::UtcNs t_utc_ns) const;
  [[nodiscard]] NavAttitude attitude_locked(model::UtcNs t_utc_ns) const;

  mutable std::mutex mutex_;
  Ring<Pos> pos_;
  Ring<Att> att_;
  NavLimits limits_;
  std::uint64_t replaced_newest_ = 0;
};

}  // namespace mbemu::sim
