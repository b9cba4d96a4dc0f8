#include "src/sim/beam_fan.hpp"

#include <algorithm>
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

std::vector<std::size_t> fan_rings(std::size_t n) {
  // Rings of 3 rays (the fewest with an isotropic second moment), the outermost n mod 3 of them
  // with 4 (under 6 rays: one ring): the rings are as narrow as they can be, so the fan follows the disc's radial
  // distribution closely (its mean r^4 is within 1 / (12 (n / 4)^2) of the disc's 1/3).
  if (n < 6) return {n};
  std::vector<std::size_t> count(n / 3, 3);
  for (std::size_t k = 0; k < n % 3; ++k) ++count[count.size() - 1 - k];
  return count;
}

std::vector<RayOffset> ray_offsets(int rays, double half_along_rad, double half_across_rad) {
  std::vector<RayOffset> out;
  if (rays < 1) return out;
  if (rays == 1) {  // the beam is its axis
    out.push_back(RayOffset{0.0, 0.0, 1.0, 1.0});
    return out;
  }
  const auto n = static_cast<std::size_t>(rays);
  out.reserve(n + 1);
  // Ray 0: the axis, for phase (centre-ray) detection; it stands for no part of the cone.
  out.push_back(RayOffset{0.0, 0.0, 1.0, 0.0});
  // The fan: rings over the unit disc (units of the half widths), ring j the band of r^2 from
  // a_{j-1} to a_j (a_j = rays of rings 1..j over n: every ray stands for 1/n of the area), its
  // rays equally spaced in angle at r^2 = (a_{j-1} + a_j) / 2, the band's mean. So the fan's mean
  // is the axis, its mean r^2 the disc's 1/2, and (rings of 3 or more) its second moment the
  // disc's: 1/4 along and across, no cross term.
  const std::vector<std::size_t> rings = fan_rings(n);
  const double golden = kPi * (3.0 - std::sqrt(5.0));  // golden angle: rings not aligned
  const double inv_n = 1.0 / static_cast<double>(n);
  std::size_t inside = 0;
  for (std::size_t j = 0; j < rings.size(); ++j) {
    const std::size_t m = rings[j];
    const double a_lo = static_cast<double>(inside) * inv_n;
    const double a_hi = static_cast<double>(inside + m) * inv_n;
    const double r = std::sqrt(0.5 * (a_lo + a_hi));
    // One-way -3 dB at r = 1: power factor exp(-ln2 r^2) per way, two ways.
    const double w = std::exp(-2.0 * std::log(2.0) * r * r);
    for (std::size_t k = 0; k < m; ++k) {
      const double phi = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(m) +
                         golden * static_cast<double>(j);
      out.push_back(RayOffset{r * std::cos(phi) * half_along_rad, r * std::sin(phi) * half_across_rad,
                              w, inv_n});
    }
    inside += m;
  }
  return out;
}

}  // namespace mbemu::sim
