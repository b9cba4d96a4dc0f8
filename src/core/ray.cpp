#include "src/core/ray.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <limits>

#include "src/core/layer_math.hpp"

namespace mbemu::core {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

bool Ray::init(const SvpLayers& svp, const Eigen::Vector3d& p0_ned,
               const Eigen::Vector3d& dir_ned) noexcept {
  svp_ = nullptr;
  if (!p0_ned.allFinite() || !dir_ned.allFinite() || !(dir_ned.z() > 0.0)) return false;
  double dx = dir_ned.x();
  double dy = dir_ned.y();
  double dz = dir_ned.z();
  // Directions of ordinary length as they are; others scaled by their largest component first,
  // so that the squares neither overflow nor underflow (std::hypot is slow).
  const double norm2 = dx * dx + dy * dy + dz * dz;
  if (!(norm2 > 1e-200 && norm2 < 1e200)) {
    const double scale = std::max({std::fabs(dx), std::fabs(dy), dz});
    dx /= scale;
    dy /= scale;
    dz /= scale;
  }
  const double hxy2 = dx * dx + dy * dy;
  const double hxy = std::sqrt(hxy2);
  const double inv_norm = 1.0 / std::sqrt(hxy2 + dz * dz);
  if (hxy > 0.0) {
    const double inv_hxy = 1.0 / hxy;
    cos_az_ = dx * inv_hxy;
    sin_az_ = dy * inv_hxy;
  } else {
    cos_az_ = 1.0;
    sin_az_ = 0.0;
  }
  return start(svp, p0_ned, hxy * inv_norm, dz * inv_norm);
}

bool Ray::init_angle(const SvpLayers& svp, const Eigen::Vector3d& p0_ned, double theta0_rad,
                     double azimuth_rad) noexcept {
  svp_ = nullptr;
  if (!p0_ned.allFinite() || !std::isfinite(azimuth_rad)) return false;
  if (!(theta0_rad >= 0.0) || !(theta0_rad < std::acos(0.0))) return false;
  cos_az_ = std::cos(azimuth_rad);
  sin_az_ = std::sin(azimuth_rad);
  return start(svp, p0_ned, std::sin(theta0_rad), std::cos(theta0_rad));
}

bool Ray::start(const SvpLayers& svp, const Eigen::Vector3d& p0_ned, double sin0,
                double cos0) noexcept {
  const auto depth = svp.depth_m();
  const auto speed = svp.speed_m_s();
  const auto grad = svp.gradient_per_s();
  const std::size_t n = depth.size();
  if (n < 2 || !(cos0 > 0.0)) return false;

  p0_ned_ = p0_ned;
  const double z0 = p0_ned.z();
  const double c0 = svp.speed_at(z0);
  p_ = sin0 / c0;

  // Start node; the segment below it is the layer holding z0, or constant speed outside the
  // profile.
  next_point_ = svp.points_above(z0);
  const double g0 = (next_point_ == 0 || next_point_ == n) ? 0.0 : grad[next_point_ - 1];
  if (nodes_.capacity() < n + 2) nodes_.reserve(n + 2);  // the only allocation, amortised
  nodes_.clear();
  nodes_.push_back(Node{z0, c0, cos0, 0.0, 0.0, 0.0, g0});
  first_point_ = next_point_;
  hint_ = 0;
  skipped_ = 0;
  complete_ = (next_point_ == n);

  // Turning depth: the first profile point below the start where p c >= 1 ends the segment in
  // which the ray becomes horizontal (speed is linear there, so p c(z) = 1 has one root).
  turning_depth_m_ = kInf;
  double z_top = z0;
  double c_top = c0;
  const bool may_turn = next_point_ < n && p_ * svp.max_speed_from(next_point_) >= 1.0;
  for (std::size_t j = may_turn ? next_point_ : n; j < n; ++j) {
    if (p_ * speed[j] >= 1.0) {
      // Speed grows in this segment (p c_top < 1 <= p c_bottom); g <= 0 only by rounding for a
      // ray launched horizontally, which then turns at once.
      const double g = j > 0 ? grad[j - 1] : 0.0;
      turning_depth_m_ =
          g > 0.0 ? std::clamp(z_top + (1.0 / p_ - c_top) / g, z_top, depth[j]) : z_top;
      break;
    }
    z_top = depth[j];
    c_top = speed[j];
  }
  svp_ = &svp;
  return true;
}

bool Ray::extend() const noexcept {
  if (complete_) return false;
  const auto depth = svp_->depth_m();
  const auto speed = svp_->speed_m_s();
  const auto grad = svp_->gradient_per_s();
  const Node a = nodes_.back();
  const std::size_t j = next_point_;
  Node b{};
  if (turning_depth_m_ <= depth[j]) {
    // The ray becomes horizontal inside this segment: the table ends at the turning point.
    b.z_m = turning_depth_m_;
    b.c_m_s = 1.0 / p_;
    b.cos = 0.0;
    b.g_per_s = 0.0;
    complete_ = true;
  } else {
    b.z_m = depth[j];
    b.c_m_s = speed[j];
    // From the start, not from the previous boundary: exact (c_k - c0 has no rounding error,
    // Sterbenz), and it keeps the boundaries independent so consecutive steps overlap in the CPU.
    const Node& s0 = nodes_.front();
    const double cos2 =
        s0.cos * s0.cos - p_ * p_ * (b.c_m_s - s0.c_m_s) * (b.c_m_s + s0.c_m_s);
    b.cos = cos2 > 0.0 ? std::sqrt(cos2) : 0.0;
    b.g_per_s = (j + 1 < depth.size()) ? grad[j] : 0.0;
    next_point_ = j + 1;
    complete_ = (next_point_ == depth.size());
  }
  const double dz = b.z_m - a.z_m;
  const layer::Step st = layer::step(p_, a.g_per_s, dz, a.c_m_s, b.c_m_s, a.cos, b.cos);
  b.h_m = a.h_m + st.dh_m;
  b.t_s = a.t_s + st.dt_s;
  b.s_m = a.s_m + st.ds_m;
  nodes_.push_back(b);
  return true;
}

void Ray::extend_run(std::size_t count) const noexcept {
  constexpr std::size_t kRun = 16;
  const auto depth = svp_->depth_m();
  const auto speed = svp_->speed_m_s();
  const auto grad = svp_->gradient_per_s();
  const std::size_t n = depth.size();
  const std::size_t j = next_point_;
  // Boundaries j .. j + m - 1, all above the turning depth; the turning node is scalar.
  std::size_t m = std::min({count, kRun, n - j});
  while (m > 0 && depth[j + m - 1] >= turning_depth_m_) --m;
  if (m == 0) {
    extend();
    return;
  }
  const Node& s0 = nodes_.front();
  const Node& a = nodes_.back();
  const double cos0_sq = s0.cos * s0.cos;
  const double c0 = s0.c_m_s;
  const double p2 = p_ * p_;
  std::array<double, kRun + 1> z;
  std::array<double, kRun + 1> c;
  std::array<double, kRun + 1> cos;
  std::array<double, kRun + 1> g;
  z[0] = a.z_m;
  c[0] = a.c_m_s;
  cos[0] = a.cos;
  g[0] = a.g_per_s;
  for (std::size_t i = 1; i <= m; ++i) {
    const std::size_t q = j + i - 1;
    z[i] = depth[q];
    c[i] = speed[q];
    g[i] = q + 1 < n ? grad[q] : 0.0;
  }
  // Cosines from the start (exact differences c - c0), independent of each other.
  for (std::size_t i = 1; i <= m; ++i) {
    cos[i] = std::sqrt(std::max(0.0, cos0_sq - p2 * (c[i] - c0) * (c[i] + c0)));
  }
  std::array<double, kRun> dh;
  std::array<double, kRun> dt;
  std::array<double, kRun> ds;
  std::array<double, kRun> range;
  layer::steps(m, p_, z.data(), c.data(), cos.data(), g.data(), dh.data(), dt.data(), ds.data(),
               range.data());
  double h = a.h_m;
  double t = a.t_s;
  double s = a.s_m;
  for (std::size_t i = 0; i < m; ++i) {
    h += dh[i];
    t += dt[i];
    s += ds[i];
    nodes_.push_back(Node{z[i + 1], c[i + 1], cos[i + 1], h, t, s, g[i + 1]});
  }
  next_point_ = j + m;
  complete_ = (next_point_ == n);
}

void Ray::cover_depth(double depth_m) const noexcept {
  if (complete_ || nodes_.back().z_m >= depth_m) return;
  // All boundaries above depth_m and the first one at or below it.
  const auto depth = svp_->depth_m();
  const auto below = static_cast<std::size_t>(
      std::lower_bound(depth.begin() + static_cast<std::ptrdiff_t>(next_point_), depth.end(),
                       depth_m) -
      depth.begin());
  while (!complete_ && nodes_.back().z_m < depth_m) {
    extend_run(below >= next_point_ ? below + 1 - next_point_ : 1);
  }
}

void Ray::unskip(double depth_m) const noexcept {
  nodes_.resize(1);  // within the capacity reserved by start(): no reallocation
  next_point_ = first_point_;
  complete_ = next_point_ == svp_->depth_m().size();
  skipped_ = 0;
  hint_ = 0;
  cover_depth(depth_m);
}

void Ray::point_in_segment(const Node& n, double depth_m, double cos2,
                           RayPoint& out) const noexcept {
  const double dz = depth_m - n.z_m;
  const double c2 = n.c_m_s + n.g_per_s * dz;
  const layer::Step st = layer::step(p_, n.g_per_s, dz, n.c_m_s, c2, n.cos, cos2);
  out.depth_m = depth_m;
  out.h_m = n.h_m + st.dh_m;
  out.t_s = n.t_s + st.dt_s;
  out.path_m = n.s_m + st.ds_m;
  out.theta = {p_ * c2, cos2};
}

bool Ray::at_depth(double depth_m, RayPoint& out) const noexcept {
  if (svp_ == nullptr || !(depth_m >= nodes_.front().z_m) || depth_m > turning_depth_m_ ||
      !std::isfinite(depth_m)) {
    return false;
  }
  cover_depth(depth_m);
  const Node& n = nodes_[segment_of_depth(depth_m)];
  const double dz = depth_m - n.z_m;
  const double c2 = n.c_m_s + n.g_per_s * dz;
  point_in_segment(n, depth_m, layer::cos_theta_from(p_, n.g_per_s, dz, n.c_m_s, c2, n.cos), out);
  return true;
}

bool Ray::at_path_length(double path_m, RayPoint& out) const noexcept {
  if (svp_ == nullptr || !(path_m >= 0.0) || !std::isfinite(path_m)) return false;
  while (!complete_ && nodes_.back().s_m < path_m) extend_run(4);
  if (path_m > nodes_.back().s_m && std::isfinite(turning_depth_m_)) return false;
  if (skipped_ > 0 && path_m > 0.0 && path_m < nodes_[1].s_m) unskip(nodes_.back().z_m);
  const auto it = std::upper_bound(nodes_.begin(), nodes_.end(), path_m,
                                   [](double s, const Node& n) { return s < n.s_m; });
  const Node& n = *(it == nodes_.begin() ? it : it - 1);
  // Advance along the arc: theta grows at the constant rate p g per metre of path.
  const double ds = path_m - n.s_m;
  const double sin1 = p_ * n.c_m_s;
  const double d = p_ * n.g_per_s * ds;
  double sin_over = 1.0;
  double omc_over = 0.0;
  layer::arc_factors(d, sin_over, omc_over);
  const double dz = ds * (n.cos * sin_over - sin1 * omc_over);
  const double dh = ds * (sin1 * sin_over + n.cos * omc_over);
  const double cos2 = std::max(0.0, n.cos * (1.0 - d * omc_over) - sin1 * d * sin_over);
  const double c2 = n.c_m_s + n.g_per_s * dz;
  out.depth_m = n.z_m + dz;
  out.h_m = n.h_m + dh;
  out.t_s = n.t_s + layer::dt_s(n.g_per_s, dz, n.c_m_s, c2, n.cos, cos2);
  out.path_m = path_m;
  // The angle turned by d from the node's: sin and cos by the same rotation as cos2.
  out.theta = {std::min(1.0, sin1 * (1.0 - d * omc_over) + n.cos * d * sin_over), cos2};
  return true;
}

bool Ray::at_time(double t_s, RayPoint& out) const noexcept {
  if (svp_ == nullptr || !(t_s >= 0.0) || !std::isfinite(t_s)) return false;
  while (!complete_ && nodes_.back().t_s < t_s) extend_run(16);
  if (t_s > nodes_.back().t_s && std::isfinite(turning_depth_m_)) return false;
  if (skipped_ > 0 && t_s > 0.0 && t_s < nodes_[1].t_s) unskip(nodes_.back().z_m);
  const auto it = std::upper_bound(nodes_.begin(), nodes_.end(), t_s,
                                   [](double t, const Node& n) { return t < n.t_s; });
  const Node& n = *(it == nodes_.begin() ? it : it - 1);
  // Closed form in the last layer: tan(theta/2) grows as exp(g t).
  double cos2 = 0.0;
  const double dz = layer::dz_after_time(p_, n.g_per_s, t_s - n.t_s, n.c_m_s, n.cos, cos2);
  cos2 = std::max(0.0, cos2);
  const double c2 = n.c_m_s + n.g_per_s * dz;
  out.depth_m = n.z_m + dz;
  out.h_m = n.h_m + layer::dh_m(p_, dz, n.c_m_s, c2, n.cos, cos2);
  out.t_s = t_s;
  out.path_m = n.s_m + layer::ds_m(p_, n.g_per_s, dz, n.c_m_s, c2, n.cos, cos2);
  out.theta = {p_ * c2, cos2};
  return true;
}

Eigen::Vector3d Ray::position(const RayPoint& pt) const noexcept {
  return {p0_ned_.x() + pt.h_m * cos_az_, p0_ned_.y() + pt.h_m * sin_az_, pt.depth_m};
}

bool point_at_time(const SvpLayers& svp, double z0_m, double theta0_rad, double t_oneway_s,
                   RayPoint& out) noexcept {
  // One ray per thread, reused: its table allocates only while its capacity grows.
  thread_local Ray ray;
  if (!ray.init_angle(svp, Eigen::Vector3d(0.0, 0.0, z0_m), theta0_rad, 0.0)) return false;
  return ray.at_time(t_oneway_s, out);
}

}  // namespace mbemu::core
