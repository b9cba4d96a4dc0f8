#pragma once
// Small geodesy shared by the drivers, the codecs and the simulation: angle wrapping and the
// WGS 84 radii of curvature (metres per radian of latitude and of longitude near a point).
// Pure functions, thread safe.

#include <cmath>

namespace mbemu::model {

/// An angle in degrees wrapped to [0, 360).
[[nodiscard]] inline double wrap_360_deg(double deg) noexcept {
  double w = std::fmod(deg, 360.0);
  if (w < 0.0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;  // a tiny negative input rounds up to 360
}

/// An angle in degrees wrapped to [-180, 180).
[[nodiscard]] inline double wrap_180_deg(double deg) noexcept { return wrap_360_deg(deg + 180.0) - 180.0; }

/// WGS 84 radii of curvature at a latitude (m): along the meridian (M) and in the prime vertical
/// (N); a small step is dlat * M north and dlon * N * cos(lat) east (radians).
struct EarthRadii {
  double meridian_m = 0.0;
  double prime_vertical_m = 0.0;
};
[[nodiscard]] inline EarthRadii wgs84_radii(double lat_deg) noexcept {
  constexpr double kA_m = 6'378'137.0;
  constexpr double kF = 1.0 / 298.257223563;
  constexpr double kE2 = kF * (2.0 - kF);
  const double s = std::sin(lat_deg * (3.14159265358979323846 / 180.0));
  const double w = 1.0 - kE2 * s * s;
  return {kA_m * (1.0 - kE2) / (w * std::sqrt(w)), kA_m / std::sqrt(w)};
}

}  // namespace mbemu::model
