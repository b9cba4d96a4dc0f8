#include "tests/core/reference_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbemu::test {

using core::Hit;
using core::HitStatus;

double reference_depth(const core::HeightField& field, double x_m, double y_m,
                       HitStatus& status) {
  const double u = (x_m - field.x0_m()) / field.cell_m();
  const double v = (y_m - field.y0_m()) / field.cell_m();
  const auto last_i = static_cast<double>(field.rows() - 1);
  const auto last_j = static_cast<double>(field.cols() - 1);
  if (!(u >= 0.0 && v >= 0.0 && u <= last_i && v <= last_j)) {
    status = HitStatus::out_of_grid;
    return 0.0;
  }
  const double iu = std::min(std::floor(u), last_i - 1.0);
  const double jv = std::min(std::floor(v), last_j - 1.0);
  const auto i = static_cast<std::size_t>(iu);
  const auto j = static_cast<std::size_t>(jv);
  const double a = field.node(i, j);
  const double b = field.node(i + 1, j);
  const double c = field.node(i, j + 1);
  const double d = field.node(i + 1, j + 1);
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d)) {
    status = HitStatus::hole;
    return 0.0;
  }
  const double fu = u - iu;
  const double fv = v - jv;
  status = HitStatus::hit;
  return a + (b - a) * fu + (c - a) * fv + (a - b - c + d) * fu * fv;
}

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

/// The shallowest valid node of the grid, by a plain scan; -infinity when none is valid.
double shallowest_valid_node(const core::HeightField& field) {
  double top = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < field.rows(); ++i) {
    for (std::size_t j = 0; j < field.cols(); ++j) {
      const double z = field.node(i, j);
      if (z == z && z < top) top = z;
    }
  }
  return std::isinf(top) ? -std::numeric_limits<double>::infinity() : top;
}

/// Sound speed by linear interpolation of the profile points, constant outside.
double speed_of(const core::SvpLayers& svp, double z) {
  const auto d = svp.depth_m();
  const auto c = svp.speed_m_s();
  if (z <= d.front()) return c.front();
  if (z >= d.back()) return c.back();
  std::size_t k = 0;
  while (d[k + 1] <= z) ++k;
  return c[k] + (c[k + 1] - c[k]) * (z - d[k]) / (d[k + 1] - d[k]);
}

double sinc(double x) {
  return std::fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

/// One segment of constant gradient, entered at (h_e, z_e) with angle theta_e.
struct Arc {
  double z_e, h_e, theta_e, c_e, g, k;  // k = curvature p g (1/m), 0 for a straight segment
  [[nodiscard]] double z(double s) const {
    const double half = 0.5 * k * s;
    return z_e + s * std::cos(theta_e + half) * sinc(half);
  }
  [[nodiscard]] double h(double s) const {
    const double half = 0.5 * k * s;
    return h_e + s * std::sin(theta_e + half) * sinc(half);
  }
  [[nodiscard]] double slowness(double s) const { return 1.0 / (c_e + g * (z(s) - z_e)); }
  /// Simpson's rule for the travel time between arc lengths a and b.
  [[nodiscard]] double time(double a, double b) const {
    return (b - a) / 6.0 * (slowness(a) + 4.0 * slowness(0.5 * (a + b)) + slowness(b));
  }
};

}  // namespace

