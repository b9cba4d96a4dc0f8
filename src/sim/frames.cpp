#include "src/sim/frames.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace mbemu::sim {

Eigen::Matrix3d body_to_ned(double roll_rad, double pitch_rad, double heading_rad) noexcept {
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  Eigen::Matrix3d c;
  // Rz(heading) * Ry(pitch) * Rx(roll), written out.
  c << ch * cp, ch * sp * sr - sh * cr, ch * sp * cr + sh * sr,
       sh * cp, sh * sp * sr + ch * cr, sh * sp * cr - ch * sr,
       -sp, cp * sr, cp * cr;
  return c;
}

Eigen::Matrix3d array_to_body(const model::Offsets& mounting) noexcept {
  return body_to_ned(deg2rad(mounting.roll_deg), deg2rad(mounting.pitch_deg),
                     deg2rad(mounting.heading_deg));
}

Eigen::Vector3d ned_to_surface(const Eigen::Vector3d& v_ned, double heading_rad) noexcept {
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  return {ch * v_ned.x() + sh * v_ned.y(), -sh * v_ned.x() + ch * v_ned.y(), v_ned.z()};
}

Eigen::Vector3d surface_to_ned(const Eigen::Vector3d& v_s, double heading_rad) noexcept {
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  return {ch * v_s.x() - sh * v_s.y(), sh * v_s.x() + ch * v_s.y(), v_s.z()};
}

Eigen::Vector3d steered_direction(double along_rad, double across_rad) noexcept {
  const double sa = std::sin(along_rad);
  const double sc = std::sin(across_rad);
  const double z2 = 1.0 - sa * sa - sc * sc;
  return {sa, sc, z2 > 0.0 ? std::sqrt(z2) : 0.0};
}

PlaneCone::PlaneCone(const Eigen::Vector3d& along_axis, const Eigen::Vector3d& across_axis) noexcept
    : a_(along_axis), b_(across_axis), ab_(along_axis.dot(across_axis)) {
  const double det = 1.0 - ab_ * ab_;
  if (!(det > 1e-12)) return;  // parallel: no direction (inv_det_ stays 0)
  inv_det_ = 1.0 / det;
  n_ = along_axis.cross(across_axis) / std::sqrt(det);
}

bool PlaneCone::direction(double sin_along, double sin_across, Eigen::Vector3d& u) const noexcept {
  // u = x a + y b + w n: two linear equations give x and y, the unit length gives w, the
  // downward choice its sign.
  if (inv_det_ == 0.0) return false;
  const double x = (sin_along - ab_ * sin_across) * inv_det_;
  const double y = (sin_across - ab_ * sin_along) * inv_det_;
  const Eigen::Vector3d in_plane = x * a_ + y * b_;
  const double w2 = 1.0 - in_plane.squaredNorm();
  if (!(w2 >= 0.0)) return false;
  double w = std::sqrt(w2);
  // Of the two solutions pick the one pointing down; the other is its mirror through the plane
  // spanned by the axes.
  if (n_.z() < 0.0) w = -w;
  u = in_plane + w * n_;
  return u.z() > 0.0;
}

}  // namespace mbemu::sim
