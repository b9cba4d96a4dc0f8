#pragma once
// sim::NavBuffer: the vessel's recent motion, time-indexed, for the sonar to query at any time
// (transmit, each beam's receive). It keeps the last `capacity` position fixes and attitude
// samples (ring buffers preallocated at construction: pushing and querying never allocate) and
// interpolates linearly between them: latitude/longitude (longitude across the antimeridian),
// heading across 0/360, roll, pitch, heave. Past the newest sample it extrapolates with the rate
// of the last two samples for at most `max_extrapolation_s`; before the oldest it does not
// extrapolate. Queries report the staleness age (query time minus the newest sample time).
// Times: model::UtcNs. Angles degrees (model::AttitudeSample conventions), heave metres up.
// Thread safety: push and queries lock an internal mutex, so the daemon's I/O thread may push
// while a worker thread queries.

#include <cstddef>
#include <mutex>
#include <vector>

#include "src/model/nav.hpp"
#include "src/model/time.hpp"

namespace mbemu::sim {

enum class NavStatus : std::uint8_t {
  ok = 0,         ///< interpolated between two samples (or exactly at one)
  extrapolated,   ///< past the newest sample, within max_extrapolation_s
  too_old,        ///< before the oldest sample held
  too_new,        ///< past the newest sample by more than max_extrapolation_s
  empty,          ///< no sample yet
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
    return status == NavStatus::ok || status == NavStatus::extrapolated;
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
    return status == NavStatus::ok || status == NavStatus::extrapolated;
  }
};

class NavBuffer {
 public:
  /// capacity >= 2 samples per ring; max_extrapolation_s >= 0.
  explicit NavBuffer(std::size_t capacity = 4096, double max_extrapolation_s = 1.0);

  /// Appends a fix. Samples must come in time order: one not newer than the newest is dropped
  /// (returns false). A full ring overwrites its oldest sample.
  bool push(const model::PositionSample& fix);
  bool push(const model::AttitudeSample& att);
  void clear();

  [[nodiscard]] NavPosition position_at(model::UtcNs t_utc_ns) const;
  [[nodiscard]] NavAttitude attitude_at(model::UtcNs t_utc_ns) const;
  [[nodiscard]] std::size_t position_count() const;
  [[nodiscard]] std::size_t attitude_count() const;
  /// Time of the newest sample held (0 when empty).
  [[nodiscard]] model::UtcNs position_newest_utc_ns() const;
  [[nodiscard]] model::UtcNs attitude_newest_utc_ns() const;
  [[nodiscard]] double max_extrapolation_s() const noexcept { return max_extrapolation_s_; }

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
    void push(const S& s);
  };
  /// Finds the samples around t: index k with at(k).t <= t < at(k+1).t; fills status.
  template <typename S>
  static bool bracket(const Ring<S>& r, model::UtcNs t, double max_extra_s, std::size_t& k0,
                      std::size_t& k1, NavStatus& status);

  mutable std::mutex mutex_;
  Ring<Pos> pos_;
  Ring<Att> att_;
  double max_extrapolation_s_ = 1.0;
};

}  // namespace mbemu::sim
