#include "src/core/synthetic_svp.hpp"

#include <cmath>
#include <vector>

namespace mbemu::core {

namespace {

/// Munk's canonical profile (W. H. Munk, 1974): c = c1 (1 + eps (eta - 1 + exp(-eta))),
/// eta = 2 (z - z1) / B, with z1 = 1300 m, B = 1300 m, c1 = 1500 m/s, eps = 0.00737.
double munk_speed_m_s(double depth_m) {
  constexpr double kAxisM = 1300.0;
  constexpr double kScaleM = 1300.0;
  constexpr double kAxisSpeed = 1500.0;
  constexpr double kEps = 0.00737;
  const double eta = 2.0 * (depth_m - kAxisM) / kScaleM;
  return kAxisSpeed * (1.0 + kEps * (eta - 1.0 + std::exp(-eta)));
}

}  // namespace

SvpLayers munk_svp(std::size_t points, double max_depth_m) {
  if (points < 2) points = 2;
  std::vector<double> depth(points);
  std::vector<double> speed(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(points - 1);
    depth[i] = max_depth_m * f * f;
    speed[i] = munk_speed_m_s(depth[i]);
  }
  return SvpLayers(depth, speed);
}

SvpLayers dense_munk_svp(double step_m, double max_depth_m) {
  const auto n = static_cast<std::size_t>(std::floor(max_depth_m / step_m + 0.5)) + 1;
  std::vector<double> depth(n);
  std::vector<double> speed(n);
  for (std::size_t i = 0; i < n; ++i) {
    depth[i] = step_m * static_cast<double>(i);
    speed[i] = munk_speed_m_s(depth[i]);
  }
  return SvpLayers(depth, speed);
}

SvpLayers thermocline_svp(double max_depth_m) {
  std::vector<double> depth;
  std::vector<double> speed;
  // Mixed layer: pressure term only.
  for (double z = 0.0; z < 20.0; z += 5.0) {
    depth.push_back(z);
    speed.push_back(1535.0 + 0.016 * z);
  }
  // Thermocline: a smooth (cosine) drop of 45 m/s over 50 m, sampled every 2.5 m.
  const double top_speed = 1535.0 + 0.016 * 20.0;
  for (int k = 0; k <= 20; ++k) {
    const double f = static_cast<double>(k) / 20.0;
    depth.push_back(20.0 + 50.0 * f);
    speed.push_back(top_speed - 45.0 * 0.5 * (1.0 - std::cos(f * 3.14159265358979323846)));
  }
  // Deep water: the pressure gradient, points spaced geometrically down to max_depth_m.
  const double base_speed = speed.back();
  const std::size_t deep_points = 40 - depth.size();
  for (std::size_t k = 1; k <= deep_points; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(deep_points);
    const double z = 70.0 * std::pow(max_depth_m / 70.0, f);
    depth.push_back(z);
    speed.push_back(base_speed + 0.017 * (z - 70.0));
  }
  return SvpLayers(depth, speed);
}

}  // namespace mbemu::core
