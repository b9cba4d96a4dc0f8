#pragma once
// A ray's angle from the vertical, held as its sine and cosine: the closed forms give these
// (sin = p c by Snell's law), and what uses the angle (incidence on a slope, a direction
// vector) needs them again; the angle itself costs an atan2 and is computed only on request.
// Plain value type.

#include <cmath>
#include <limits>

namespace mbemu::core {

struct VerticalAngle {
  double sin = std::numeric_limits<double>::quiet_NaN();
  double cos = std::numeric_limits<double>::quiet_NaN();  ///< >= 0 for a ray going down
  /// The angle (rad) in [0, pi/2] for a ray going down; NaN when unset.
  [[nodiscard]] double rad() const noexcept { return std::atan2(sin, cos); }
  [[nodiscard]] static VerticalAngle from_rad(double theta_rad) noexcept {
    return {std::sin(theta_rad), std::cos(theta_rad)};
  }
};

}  // namespace mbemu::core