Hit reference_trace(const core::HeightField& field, const core::SvpLayers& svp,
                    const core::RayLaunch& launch, const ReferenceOptions& options) {
  Hit hit;
  const Eigen::Vector3d dir = launch.dir_ned.normalized();
  const double horizontal = std::sqrt(dir.x() * dir.x() + dir.y() * dir.y());
  const double cos_az = horizontal > 0.0 ? dir.x() / horizontal : 1.0;
  const double sin_az = horizontal > 0.0 ? dir.y() / horizontal : 0.0;
  const double x0 = launch.p0_ned.x();
  const double y0 = launch.p0_ned.y();
  const double z0 = launch.p0_ned.z();
  const double p = horizontal / speed_of(svp, z0);

  const double hole_top = shallowest_valid_node(field);
  HitStatus st = HitStatus::hit;
  const double g0 = reference_depth(field, x0, y0, st);
  if (st == HitStatus::out_of_grid || (st == HitStatus::hole && z0 >= hole_top)) {
    hit.status = st;
    return hit;
  }
  if (st == HitStatus::hit && z0 >= g0) {
    hit.status = HitStatus::hit;
    hit.p_ned = launch.p0_ned;
    hit.t_oneway_s = 0.0;
    hit.path_m = 0.0;
    hit.theta = core::VerticalAngle::from_rad(std::atan2(horizontal, dir.z()));
    return hit;
  }

  const auto depth = svp.depth_m();
  const auto speed = svp.speed_m_s();
  double z_e = z0;
  double h_e = 0.0;
  double theta_e = std::atan2(horizontal, dir.z());
  double t_total = 0.0;
  double s_total = 0.0;
  std::size_t next = 0;
  while (next < depth.size() && depth[next] <= z_e) ++next;

  for (;;) {
    // This segment: from z_e down to the next profile point (or without end below the profile).
    const bool inside = next > 0 && next < depth.size();
    const double z_b = next < depth.size() ? depth[next] : std::numeric_limits<double>::infinity();
    const double g = inside ? (speed[next] - speed[next - 1]) / (depth[next] - depth[next - 1]) : 0.0;
    const double c_e = speed_of(svp, z_e);
    const bool straight = std::fabs(g) < 1e-9 || p == 0.0;
    Arc arc{z_e, h_e, theta_e, c_e, g, straight ? 0.0 : p * g};
    double s_end = std::numeric_limits<double>::infinity();
    bool turns = false;
    double theta_b = theta_e;
    if (next < depth.size()) {
      const double c_b = speed[next];
      if (g > 0.0 && p * c_b >= 1.0) {
        turns = true;
        s_end = (kHalfPi - theta_e) / arc.k;
      } else if (straight) {
        s_end = (z_b - z_e) / std::cos(theta_e);
      } else {
        const double cos_b = std::sqrt(1.0 - (p * c_b) * (p * c_b));
        s_end = std::asin(p * (c_b * std::cos(theta_e) - c_e * cos_b)) / arc.k;
        theta_b = std::asin(p * c_b);
      }
    }

    // March the segment in small steps, testing the terrain at each step's end.
    double s = 0.0;
    while (s < s_end) {
      const double s_next = std::min(s + options.step_m, s_end);
      const double h = arc.h(s_next);
      const double z = arc.z(s_next);
      const double gz = reference_depth(field, x0 + h * cos_az, y0 + h * sin_az, st);
      if (st == HitStatus::out_of_grid || (st == HitStatus::hole && z >= hole_top)) {
        hit.status = st;
        return hit;
      }
      if (st == HitStatus::hit && z >= gz) {
        // Bisection on the path length between the last point above and this one.
        double lo = s;
        double hi = s_next;
        while (hi - lo > options.bisection_tol_m) {
          const double mid = 0.5 * (lo + hi);
          const double hm = arc.h(mid);
          HitStatus sm = HitStatus::hit;
          const double gm = reference_depth(field, x0 + hm * cos_az, y0 + hm * sin_az, sm);
          const bool above = sm == HitStatus::hit ? arc.z(mid) < gm
                                                  : sm == HitStatus::hole && arc.z(mid) < hole_top;
          if (above) {
            lo = mid;
          } else {
            hi = mid;
          }
        }
        const double s_hit = 0.5 * (lo + hi);
        const double h_hit = arc.h(s_hit);
        hit.status = HitStatus::hit;
        hit.p_ned = Eigen::Vector3d(x0 + h_hit * cos_az, y0 + h_hit * sin_az, arc.z(s_hit));
        hit.t_oneway_s = t_total + arc.time(s, s_hit);
        hit.path_m = s_total + s_hit;
        hit.theta = core::VerticalAngle::from_rad(theta_e + arc.k * s_hit);
        return hit;
      }
      t_total += arc.time(s, s_next);
      s = s_next;
      if (s_total + s > options.max_path_m) {
        hit.status = HitStatus::out_of_grid;
        return hit;
      }
    }
    if (turns) {
      hit.status = HitStatus::turned;
      return hit;
    }
    // Next segment, entered exactly at the profile point.
    h_e = arc.h(s_end);
    z_e = z_b;
    theta_e = straight ? theta_e : theta_b;
    s_total += s_end;
    ++next;
  }
}

}  // namespace mbemu::test
