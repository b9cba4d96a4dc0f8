#include "src/sim/beam_fan.hpp"

#include <cmath>

#include "src/sim/frames.hpp"

namespace mbemu::sim {

std::vector<double> beam_angles_rad(int beams, double half_swath_rad, BeamSpacing spacing) {
  std::vector<double> out(static_cast<std::size_t>(beams > 0 ? beams : 0));
  if (beams == 1) {
    out[0] = 0.0;
    return out;
  }
  const double tan_half = std::tan(half_swath_rad);
  for (int i = 0; i < beams; ++i) {
    const double f = -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(beams - 1);
    out[static_cast<std::size_t>(i)] =
        spacing == BeamSpacing::equiangular ? f * half_swath_rad : std::atan(f * tan_half);
  }
  return out;
}

std::vector<RayOffset> ray_offsets(int rays, double half_along_rad, double half_across_rad) {
  std::vector<RayOffset> out;
  if (rays < 1) return out;
  out.reserve(static_cast<std::size_t>(rays));
  out.push_back(RayOffset{0.0, 0.0, 1.0});
  // The other rays in mirrored pairs (so the pattern's centroid is the axis, for any count):
  // a sunflower (Vogel) spiral of m points over the unit disc and their mirror images; an odd
  // remainder is one more ray on the axis.
  const int m = (rays - 1) / 2;
  const double golden = kPi * (3.0 - std::sqrt(5.0));  // golden angle (rad)
  for (int k = 0; k < m; ++k) {
    const double r = std::sqrt((static_cast<double>(k) + 0.5) / static_cast<double>(m));
    const double phi = golden * static_cast<double>(k);
    const double ua = r * std::cos(phi);  // in units of the half widths
    const double uc = r * std::sin(phi);
    // One-way -3 dB at r = 1: power factor exp(-ln2 r^2) per way, two ways.
    const double w = std::exp(-2.0 * std::log(2.0) * (ua * ua + uc * uc));
    out.push_back(RayOffset{ua * half_along_rad, uc * half_across_rad, w});
    out.push_back(RayOffset{-ua * half_along_rad, -uc * half_across_rad, w});
  }
  if ((rays - 1) % 2 == 1) out.push_back(RayOffset{0.0, 0.0, 1.0});
  return out;
}

}  // namespace mbemu::sim
