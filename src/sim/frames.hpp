#pragma once
// Frames of the sonar simulation (architecture.md, "Frames and conventions"; paper eq. 1).
//   n: navigation frame, local north-east-down (x north, y east, z down), metres; its x/y are
//      the terrain grid frame, its z is depth below the water surface.
//   b: body frame of the vessel, forward-right-down, origin at the vessel reference point.
//   a: an array frame (tx or rx transducer): the body frame rotated by the array's mounting
//      angles (model::Offsets roll/pitch/heading).
//   s: surface frame (SCS as the vendors report soundings): forward and starboard horizontal
//      along the heading, z down; origin at the reference point.
// C_b^n = Rz(heading) * Ry(pitch) * Rx(roll) (Z-Y-X): roll positive starboard down, pitch
// positive bow up, heading clockwise from north. All functions are pure and thread safe.

#include <Eigen/Core>

#include "src/model/geodesy.hpp"
#include "src/model/installation.hpp"

namespace mbemu::sim {

inline constexpr double kPi = 3.14159265358979323846;
[[nodiscard]] constexpr double deg2rad(double deg) noexcept { return deg * (kPi / 180.0); }
[[nodiscard]] constexpr double rad2deg(double rad) noexcept { return rad * (180.0 / kPi); }
using model::wrap_180_deg;
using model::wrap_360_deg;

/// C_b^n: rotates body (forward-right-down) vectors into north-east-down (radians, Z-Y-X).
[[nodiscard]] Eigen::Matrix3d body_to_ned(double roll_rad, double pitch_rad,
                                          double heading_rad) noexcept;
/// The rotation of an array frame into the body frame from its mounting angles (degrees).
[[nodiscard]] Eigen::Matrix3d array_to_body(const model::Offsets& mounting) noexcept;
/// A lever arm (forward, starboard, down re the reference point, metres) as a body vector.
[[nodiscard]] inline Eigen::Vector3d lever_arm_b(const model::Offsets& o) noexcept {
  return {o.x_m, o.y_m, o.z_m};
}
/// NED vector to the surface frame (forward, starboard, down) of a vessel with this heading.
[[nodiscard]] Eigen::Vector3d ned_to_surface(const Eigen::Vector3d& v_ned,
                                             double heading_rad) noexcept;
/// Surface-frame vector to NED for a vessel with this heading.
[[nodiscard]] Eigen::Vector3d surface_to_ned(const Eigen::Vector3d& v_s,
                                             double heading_rad) noexcept;

/// The unit direction of a beam steered `across_rad` to starboard (cone angle re the array's
/// across axis) and `along_rad` forward (plane tilt re the array's along axis), in that array's
/// frame: (sin along, sin across, +sqrt(1 - sin^2 along - sin^2 across)). Exact for the
/// intersection of a transmit plane and a receive cone of orthogonal arrays.
[[nodiscard]] Eigen::Vector3d steered_direction(double along_rad, double across_rad) noexcept;

/// The directions where a transmit plane (normal along_axis) meets receive cones (axis
/// across_axis), for unit axes that are not parallel. Built once per beam (the axes' products),
/// then solved per ray.
class PlaneCone {
 public:
  PlaneCone(const Eigen::Vector3d& along_axis, const Eigen::Vector3d& across_axis) noexcept;
  /// The unit vector u (z > 0) with u . along_axis = sin_along and u . across_axis = sin_across.
  /// False when no downward solution exists (or the axes are parallel).
  [[nodiscard]] bool direction(double sin_along, double sin_across, Eigen::Vector3d& u) const noexcept;

 private:
  Eigen::Vector3d a_, b_;
  Eigen::Vector3d n_ = Eigen::Vector3d::Zero();  ///< unit normal of the axes' plane
  double ab_ = 0.0;       ///< a . b
  double inv_det_ = 0.0;  ///< 1 / (1 - (a . b)^2); 0 for parallel axes
};

}  // namespace mbemu::sim
