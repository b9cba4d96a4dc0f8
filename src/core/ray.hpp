#pragma once
// One sound ray through layered constant-gradient water (hasrm.md, "Sound velocity profile and
// one ray"). Snell's parameter p = sin(theta)/c is constant; the azimuth is constant. Per ray, the
// cumulative horizontal distance, travel time and path length at each layer boundary below the
// start are tabulated once (init); any depth is then a lookup plus one closed form.
// Frame: north-east-down, metres; theta from the vertical (rad); times one-way (s).
// A Ray is not thread safe; make one per thread (init reuses its storage: no allocation once
// its capacity covers the profile).

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "src/core/svp_layers.hpp"

namespace mbemu::core {

/// A point of a ray, relative to its start.
struct RayPoint {
  double depth_m = 0.0;   ///< absolute depth (m, down)
  double h_m = 0.0;       ///< horizontal distance from the start along the azimuth (m)
  double t_s = 0.0;       ///< one-way travel time from the start (s)
  double path_m = 0.0;    ///< arc length from the start (m)
  double theta_rad = 0.0; ///< angle from the vertical at this point
};

class Ray {
 public:
  /// Prepares the ray from p0_ned with direction dir_ned (normalised here; dir z must be > 0).
  /// Returns false (and leaves the ray unusable) for a non-downward or non-finite direction.
  bool init(const SvpLayers& svp, const Eigen::Vector3d& p0_ned,
            const Eigen::Vector3d& dir_ned) noexcept;

  /// The point where the ray reaches depth_m (>= start depth). False where the ray turns above
  /// that depth (see turning_depth_m) — no NaN is ever returned as a point.
  [[nodiscard]] bool at_depth(double depth_m, RayPoint& out) const noexcept;
  /// The point at arc length path_m from the start (fixed-step and distance-aided marching).
  /// False where the ray would have turned before that path length.
  [[nodiscard]] bool at_path_length(double path_m, RayPoint& out) const noexcept;
  /// North-east-down position of a point of this ray.
  [[nodiscard]] Eigen::Vector3d position(const RayPoint& pt) const noexcept;
  /// The depth at which the ray becomes horizontal (p * c(z) = 1); +infinity when it never does.
  [[nodiscard]] double turning_depth_m() const noexcept { return turning_depth_m_; }

  [[nodiscard]] double snell_p_s_per_m() const noexcept { return p_; }
  [[nodiscard]] double cos_azimuth() const noexcept { return cos_az_; }
  [[nodiscard]] double sin_azimuth() const noexcept { return sin_az_; }
  [[nodiscard]] const Eigen::Vector3d& origin_ned() const noexcept { return p0_ned_; }

 private:
  const SvpLayers* svp_ = nullptr;
  Eigen::Vector3d p0_ned_ = Eigen::Vector3d::Zero();
  double p_ = 0.0;
  double cos_az_ = 1.0;
  double sin_az_ = 0.0;
  double turning_depth_m_ = 0.0;
  std::size_t first_layer_ = 0;
  // Cumulative values at each boundary below the start (index 0 = the start point).
  std::vector<RayPoint> boundary_;
};

/// What a sonar computes: the point reached after a one-way travel time t_oneway_s along a ray
/// launched at theta0_rad from the vertical at depth z0_m. h_m is the horizontal distance.
/// False where the ray turns before that time.
[[nodiscard]] bool point_at_time(const SvpLayers& svp, double z0_m, double theta0_rad,
                                 double t_oneway_s, RayPoint& out) noexcept;

}  // namespace mbemu::core
